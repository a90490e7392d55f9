"""Frames where the robot's arms pass through its own body (Pepper's forearms through its
chest tablet in boxing AI): the QA column ``arm_in_body``, the share of frames in which a geom
of an arm sinks more than :data:`DEPTH_M` into a geom of the rest of the robot.

Read from the robot's own MJCF (any robot): the arm geoms are those of the bodies at and below
each arm's first joint; the others are every geom outside the arms. A pair already touching in
the rest pose (the shoulder in its socket) is left out. Registered into
:data:`rlfd_study.qa.metrics.METRICS` on import (:data:`rlfd_study.qa.report.METRIC_MODULES`).
"""

from __future__ import annotations

import functools

import numpy as np

from rlfd_study.qa.metrics import StimulusRun, register

#: how deep an arm geom must sink into the body to count (m): more than the graze of a surface
DEPTH_M = 0.01
#: the distance beyond which two geoms are not measured further (m)
_DIST_MAX = 0.05


def _subtree(model, body: int) -> set[int]:
    """``body`` and every body below it."""
    below = {body}
    for b in range(body + 1, model.nbody):
        if int(model.body_parentid[b]) in below:
            below.add(b)
    return below


@functools.lru_cache(maxsize=4)
def _pairs(mjcf: str, arm_joints: tuple[str, ...], joints: tuple[str, ...], rest: tuple[float, ...]):
    """(model, qpos addresses, [(arm geom, body geom)]) of the pairs apart in the rest pose."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(mjcf)
    arm_bodies: set[int] = set()
    for name in arm_joints:
        arm_bodies |= _subtree(model, int(model.jnt_bodyid[model.joint(name).id]))
    arm = [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in arm_bodies]
    body = [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) not in arm_bodies | {0}]
    addr = np.array([model.joint(n).qposadr[0] for n in joints], dtype=int)
    data = mujoco.MjData(model)
    data.qpos[addr] = rest
    mujoco.mj_kinematics(model, data)
    fromto = np.zeros(6)
    pairs = [
        (a, b)
        for a in arm
        for b in body
        if mujoco.mj_geomDistance(model, data, a, b, _DIST_MAX, fromto) > -DEPTH_M
    ]
    return model, addr, pairs


def arm_in_body(robot, angles: np.ndarray) -> np.ndarray:
    """(T,) bool: the frames of ``angles`` (T, n_joints) in which an arm is inside the body."""
    import mujoco

    first = tuple(robot.joint_names[cols[0]] for cols in robot.arms.values())
    model, addr, pairs = _pairs(
        str(robot.mjcf), first, tuple(robot.joint_names), tuple(map(float, robot.rest_pose))
    )
    data = mujoco.MjData(model)
    fromto = np.zeros(6)
    inside = np.zeros(len(angles), dtype=bool)
    for t, pose in enumerate(angles):
        data.qpos[addr] = pose
        mujoco.mj_kinematics(model, data)
        inside[t] = any(
            mujoco.mj_geomDistance(model, data, a, b, _DIST_MAX, fromto) < -DEPTH_M for a, b in pairs
        )
    return inside


@register
def body_contact_metrics(run: StimulusRun) -> dict[str, float]:
    """``arm_in_body``: the share of frames with an arm through the robot's own body."""
    return {"arm_in_body": float(np.mean(arm_in_body(run.robot, run.trajectory.angles)))}
