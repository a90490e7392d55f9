"""The staging figures of a stimulus for the QA report (``rlfd-study qa``): seams, drift,
support, framing, each a pure measure from its own module:

* ``seam_jump``: :func:`rlfd_study.mocap.loop.seam_jump` (<= 1: no seam faster than the
  clip's own 99th-percentile per-frame motion; 0 without seams);
* ``root_drift_m`` / ``heading_off_deg``: :func:`rlfd_study.mocap.loop.root_drift` (in place:
  <= area_m, <= max_heading_deg);
* ``below_support_m`` / ``float_above_support_m``: :func:`rlfd_study.render.support.support_gap`
  (0, and <= a few cm);
* ``actors_span`` / ``actors_span_median``: :func:`rlfd_study.render.cameras.frame_span` of
  both actors in the fitted camera, over the whole clip and the median frame (>= 0.70 over the clip).

:func:`staging_metrics` is registered into :data:`rlfd_study.qa.metrics.METRICS` on import
(:data:`rlfd_study.qa.report.METRIC_MODULES`); it reads
``run.extra["staging"]`` (:class:`rlfd_study.study.skills.SkillStaging`) and
``run.extra["cfg"]`` and gives NaN where they are missing. The span builds the MuJoCo scene
once per staged motion (cached), the rest is numpy.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from rlfd_study.qa.metrics import register

if TYPE_CHECKING:
    from rlfd_study.render.pipeline import RenderSettings, Staging

COLUMNS = (
    "seam_jump",
    "root_drift_m",
    "heading_off_deg",
    "below_support_m",
    "float_above_support_m",
    "actors_span",
    "actors_span_median",
)
_SPAN_CACHE: dict[tuple, tuple[float, float]] = {}


def actors_span(
    motion: Any, support: Any, staging: Staging, settings: RenderSettings, every: int = 10
) -> tuple[float, float]:
    """(span over the whole clip, median per-frame span) of both actors in the fitted view of
    ``staging`` (its camera and distance) at the frame size of ``settings``, measured on
    every ``every``-th frame."""
    from types import SimpleNamespace

    from rlfd_study.render import pipeline as P
    from rlfd_study.render.cameras import frame_span
    from rlfd_study.render.scene import actor_points

    width, height, distance_m, robot = settings.width, settings.height, staging.distance_m, staging.robot
    key = (
        robot.name,
        motion.source,
        motion.n_frames,
        hash(motion.root_positions.tobytes()),
        str(staging.camera),
        width,
        height,
        distance_m,
        None if support is None else (support.pos, support.size),
    )
    if key not in _SPAN_CACHE:
        actors = P.default_actors(motion, distance_m, support=support, robot=robot)
        scene = P.stimulus_scene(replace(staging, actors=actors), settings)
        n = motion.n_frames
        still = SimpleNamespace(angles=np.repeat(robot.rest_pose[None], n, 0))
        q = P.frame_qpos(scene, actors, still)[::every]
        pts = np.stack([actor_points(scene, row[None]) for row in q])
        whole = float(frame_span(scene.camera, pts.reshape(1, -1, 3), width, height)[0])
        _SPAN_CACHE[key] = (whole, float(np.median(frame_span(scene.camera, pts, width, height))))
    return _SPAN_CACHE[key]


@register
def staging_metrics(run: Any) -> dict[str, float]:
    from rlfd_study.mocap.loop import root_drift, seam_jump
    from rlfd_study.render.support import support_gap
    from rlfd_study.study.skills import skill_camera

    st = run.extra.get("staging")
    cfg = run.extra.get("cfg")
    if st is None:
        return {c: math.nan for c in COLUMNS}
    props = [] if st.support is None else [st.support]
    drift, heading = root_drift(st.motion)
    below, floating = support_gap(st.motion, props)
    out = {
        "seam_jump": seam_jump(st.motion, st.seams, reference=st.clip),
        "root_drift_m": drift,
        "heading_off_deg": heading,
        "below_support_m": below,
        "float_above_support_m": floating,
        "actors_span": math.nan,
        "actors_span_median": math.nan,
    }
    if cfg is not None:
        r = cfg.render
        camera = skill_camera(cfg, st.skill)
        if isinstance(camera, str):  # a custom camera is used as given: its framing is the user's
            from rlfd_study.render.pipeline import RenderSettings, Staging

            staging = Staging(camera, float(r.distance_m), robot=run.robot)
            whole, median = actors_span(
                st.motion, st.support, staging, RenderSettings(width=int(r.width), height=int(r.height))
            )
            out["actors_span"], out["actors_span_median"] = whole, median
    return out
