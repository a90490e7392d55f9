"""Seamless loops and in-place staging (rlfd_study.mocap.loop) on clips built to expose
the mistakes the old repeat made: a throw that turns the body 90 degrees and steps
forward, repeated, snapped back at every seam and drifted away from the robot."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rlfd_study.mocap.loop import LoopStyle, loop_motion, root_drift, root_heading, seam_jump, stage_in_place
from rlfd_study.mocap.motion import Motion, Skeleton

FPS = 30.0


def _skeleton() -> Skeleton:
    # root -> spine -> head, root -> arm (sideways) -> hand
    names = ("root", "spine", "head", "arm", "hand")
    parents = np.array([-1, 0, 1, 1, 3])
    offsets = np.array([[0, 0, 0], [0, 0, 0.5], [0, 0, 0.3], [0, -0.2, 0.3], [0, -0.6, 0]], float)
    return Skeleton(
        names,
        parents,
        offsets,
        points={n: i for i, n in enumerate(names)},
        canonical_points={"root": 0, "thorax": 1, "lowerneck": 1, "head": 2, "rhumerus": 3, "rhand": 4},
        bone_nodes={"root": 0, "thorax": 1, "rhumerus": 3},
    )


def throw_clip(seconds: float = 3.0, turn_deg: float = 90.0, step_m: float = 0.6) -> Motion:
    """A throw: the body turns ``turn_deg`` and steps ``step_m`` forward while the arm swings
    over; it ends facing elsewhere, standing elsewhere, arm in another pose."""
    n = int(seconds * FPS)
    t = np.linspace(0, 1, n)
    s = t * t * (3 - 2 * t)
    sk = _skeleton()
    rot = np.tile(np.array([0, 0, 0, 1.0]), (n, sk.n_nodes, 1))
    rot[:, 0] = Rotation.from_euler("z", np.radians(turn_deg) * s[:, None]).as_quat()
    arm = 1.6 * np.sin(np.pi * t) + 0.5 * t  # arm swings up and back, not quite where it began
    rot[:, 3] = Rotation.from_euler("x", arm[:, None]).as_quat()
    root = np.zeros((n, 3))
    root[:, 0] = step_m * s
    root[:, 2] = 1.0
    return Motion(sk, FPS, root, rot, source="synthetic throw")


def lying_swim(seconds: float = 2.0) -> Motion:
    """A prone body (head towards +x) at 0.8 m, arms stroking: for the support tests."""
    n = int(seconds * FPS)
    sk = _skeleton()
    rot = np.tile(np.array([0, 0, 0, 1.0]), (n, sk.n_nodes, 1))
    rot[:, 0] = Rotation.from_euler("y", np.pi / 2).as_quat()  # spine along +x, face down
    rot[:, 3] = Rotation.from_euler("x", np.linspace(0, 4 * np.pi, n)[:, None]).as_quat()
    root = np.zeros((n, 3))
    root[:, 2] = 0.8 + 0.02 * np.sin(np.linspace(0, 6 * np.pi, n))
    return Motion(sk, FPS, root, rot, source="synthetic swim")


def test_old_repeat_snaps_and_drifts():
    """The measures see the defect the issue reports (so the checks below can fail)."""
    clip = throw_clip()
    old = clip.repeat(3)
    assert seam_jump(old, [clip.n_frames, 2 * clip.n_frames], reference=clip) > 2.0
    dist, heading = root_drift(old)
    assert dist > 1.0 and heading > 60


def test_loop_is_continuous_and_in_place():
    clip = throw_clip()
    loop = loop_motion(clip, times=3)
    assert len(loop.seams) == 2
    assert loop.seam_ratio <= 1.0  # no node faster at a seam than the clip's own 99th percentile
    assert seam_jump(loop.motion, loop.seams, reference=clip) == pytest.approx(loop.seam_ratio)
    dist, heading = root_drift(loop.motion)
    assert dist <= 0.5 + 1e-6
    assert heading <= 30.0 + 1.5
    # the root heading never jumps between frames (the old seam turned 90 degrees at once)
    assert np.max(np.abs(np.diff(root_heading(loop.motion)))) < np.radians(8)


def test_loop_to_length_and_travel_mode():
    clip = throw_clip()
    n = int(10 * FPS)
    loop = loop_motion(clip, n_frames=n)
    assert loop.motion.n_frames == n and len(loop.seams) >= 3
    travel = loop_motion(clip, n_frames=n, style=LoopStyle(in_place=False))
    # travelling: each repeat carries on from where the previous ended, heading included
    assert travel.seam_ratio <= 1.0
    assert root_drift(travel.motion)[0] > 0.7  # it walks a square: a quarter turn and a step per repeat
    yaw = root_heading(travel.motion)
    assert yaw[-1] - yaw[0] > np.radians(200)  # three quarter-turns carried on, not reset


def test_one_play_is_untouched():
    clip = throw_clip()
    same = loop_motion(clip, times=1)
    assert same.motion is clip and same.seams == ()
    cut = loop_motion(clip, n_frames=30)
    np.testing.assert_array_equal(cut.motion.root_positions, clip.root_positions[:30])


def test_stage_in_place_keeps_quick_moves():
    clip = throw_clip(seconds=4.0, turn_deg=120, step_m=1.5)
    staged = stage_in_place(clip)
    dist, heading = root_drift(staged)
    assert dist <= 0.5 + 1e-6 and heading <= 31.5
    # the arm's swing relative to the body is as captured
    np.testing.assert_allclose(staged.rotations[:, 3], clip.rotations[:, 3])
    # a clip that already stands still is left alone
    still = replace(
        clip,
        root_positions=np.tile(clip.root_positions[:1], (clip.n_frames, 1)),
        rotations=np.tile(clip.rotations[:1], (clip.n_frames, 1, 1)),
    )
    np.testing.assert_allclose(stage_in_place(still).root_positions, still.root_positions, atol=1e-12)


def test_study_offline_every_skill_20_s_seamless_in_place(cmu_dir, monkeypatch):
    """configs/study-offline.yaml (render.equal_length): every skill lasts 20 s, its seams are
    no faster than the clip's 99th percentile, the instructor stays in place facing the robot;
    validate's duration lines say so."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import duration_lines, skill_staging

    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    cfg = load_study("configs/study-offline.yaml")
    for name in cfg.skills:
        st = skill_staging(cfg, name)
        assert st.duration_s == pytest.approx(20.0), name
        assert seam_jump(st.motion, st.seams, reference=st.clip) <= 1.0, name
        dist, heading = root_drift(st.motion)
        assert dist <= cfg.skills[name].area_m + 1e-6 and heading <= cfg.skills[name].max_heading_deg + 1.5, (
            name
        )
    assert len(skill_staging(cfg, "swimming").seams) == 2  # 10.4 s looped to 20 s
    lines = duration_lines(cfg)
    assert all(": 20.0 s" in line for line in lines) and not any("NOTE" in line for line in lines)
