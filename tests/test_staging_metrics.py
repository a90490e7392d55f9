"""The staging columns of the QA report (rlfd_study.qa.staging_metrics) on synthetic clips."""

from __future__ import annotations

import math
from types import SimpleNamespace

from rlfd_study.mocap.loop import loop_motion
from rlfd_study.qa.metrics import METRICS
from rlfd_study.qa.staging_metrics import COLUMNS, staging_metrics
from rlfd_study.render.support import auto_support, settle
from rlfd_study.study.skills import SkillStaging
from tests.test_loop import lying_swim, throw_clip


def _run(staging):
    return SimpleNamespace(extra={"staging": staging}, row={}, motion=staging.motion)


def test_registered_and_nan_without_staging():
    assert staging_metrics in METRICS
    out = staging_metrics(SimpleNamespace(extra={}))
    assert set(out) == set(COLUMNS) and all(math.isnan(v) for v in out.values())


def test_looped_throw_and_old_repeat():
    clip = throw_clip()
    loop = loop_motion(clip, times=3)
    good = staging_metrics(_run(SkillStaging("t", clip, loop.motion, loop.seams, loop.blend, None, (), 9.0)))
    assert good["seam_jump"] <= 1.0 and good["root_drift_m"] <= 0.5 + 1e-6 and good["below_support_m"] == 0.0
    assert math.isnan(good["actors_span"])  # no study config: no camera to measure in
    n = clip.n_frames
    bad = staging_metrics(_run(SkillStaging("t", clip, clip.repeat(3), (n, 2 * n), 0, None, (), 9.0)))
    assert bad["seam_jump"] > 2.0 and bad["root_drift_m"] > 1.0


def test_prone_clip_on_its_bench():
    swim = lying_swim()
    bench = auto_support(swim)
    floating = staging_metrics(_run(SkillStaging("s", swim, swim, (), 0, None, (), 2.0)))
    rested = staging_metrics(_run(SkillStaging("s", swim, settle(swim, [bench]), (), 0, bench, (), 2.0)))
    assert floating["float_above_support_m"] > 0.5
    assert rested["float_above_support_m"] <= 0.04 and rested["below_support_m"] <= 1e-6
