"""Attention point (world) -> head yaw/pitch that aim the robot's gaze axis at it.

Paper Fig. attention-tf: the attention point P_a^S lives in the sensor frame (here the
world frame of the scene); it is moved into the robot's frame, P_a^R = T_RS P_a^S, through
the robot's base pose and its current leg joints (which tilt the torso that carries the neck),
see :meth:`rlfd_study.robot.model.Robot.world_to_torso`. The head angles then follow from
the exact closed form of docs/pepper_kinematics.md (gaze) with ``d = p - neck``::

    yaw   = atan2(d_y, d_x)
    pitch = asin(b / R) - atan2(d_z, rho),  rho = |d_xy|,  R = |d|   (positive = look down)

where ``b`` is the height of the gaze origin (the gaze site at the eye row) above the
pitch axis (``robot.kinematics.gaze_height``; the neck is ``robot.kinematics.neck``), so the
ray from the gaze site along the head x-axis passes through the target. The angles are clamped to the joint ranges, and :func:`gaze_trajectory` limits them
to the head's velocity limits so gaze shifts are smooth.
"""

from __future__ import annotations

import numpy as np

from rlfd_study.robot.joints import hold_last_valid
from rlfd_study.robot.model import Robot


def look_at_torso(points_torso: np.ndarray, neck: np.ndarray, b: float) -> np.ndarray:
    """Unclamped (yaw, pitch) (..., 2) aiming the gaze ray at torso-frame points (..., 3),
    for a head turning about ``neck`` (torso frame) with its gaze origin ``b`` above the pitch axis.

    A point closer to the neck than ``b`` (inside the head) gets the pitch of ``R = b``.
    NaN points give NaN angles.
    """
    d = np.asarray(points_torso, dtype=float) - neck
    rho = np.hypot(d[..., 0], d[..., 1])
    big_r = np.hypot(rho, d[..., 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.clip(b / big_r, -1.0, 1.0)
    yaw = np.arctan2(d[..., 1], d[..., 0])
    pitch = np.arcsin(ratio) - np.arctan2(d[..., 2], rho)
    return np.stack([yaw, pitch], axis=-1)


def clamp_head(robot: Robot, head: np.ndarray) -> np.ndarray:
    """Clip (..., 2) head yaw/pitch to the joint ranges (NaN stays NaN)."""
    return np.clip(head, robot.lower[robot.head], robot.upper[robot.head])


def _body(robot: Robot, body_angles, n: int) -> np.ndarray:
    if body_angles is None:
        return robot.rest_pose
    body = np.asarray(body_angles, dtype=float)
    k = robot.n_joints
    if body.shape not in ((k,), (n, k)):
        raise ValueError(f"body_angles must be ({k},) or ({n}, {k}), got {body.shape}")
    return body


def gaze_angles(
    robot: Robot, points_world: np.ndarray, body_angles, base_pos, base_yaw: float, *, clamp: bool = True
) -> np.ndarray:
    """Clamped (yaw, pitch) (T, 2) of ``robot``'s head looking at world points (T, 3); NaN
    rows stay NaN.

    ``body_angles`` (T, n_joints) or (n_joints,) supply the leg joints (None: the rest
    pose's legs); ``clamp=False`` gives the angles before the joint ranges are applied.
    """
    points = np.asarray(points_world, dtype=float).reshape(-1, 3)
    body = _body(robot, body_angles, points.shape[0])
    kin = robot.kinematics
    angles = look_at_torso(robot.world_to_torso(points, body, base_pos, base_yaw), kin.neck, kin.gaze_height)
    return clamp_head(robot, angles) if clamp else angles


def gaze_trajectory(
    robot: Robot, points_world: np.ndarray, body_angles, base_pos, base_yaw: float, fps: float, start=None
) -> np.ndarray:
    """Smooth gaze (T, 2) for an attention track (T, 3) in the world frame at ``fps``.

    Per frame: the clamped closed-form target of :func:`gaze_angles`; a NaN target (no
    attention point) holds the previous target. Then the head velocity limits (Pepper:
    HeadYaw 7.34, HeadPitch 9.23 rad/s) are applied sequentially from ``start`` (yaw,
    pitch; default: the first valid target, or the rest pose's head if there is none).
    """
    head = robot.head
    target = gaze_angles(robot, points_world, body_angles, base_pos, base_yaw)
    n = target.shape[0]
    if n == 0:
        return target
    valid = ~np.isnan(target).any(axis=1)
    if start is None:
        start = target[np.argmax(valid)] if valid.any() else robot.rest_pose[head]
    start = clamp_head(robot, np.asarray(start, dtype=float))
    held = hold_last_valid(target, valid, start)  # the last valid target over NaN frames
    # Robot.rate_limit works on full (T, n_joints) poses; only the head columns matter here.
    full = np.zeros((n, robot.n_joints))
    full[:, head] = held
    full_start = np.zeros(robot.n_joints)
    full_start[head] = start
    return robot.rate_limit(full, fps, start=full_start)[:, head]
