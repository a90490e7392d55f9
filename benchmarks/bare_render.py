"""The bare MuJoCo render loop the benchmarks hold the pipeline against: set the pose,
update cameras and lights, render; nothing else (no trajectory, no readback, no encoding)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def bundled(*parts: str) -> Path:
    """A file the package ships (rlfd_study/data/..., or the repository's top-level folder before it moved)."""
    for base in (REPO / "rlfd_study" / "data", REPO):
        if (base.joinpath(*parts)).exists():
            return base.joinpath(*parts)
    return REPO / "rlfd_study" / "data" / Path(*parts)


def render_bare(scene, qpos, width: int, height: int, post=None, window=None) -> tuple[float, float]:
    """Wall and CPU seconds to render every row of ``qpos`` (after one warm-up frame: GL
    context, shaders, textures) with the stimulus scene's camera; ``post``: a filter
    applied to each frame (the anti-aliasing post filter, to compare like with like);
    ``window``: render after the first frame only each frame's row of these (left, bottom,
    width, height) windows (:func:`rlfd_study.render.partial.moving_windows`), as the pipeline does."""
    from rlfd_study.render.gl import import_mujoco, make_renderer

    mujoco = import_mujoco()
    data = mujoco.MjData(scene.model)
    renderer = make_renderer(scene.model, width, height)
    if window is not None:
        from rlfd_study.render.partial import WindowRenderer

        # the warm-up frame first, then every row of qpos
        frames = WindowRenderer(renderer, width, height, np.concatenate([window[:1], window]))

    def draw(q) -> None:
        data.qpos[:] = q
        mujoco.mj_kinematics(scene.model, data)
        mujoco.mj_camlight(scene.model, data)
        renderer.update_scene(data, camera=scene.camera_id)
        frame = renderer.render() if window is None else frames.render()
        if post is not None:
            post(frame)

    try:
        draw(qpos[0])  # warm-up (llvmpipe compiles its shaders on the first frame)
        wall, cpu = time.perf_counter(), time.process_time()
        for q in qpos:
            draw(q)
        return time.perf_counter() - wall, time.process_time() - cpu
    finally:
        renderer.close()
