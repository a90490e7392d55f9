"""Render only the part of the frame where something moves.

The stimulus camera and lights never move, and nothing but the two actors does, so every
pixel outside the actors and their shadows is the same in every frame of a clip. On
llvmpipe most of a frame's cost is per pixel (two colour passes over the whole frame), so
:class:`WindowRenderer` renders the first frame whole and, from then on, only the window
that holds both actors and their floor shadows over the whole clip (an off-centre frustum
over exactly those pixels, so they match the whole frame's), pasted onto the first frame.

:func:`moving_window` finds that window from the geometry alone: every actor geom's
bounding sphere on every frame and its shadow along each shadow-casting light, projected
through the camera, plus a margin.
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


def moving_window(
    scene: Any,
    qpos: np.ndarray,
    width: int,
    height: int,
    *,
    margin: int = MARGIN_PX,
    max_fraction: float = MAX_FRACTION,
) -> tuple[int, int, int, int] | None:
    """``(left, bottom, width, height)`` in pixels (GL convention) that holds the actors and
    their shadows on every frame of ``qpos``; None when that is (nearly) the whole frame."""
    from rlfd_study.render.scene import actor_geoms

    mujoco = import_mujoco()
    model = scene.model
    data = mujoco.MjData(model)
    geoms = actor_geoms(model, scene.robot_prefix)
    if not len(geoms.ids) or not len(qpos):
        return None
    pts = _actor_extremes(model, data, geoms, qpos)
    px = _camera_pixels(scene, data, np.concatenate([pts, *_floor_shadows(model, pts)]), width, height)
    if px is None:
        return None
    x0 = int(max(0, np.floor(px[:, 0].min()) - margin))
    x1 = int(min(width, np.ceil(px[:, 0].max()) + margin))
    y0 = int(max(0, np.floor(px[:, 1].min()) - margin))
    y1 = int(min(height, np.ceil(px[:, 1].max()) + margin))
    if x1 <= x0 or y1 <= y0 or (x1 - x0) * (y1 - y0) > max_fraction * width * height:
        return None
    return x0, y0, x1 - x0, y1 - y0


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
    """Frames of a ``mujoco.Renderer``: the first whole, the rest only inside ``window``.

    Call :meth:`render` where ``renderer.render()`` would be called (after
    ``update_scene``); it returns a new (H, W, 3) uint8 frame each time."""

    def __init__(
        self, renderer: Any, width: int, height: int, window: tuple[int, int, int, int] | None
    ) -> None:
        self.renderer, self.width, self.height, self.window = renderer, int(width), int(height), window
        self.background: np.ndarray | None = None
        if window is not None:
            self._buf = np.empty((window[3], window[2], 3), np.uint8)

    def render(self) -> np.ndarray:
        if self.window is None or self.background is None:
            frame = self.renderer.render()
            if self.window is not None:
                self.background = frame.copy()
            return frame
        mujoco = import_mujoco()
        r = self.renderer
        x0, y0, w, h = self.window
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
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, r._mjr_context)
        mujoco.mjr_render(rect, r.scene, r._mjr_context)
        mujoco.mjr_readPixels(self._buf, None, rect, r._mjr_context)
        frame = self.background.copy()
        frame[self.height - y0 - h : self.height - y0, x0 : x0 + w] = self._buf[::-1]
        return frame
