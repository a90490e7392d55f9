"""Supports for lying and seated performers, and the floor (rlfd_study.render.support)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rlfd_study.render.support import FLOAT_TOLERANCE_M, Prop, auto_support, posture, settle, support_gap
from tests.test_loop import lying_swim, throw_clip


def test_prone_clip_gets_a_bench_and_rests_on_it():
    swim = lying_swim()
    assert posture(swim) == "lying"
    # as captured it floats: nothing under it but the floor, 0.7 m below
    assert support_gap(swim, [])[1] > 0.5
    bench = auto_support(swim)
    assert bench is not None and 0.6 < bench.top < 0.8
    rested = settle(swim, [bench])
    below, floating = support_gap(rested, [bench])
    assert below <= 1e-6
    assert floating <= FLOAT_TOLERANCE_M
    # the torso is over the bench on every frame
    assert bench.covers(rested.root_positions[:, :2]).all()


def test_standing_clip_has_no_prop_and_never_goes_through_the_floor():
    clip = throw_clip()
    sunk = replace(
        clip, root_positions=clip.root_positions - [0, 0, 1.1]
    )  # its lowest part (no legs) under the floor
    assert posture(sunk) == "standing" and auto_support(sunk) is None
    assert support_gap(sunk, [])[0] > 0.05
    fixed = settle(sunk, [])
    assert support_gap(fixed, [])[0] <= 1e-6


def test_a_study_prop_is_used_as_given():
    swim = lying_swim()
    box = Prop((0.4, 0.0), (1.2, 0.4, 0.5), why="from the study YAML")
    rested = settle(swim, [box])
    below, floating = support_gap(rested, [box])
    assert below <= 1e-6 and floating <= FLOAT_TOLERANCE_M
    assert rested.root_positions[:, 2].mean() < swim.root_positions[:, 2].mean() - 0.1  # lowered onto it


@pytest.mark.parametrize("skill", ["swimming", "rowing"])
def test_cmu_prone_clips_rest_on_their_bench(cmu_dir, skill, monkeypatch):
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import skill_staging

    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    cfg = load_study("configs/study-offline.yaml")
    st = skill_staging(cfg, skill, seconds=4.0)
    assert st.support is not None and "lying" in st.support.why
    below, floating = support_gap(st.motion, [st.support])
    assert below <= 0.005 and floating <= FLOAT_TOLERANCE_M + 0.005


def _seated(seconds: float = 2.0):
    """A seated body: pelvis at 0.5 m, thighs forward, shins down to the floor, arms waving."""
    from scipy.spatial.transform import Rotation

    from rlfd_study.mocap.motion import Motion, Skeleton

    names = ("root", "spine", "neck", "lhip", "lknee", "lankle", "rhip", "rknee", "rankle")
    parents = np.array([-1, 0, 1, 0, 3, 4, 0, 6, 7])
    offsets = np.array(
        [
            [0, 0, 0],
            [0, 0, 0.3],
            [0, 0, 0.25],
            [0, 0.1, -0.05],
            [0, 0, -0.45],
            [0, 0, -0.45],
            [0, -0.1, -0.05],
            [0, 0, -0.45],
            [0, 0, -0.45],
        ],
        float,
    )
    sk = Skeleton(
        names,
        parents,
        offsets,
        points={n: i for i, n in enumerate(names)},
        canonical_points={
            "root": 0,
            "thorax": 1,
            "lowerneck": 2,
            "lhipjoint": 3,
            "lfemur": 4,
            "ltibia": 5,
            "rhipjoint": 6,
            "rfemur": 7,
            "rtibia": 8,
        },
        bone_nodes={"root": 0, "thorax": 1, "lfemur": 3, "ltibia": 4, "rfemur": 6, "rtibia": 7},
    )
    n = int(seconds * 30)
    rot = np.tile(np.array([0, 0, 0, 1.0]), (n, len(names), 1))
    for hip, knee in ((3, 4), (6, 7)):
        rot[:, hip] = Rotation.from_euler("y", -np.pi / 2).as_quat()  # thigh forward
        rot[:, knee] = Rotation.from_euler("y", np.pi / 2).as_quat()  # shin down again
    root = np.zeros((n, 3))
    root[:, 2] = 0.58  # captured on a chair that is not in the data; the feet hang 8 cm above the floor
    return Motion(sk, 30.0, root, rot, source="synthetic seated")


def test_seated_clip_gets_a_seat():
    sit = _seated()
    assert posture(sit) == "seated"
    seat = auto_support(sit)
    assert seat is not None and 0.3 < seat.top < 0.6
    rested = settle(sit, [seat])
    below, floating = support_gap(rested, [seat])
    assert below <= 1e-6 and floating <= FLOAT_TOLERANCE_M
