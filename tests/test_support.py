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
    sunk = replace(clip, root_positions=clip.root_positions - [0, 0, 1.1])  # its lowest part (no legs) under the floor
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
