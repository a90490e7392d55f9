"""Where the stimulus camera stands: four presets and custom cameras from the study YAML.

The scene puts the instructor at the origin facing +x and Pepper at ``(d, 0, 0)`` facing
-x, so every preset is a function of the distance ``d``:

* ``staged``: the paper's three-quarter view (the theatre "staging effect"): from the
  audience side, a little nearer the instructor, so Pepper is seen three-quarter front and
  the instructor in three-quarter profile; both whole bodies and both faces in frame.
* ``side``: a square-on profile of both, from the audience side at the midpoint.
* ``front``: Pepper's viewpoint: behind and beside Pepper, the instructor seen from the front.
* ``over_shoulder``: over the instructor's shoulder, Pepper seen from the front.

A preset is a direction, a height and a field of view: :func:`fit_view` aims it at the
middle of the given points (both actors over the whole clip) and moves it along its line
of sight until they just fit inside the frame, so a clip that raises its arms high stays
whole in the picture and a compact one fills it (:func:`frame_span` measures how much of
the width the actors take). A custom camera ``{position: [x, y, z], lookat: [x, y, z], fovy:
degrees}`` (:class:`rlfd_study.study.config.CustomCamera`) is used exactly as given.
Pure numpy; no MuJoCo here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from rlfd_study.errors import InputError

#: the camera's name inside the written scene MJCF
CAMERA_NAME = "stimulus"


@dataclass(frozen=True)
class CameraView:
    """A pinhole camera: position, the point it looks at (world, meters), vertical fov (deg)."""

    name: str
    position: tuple[float, float, float]
    lookat: tuple[float, float, float]
    fovy: float

    def xyaxes(self) -> tuple[float, ...]:
        """MJCF ``xyaxes`` (camera x = right, y = up; it looks along its -z) for z-up worlds."""
        pos, target = np.asarray(self.position, float), np.asarray(self.lookat, float)
        forward = target - pos
        norm = np.linalg.norm(forward)
        if norm < 1e-9:
            raise InputError("camera position and lookat coincide", field="render.camera")
        forward /= norm
        right = np.cross(forward, [0.0, 0.0, 1.0])
        if np.linalg.norm(right) < 1e-6:  # looking straight up or down: any right will do
            right = np.array([0.0, -1.0, 0.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        return tuple(float(v) for v in (*right, *up))


def _staged(d: float) -> CameraView:
    # a little nearer the instructor (x = 0.35 d), at chest height looking slightly down: more
    # side-on and lower than a three-quarter view from eye height, so the two actors, 2 m
    # apart but each taller than wide, fill more of a 16:9 frame (fit_view sets the distance)
    return CameraView("staged", (0.35 * d, -(1.0 * d + 0.6), 0.95), (0.5 * d, 0.0, 0.85), 45.0)


def _side(d: float) -> CameraView:
    return CameraView("side", (0.5 * d, -(1.2 * d + 1.2), 1.2), (0.5 * d, 0.0, 0.9), 40.0)


def _front(d: float) -> CameraView:
    return CameraView("front", (d + 2.2, -1.5, 1.6), (0.3 * d, 0.0, 0.85), 40.0)


def _over_shoulder(d: float) -> CameraView:
    return CameraView("over_shoulder", (-2.0, -1.3, 1.85), (0.75 * d, 0.0, 0.8), 38.0)


PRESETS: dict[str, Callable[[float], CameraView]] = {
    "staged": _staged,
    "side": _side,
    "front": _front,
    "over_shoulder": _over_shoulder,
}


def camera_view(spec: Any, distance_m: float) -> CameraView:
    """A preset name, a ``CustomCamera`` (or a mapping with its fields) -> :class:`CameraView`."""
    if spec is None:
        spec = "staged"
    if isinstance(spec, str):
        if spec not in PRESETS:
            raise InputError(
                f"unknown camera preset {spec!r}; expected one of {', '.join(PRESETS)} "
                "or a custom camera {position, lookat, fovy}",
                field="camera",
            )
        return PRESETS[spec](float(distance_m))
    if isinstance(spec, CameraView):
        return spec
    get: Callable[..., Any] = (
        spec.get if isinstance(spec, dict) else (lambda k, default=None: getattr(spec, k, default))
    )
    try:
        position = tuple(float(v) for v in get("position"))
        lookat = tuple(float(v) for v in get("lookat"))
        fovy = float(get("fovy", 45.0))
    except (TypeError, ValueError):
        raise InputError(
            "a custom camera needs position: [x, y, z], lookat: [x, y, z] and optionally fovy (degrees)",
            field="render.camera",
        ) from None
    if len(position) != 3 or len(lookat) != 3 or not 1.0 < fovy < 170.0:
        raise InputError(
            f"a custom camera needs 3-vectors and 1 < fovy < 170, got position={position}, "
            f"lookat={lookat}, fovy={fovy}",
            field="render.camera",
        )
    return CameraView("custom", position, lookat, fovy)  # type: ignore[arg-type]


def fit_view(
    view: CameraView,
    points: np.ndarray,
    width: int,
    height: int,
    margin: float = 0.04,
    min_distance: float = 1.0,
) -> CameraView:
    """``view`` aimed at the centre of ``points`` (N, 3) and moved along its own line of
    sight to the distance at which they just fit inside the ``width`` x ``height`` frame,
    leaving ``margin`` (a fraction of the half-frame) free at every edge: closer when they
    would leave empty floor, further when they would not fit (never nearer the centre than
    ``min_distance``). The direction, height ratio and fov of the preset are kept, so the
    staging is the preset's; only the distance and aim depend on the clip.

    With the camera at ``L + dist * b`` (``b`` its backward axis) a point ``p`` projects
    inside when ``|x| <= t_x (dist - r.b)`` and ``|y| <= t_y (dist - r.b)`` for
    ``r = p - L``, so the distance needed is a closed-form maximum over the points.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if pts.size == 0:
        return view
    right, up = np.asarray(view.xyaxes()).reshape(2, 3)
    back = np.cross(right, up)
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    ty = np.tan(np.radians(view.fovy) / 2) * (1.0 - margin)
    tx = ty * width / height
    rel = pts - centre
    # centre the points' projection: shift the aim sideways/up to the middle of their extent
    for _ in range(3):
        need = float(np.max(np.maximum(np.abs(rel @ right) / tx, np.abs(rel @ up) / ty) + rel @ back))
        dist = max(need, min_distance)
        depth = dist - rel @ back
        x, y = (rel @ right) / depth, (rel @ up) / depth
        dx, dy = 0.5 * (x.max() + x.min()), 0.5 * (y.max() + y.min())
        if abs(dx) < 1e-4 and abs(dy) < 1e-4:
            break
        centre = centre + dist * (dx * right + dy * up)
        rel = pts - centre
    need = float(np.max(np.maximum(np.abs(rel @ right) / tx, np.abs(rel @ up) / ty) + rel @ back))
    dist = max(need, min_distance)
    position = centre + dist * back
    return CameraView(
        view.name,
        tuple(float(v) for v in position),  # type: ignore[arg-type]  # a 3-vector
        tuple(float(v) for v in centre),  # type: ignore[arg-type]
        view.fovy,
    )


def project(view: CameraView, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (..., 2) of world points (..., 3) in ``view`` (x right, y down)."""
    pts = np.asarray(points, dtype=float)
    right, up = np.asarray(view.xyaxes()).reshape(2, 3)
    back = np.cross(right, up)
    rel = pts - np.asarray(view.position)
    depth = -(rel @ back)
    f = (height / 2) / np.tan(np.radians(view.fovy) / 2)
    u = width / 2 + f * (rel @ right) / depth
    v = height / 2 - f * (rel @ up) / depth
    return np.stack([u, v], axis=-1)


def frame_span(view: CameraView, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Per frame, the fraction of the frame width between the leftmost and rightmost
    actor point: ``points`` (F, N, 3) world points of both actors per frame -> (F,).
    The staging check: both actors together span >= 70 % of the width."""
    uv = project(view, np.asarray(points, float), width, height)
    u = np.clip(uv[..., 0], 0, width)
    return (u.max(axis=-1) - u.min(axis=-1)) / float(width)
