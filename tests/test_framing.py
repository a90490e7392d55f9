"""The staged camera is fitted to both actors over the whole clip (rlfd_study.render.cameras):
tight (no empty floor the actors never use), whole (nothing leaves the frame), the same for
every mode of a skill, and the two actors together span >= 70 % of the frame width."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from rlfd_study.render.cameras import CameraView, fit_view, frame_span, project
from rlfd_study.robot.registry import load_robot


def _box(lo, hi, n=400, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, size=(n, 3))


@pytest.mark.parametrize("start", [(0.4, -2.6, 1.05), (0.4, -8.0, 1.05), (0.5, -1.2, 1.0)])
def test_fit_is_tight_and_whole_from_near_or_far(start):
    pts = np.concatenate([_box([-0.4, -0.3, 0], [0.4, 0.3, 1.8]), _box([1.8, -0.3, 0], [2.2, 0.3, 1.2])])
    view = CameraView("staged", start, (1.0, 0.0, 0.85), 45.0)
    fitted = fit_view(view, pts, 1280, 720, margin=0.04)
    uv = project(fitted, pts, 1280, 720)
    edge = 0.02 * np.array([1280, 720])
    assert np.all(uv >= edge - 1e-6) and np.all(uv <= np.array([1280, 720]) - edge + 1e-6)
    # tight: the points reach the margin on some side (the old fit only ever moved back)
    slack = np.minimum(uv.min(0) - edge, np.array([1280, 720]) - edge - uv.max(0))
    assert slack.min() < 1.0
    # centred: as much room left as right
    assert abs((uv[:, 0].min()) - (1280 - uv[:, 0].max())) < 4.0
    # the direction of the preset is kept
    d0 = np.subtract(view.lookat, view.position)
    d1 = np.subtract(fitted.lookat, fitted.position)
    assert np.dot(d0, d1) / np.linalg.norm(d0) / np.linalg.norm(d1) > 0.999


def _union_span(motion, support=None, size=(640, 360)):
    from rlfd_study.render import pipeline as P
    from rlfd_study.render.scene import actor_points

    STAND_INIT = load_robot("pepper").rest_pose

    w, h = size
    actors = P.default_actors(motion, 2.0, support=support, robot=load_robot("pepper"))
    scene = P.stimulus_scene(P.Staging("staged", actors=actors), P.RenderSettings(width=w, height=h))
    q = P.frame_qpos(scene, actors, SimpleNamespace(angles=np.repeat(STAND_INIT[None], motion.n_frames, 0)))[
        ::10
    ]
    pts = np.stack([actor_points(scene, qq[None]) for qq in q])
    return frame_span(scene.camera, pts.reshape(1, -1, 3), w, h)[0], frame_span(scene.camera, pts, w, h)


@pytest.mark.parametrize("skill", ["boxing", "swimming"])
def test_cmu_skills_fill_70_percent_of_the_width(cmu_dir, skill, monkeypatch):
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import skill_staging

    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    st = skill_staging(load_study("configs/study-offline.yaml"), skill)
    union, per_frame = _union_span(st.motion, st.support)
    assert union >= 0.70, union
    assert np.median(per_frame) >= 0.55, np.median(per_frame)


def test_span_of_the_two_actors_in_the_staged_view(demo_motion_staged):
    """The fitted staged camera on the demo (arms raised overhead: a tall, narrow pair): wider
    than the old fit, and the same whatever the robot does (fitted on Pepper's reach envelope)."""
    from rlfd_study.render import pipeline as P
    from rlfd_study.render.scene import actor_points

    STAND_INIT = load_robot("pepper").rest_pose

    motion = demo_motion_staged
    actors = P.default_actors(motion, 2.0, robot=load_robot("pepper"))
    staging, settings = P.Staging("staged", actors=actors), P.RenderSettings(width=640, height=360)
    scene = P.stimulus_scene(staging, settings)
    again = P.stimulus_scene(staging, settings)
    assert scene.camera == again.camera
    n = motion.n_frames
    q = P.frame_qpos(scene, actors, SimpleNamespace(angles=np.repeat(STAND_INIT[None], n, 0)))[::10]
    pts = np.stack([actor_points(scene, qq[None]) for qq in q])
    union = frame_span(scene.camera, pts.reshape(1, -1, 3), 640, 360)[0]
    # the old fit (from the old preset, moved back only) left the actors smaller
    old_view = CameraView("staged", (0.4, -2.6, 1.5), (1.0, 0.0, 0.9), 45.0)
    right, up = np.asarray(old_view.xyaxes()).reshape(2, 3)
    flat = pts.reshape(-1, 3)
    need = fit_view(old_view, flat, 640, 360, margin=0.06)
    back = np.cross(right, up)
    if np.dot(np.subtract(need.position, need.lookat), back) < np.dot(
        np.subtract(old_view.position, old_view.lookat), back
    ):
        need = old_view  # the old fit never moved closer
    old_union = frame_span(need, pts.reshape(1, -1, 3), 640, 360)[0]
    assert union > old_union, (union, old_union)  # 0.57 vs 0.55: a tall pair is height-bound either way


@pytest.fixture(scope="module")
def demo_motion_staged():
    from rlfd_study.mocap.load import load_motion
    from tests.conftest import REPO

    return load_motion(REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh").resample(30.0)
