"""Render only the part of the frame where something moves.

The stimulus camera and lights never move, and nothing but the two actors does, so every
pixel outside the actors and their shadows is the same in every frame of a clip. On
llvmpipe most of a frame's cost is per pixel (two colour passes over the whole frame), so
:class:`WindowRenderer` renders the first frame whole and, from then on, only the window in
which frame ``t`` can differ from frame ``t - 1``: both actors and their shadows on both
frames (an off-centre frustum over exactly those pixels, so they match the whole frame's),
drawn over frame ``t - 1``. A window per frame is about two thirds of the frame in the
staged view, where one window over the whole clip was 83-100 %.

:func:`moving_windows` finds the windows from the geometry alone: every actor geom's
bounding sphere on each frame and its shadow along each shadow-casting light (any shadow on
the table or the other actor lies between a geom and its floor shadow, so inside the
window), projected through the camera, plus a margin.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rlfd_study.render.gl import import_mujoco

#: pixels added on every side of the projected bounds (soft shadow edges, rounding)
MARGIN_PX = 16
#: a window larger than this fraction of the frame is not worth it: render whole frames
MAX_FRACTION = 0.85


def _project(
    points: np.ndarray, cam_pos: np.ndarray, cam_mat: np.ndarray, fovy_deg: float, width: int, height: int
) -> np.ndarray | None:
    """Pixel coordinates (N, 2), GL convention (x right, y up from the bottom), or None when a
    point is at or behind the camera plane (no finite window then)."""
    d = (points - cam_pos) @ cam_mat  # camera frame: x right, y up, looking along -z
    depth = -d[:, 2]
    if np.any(depth <= 1e-6):
        return None
    t = np.tan(np.radians(fovy_deg) / 2.0)
    x = (d[:, 0] / depth / (t * width / height) + 1.0) * 0.5 * width
    y = (d[:, 1] / depth / t + 1.0) * 0.5 * height
    return np.stack([x, y], axis=1)


def moving_windows(
    scene: Any,
    qpos: np.ndarray,
    width: int,
    height: int,
    *,
    margin: int = MARGIN_PX,
    max_fraction: float = MAX_FRACTION,
) -> np.ndarray | None:
    """``(T, 4)`` int rows ``(left, bottom, width, height)`` in pixels (GL convention), one per
    row of ``qpos``: where frame ``t`` may differ from frame ``t - 1``, i.e. every actor geom
    that moved between them and its shadow, on both frames, plus ``margin`` (a geom that keeps
    its pose, such as Pepper in the N mode, leaves its pixels alone). Row 0, and a frame whose
    window would cover more than ``max_fraction`` of the frame, is the whole frame; a frame in
    which nothing moved has an empty window. None when the actors cannot be bounded (no actor
    geom, a point behind the camera): render every frame whole."""
    from rlfd_study.render.scene import actor_geoms

    mujoco = import_mujoco()
    model = scene.model
    data = mujoco.MjData(model)
    geoms = actor_geoms(model, scene.robot_prefix)
    frames, n = len(qpos), len(geoms.ids)
    if not n or not frames:
        return None
    pts = _actor_extremes(model, data, geoms, qpos)
    sets = [pts, *_floor_shadows(model, pts)]
    px = _camera_pixels(scene, data, np.concatenate(sets), width, height)
    if px is None:
        return None
    # each set lists its points frame by frame, both ends of every geom (_actor_extremes' order):
    # regroup them by frame and geom, and bound each geom on each frame
    by_geom = px.reshape(len(sets), frames, 2, n, 6, 2).transpose(1, 3, 0, 2, 4, 5).reshape(frames, n, -1, 2)
    glo, ghi = by_geom.min(axis=2), by_geom.max(axis=2)  # (frames, n, 2)
    moved = _moved(model, data, geoms, qpos)  # (frames, n): pose changed since the frame before
    inf = np.inf
    lo = np.where(moved[1:, :, None], np.minimum(glo[1:], glo[:-1]), inf).min(axis=1)
    hi = np.where(moved[1:, :, None], np.maximum(ghi[1:], ghi[:-1]), -inf).max(axis=1)
    out = np.zeros((frames, 4), int)
    some = moved[1:].any(axis=1)
    x0 = np.clip(np.floor(lo[some, 0]) - margin, 0, width)
    y0 = np.clip(np.floor(lo[some, 1]) - margin, 0, height)
    x1 = np.clip(np.ceil(hi[some, 0]) + margin, 0, width)
    y1 = np.clip(np.ceil(hi[some, 1]) + margin, 0, height)
    w, h = np.maximum(x1 - x0, 0), np.maximum(y1 - y0, 0)
    out[1:][some] = np.stack([x0, y0, w, h], axis=1).astype(int)
    whole = out[:, 2] * out[:, 3] > max_fraction * width * height
    whole[0] = True
    out[whole] = (0, 0, width, height)
    return out


def _moved(model: Any, data: Any, geoms: Any, qpos: np.ndarray) -> np.ndarray:
    """``(frames, n_geoms)``: whether each actor geom's position or orientation differs from the
    frame before (row 0: False)."""
    mujoco = import_mujoco()
    poses = np.empty((len(qpos), len(geoms.ids), 12))
    for t, q in enumerate(np.atleast_2d(qpos)):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        poses[t, :, :3] = data.geom_xpos[geoms.ids]
        poses[t, :, 3:] = data.geom_xmat[geoms.ids]
    moved = np.zeros(poses.shape[:2], bool)
    moved[1:] = np.any(poses[1:] != poses[:-1], axis=2)
    return moved


def window_fraction(windows: np.ndarray | None, width: int, height: int) -> float:
    """The mean share of the frame :class:`WindowRenderer` draws per frame with ``windows``."""
    if windows is None:
        return 1.0
    return float(np.mean(windows[:, 2] * windows[:, 3]) / (width * height))


def _actor_extremes(model: Any, data: Any, geoms: Any, qpos: np.ndarray) -> np.ndarray:
    """Points (N, 3) around every actor geom on every frame: both end centres +- the radius
    along each world axis (a bounding box of each end's sphere)."""
    from rlfd_study.render.scene import geom_ends

    mujoco = import_mujoco()
    # a cylinder's rim reaches sqrt(2) radius from its end centre along two axes at once
    cylinder = geoms.kind == int(mujoco.mjtGeom.mjGEOM_CYLINDER)
    pad = np.where(cylinder, geoms.pad * np.sqrt(2.0), geoms.pad)
    offsets = np.concatenate([np.eye(3), -np.eye(3)])  # six extremes around each end
    pts = [
        (end[:, None, :] + pad[:, None, None] * offsets[None]).reshape(-1, 3)
        for end in geom_ends(model, data, geoms, qpos)
    ]
    return np.concatenate(pts)


def _floor_shadows(model: Any, pts: np.ndarray) -> list[np.ndarray]:
    """Where ``pts`` cast their shadows on the floor (z = 0) along each shadow-casting light."""
    shadows = []
    for i in np.flatnonzero(model.light_castshadow):
        direction = np.asarray(model.light_dir[i], float)
        if direction[2] < -1e-6:  # a light from above
            above = np.maximum(pts[:, 2], 0.0)
            shadows.append(pts + (-above / direction[2])[:, None] * direction[None, :])
    return shadows


def _camera_pixels(scene: Any, data: Any, points: np.ndarray, width: int, height: int) -> np.ndarray | None:
    """``points`` projected through the scene's camera (see :func:`_project`)."""
    mujoco = import_mujoco()
    model = scene.model
    cam = scene.camera_id
    mujoco.mj_camlight(model, data)  # camera pose (after the last frame's kinematics)
    return _project(
        points,
        data.cam_xpos[cam].copy(),
        data.cam_xmat[cam].reshape(3, 3).copy(),
        float(model.cam_fovy[cam]),
        width,
        height,
    )


class WindowRenderer:
    """Frames of a ``mujoco.Renderer``, each drawn only inside its row of ``windows``
    (:func:`moving_windows`) over the frame before it; every frame whole when None.

    Call :meth:`render` where ``renderer.render()`` would be called (after
    ``update_scene``), once per row of ``windows`` in order; it returns a new (H, W, 3)
    uint8 frame each time."""

    def __init__(self, renderer: Any, width: int, height: int, windows: np.ndarray | None) -> None:
        self.renderer, self.width, self.height = renderer, int(width), int(height)
        self.windows = None if windows is None else np.asarray(windows, int)
        self.previous: np.ndarray | None = None
        self.t = 0

    def render(self) -> np.ndarray:
        t, self.t = self.t, self.t + 1
        if self.windows is None:
            return self.renderer.render()
        x0, y0, w, h = (int(v) for v in self.windows[t])
        if self.previous is None or (w, h) == (self.width, self.height):
            frame = self.renderer.render()
            self.previous = frame.copy()
            return frame
        if w == 0 or h == 0:  # nothing moved: the frame before, as it was
            return self.previous.copy()
        mujoco = import_mujoco()
        r = self.renderer
        for cam in r.scene.camera:  # the sub-frustum over exactly the window's pixels
            top, bottom = float(cam.frustum_top), float(cam.frustum_bottom)
            half = float(cam.frustum_width) or 0.5 * self.width / self.height * (top - bottom)
            left = float(cam.frustum_center) - half
            lo, hi = left + 2 * half * x0 / self.width, left + 2 * half * (x0 + w) / self.width
            cam.frustum_center, cam.frustum_width = 0.5 * (lo + hi), 0.5 * (hi - lo)
            cam.frustum_bottom = bottom + (top - bottom) * y0 / self.height
            cam.frustum_top = bottom + (top - bottom) * (y0 + h) / self.height
        if r._gl_context:
            r._gl_context.make_current()
        rect = mujoco.MjrRect(x0, y0, w, h)
        buf = np.empty((h, w, 3), np.uint8)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, r._mjr_context)
        mujoco.mjr_render(rect, r.scene, r._mjr_context)
        mujoco.mjr_readPixels(buf, None, rect, r._mjr_context)
        self.previous[self.height - y0 - h : self.height - y0, x0 : x0 + w] = buf[::-1]
        return self.previous.copy()
