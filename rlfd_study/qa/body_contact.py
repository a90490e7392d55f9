"""Frames where the robot's arms pass through its own body (Pepper's forearms through its
chest tablet in boxing AI): the QA column ``arm_in_body``, the share of frames in which a geom
of an arm sinks more than :data:`~rlfd_study.robot.body_geoms.DEPTH_M` into a geom of the rest
of the robot, measured exactly by MuJoCo on the pairs :mod:`rlfd_study.robot.body_geoms` reads
from the robot's own MJCF (any robot). Registered into :data:`rlfd_study.qa.metrics.METRICS` on
import (:data:`rlfd_study.qa.report.METRIC_MODULES`).
"""

from __future__ import annotations

import numpy as np

from rlfd_study.qa.metrics import StimulusRun, register
from rlfd_study.robot.body_geoms import DEPTH_M, DIST_MAX, arm_body_geoms


def arm_in_body(robot, angles: np.ndarray) -> np.ndarray:
    """(T,) bool: the frames of ``angles`` (T, n_joints) in which an arm is inside the body."""
    import mujoco

    geoms = arm_body_geoms(robot)
    model = geoms.model
    data = mujoco.MjData(model)
    fromto = np.zeros(6)
    inside = np.zeros(len(angles), dtype=bool)
    for t, pose in enumerate(angles):
        data.qpos[geoms.addr] = pose
        mujoco.mj_kinematics(model, data)
        inside[t] = any(
            mujoco.mj_geomDistance(model, data, a, b, DIST_MAX, fromto) < -DEPTH_M for a, b in geoms.pairs
        )
    return inside


@register
def body_contact_metrics(run: StimulusRun) -> dict[str, float]:
    """``arm_in_body``: the share of frames with an arm through the robot's own body."""
    return {"arm_in_body": float(np.mean(arm_in_body(run.robot, run.trajectory.angles)))}
