"""Attention point (world) -> HeadYaw/HeadPitch that aim Pepper's gaze axis at it.

Paper Fig. attention-tf: the attention point P_a^S lives in the sensor frame (here the
world frame of the scene); it is moved into the robot's frame, P_a^R = T_RS P_a^S, through
Pepper's base pose and its current leg joints (which tilt the torso that carries the neck),
see :func:`rlfd_study.robot.kinematics.world_to_torso`. The head angles then follow from
the exact closed form of docs/pepper_kinematics.md (gaze) with ``d = p - neck``::

    yaw   = atan2(d_y, d_x)
    pitch = asin(b / R) - atan2(d_z, rho),  rho = |d_xy|,  R = |d|   (positive = look down)

where ``b`` is the height of the gaze origin (the ``gaze`` site at the eye row) above the
HeadPitch axis, so the ray from the gaze site along the head x-axis passes through the
target. The angles are clamped to the joint ranges, and :func:`gaze_trajectory` limits them
to the head's velocity limits so gaze shifts are smooth.
"""

from __future__ import annotations

import numpy as np

from rlfd_study.robot.joints import JOINT_INDEX, LOWER, STAND_INIT, UPPER, hold_last_valid, rate_limit
from rlfd_study.robot.kinematics import GAZE_HEIGHT, NECK, world_to_torso

HEAD = [JOINT_INDEX["HeadYaw"], JOINT_INDEX["HeadPitch"]]
HEAD_LOWER = LOWER[HEAD]
HEAD_UPPER = UPPER[HEAD]


def look_at_torso(points_torso: np.ndarray, b: float = GAZE_HEIGHT) -> np.ndarray:
    """Unclamped (HeadYaw, HeadPitch) (..., 2) aiming the gaze ray at torso-frame points (..., 3).

    A point closer to the neck than ``b`` (inside the head) gets the pitch of ``R = b``.
    NaN points give NaN angles.
    """
    d = np.asarray(points_torso, dtype=float) - NECK
    rho = np.hypot(d[..., 0], d[..., 1])
    big_r = np.hypot(rho, d[..., 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.clip(b / big_r, -1.0, 1.0)
    yaw = np.arctan2(d[..., 1], d[..., 0])
    pitch = np.arcsin(ratio) - np.arctan2(d[..., 2], rho)
    return np.stack([yaw, pitch], axis=-1)


def clamp_head(head: np.ndarray) -> np.ndarray:
    """Clip (..., 2) HeadYaw/HeadPitch to the joint ranges (NaN stays NaN)."""
    return np.clip(head, HEAD_LOWER, HEAD_UPPER)


def _body(body_angles, n: int) -> np.ndarray:
    if body_angles is None:
        return STAND_INIT
    body = np.asarray(body_angles, dtype=float)
    if body.shape not in ((len(JOINT_INDEX),), (n, len(JOINT_INDEX))):
        raise ValueError(f"body_angles must be (15,) or ({n}, 15), got {body.shape}")
    return body


def gaze_angles(
    points_world: np.ndarray, body_angles, base_pos, base_yaw: float, *, clamp: bool = True
) -> np.ndarray:
    """Clamped (HeadYaw, HeadPitch) (T, 2) looking at world points (T, 3); NaN rows stay NaN.

    ``body_angles`` (T, 15) or (15,) supply the leg joints (None: StandInit's legs);
    ``clamp=False`` gives the angles before the joint ranges are applied.
    """
    points = np.asarray(points_world, dtype=float).reshape(-1, 3)
    body = _body(body_angles, points.shape[0])
    angles = look_at_torso(world_to_torso(points, body, base_pos, base_yaw))
    return clamp_head(angles) if clamp else angles


def gaze_trajectory(
    points_world: np.ndarray, body_angles, base_pos, base_yaw: float, fps: float, start=None
) -> np.ndarray:
    """Smooth gaze (T, 2) for an attention track (T, 3) in the world frame at ``fps``.

    Per frame: the clamped closed-form target of :func:`gaze_angles`; a NaN target (no
    attention point) holds the previous target. Then the head velocity limits (HeadYaw
    7.34, HeadPitch 9.23 rad/s) are applied sequentially from ``start`` (HeadYaw,
    HeadPitch; default: the first valid target, or StandInit's head if there is none).
    """
    target = gaze_angles(points_world, body_angles, base_pos, base_yaw)
    n = target.shape[0]
    if n == 0:
        return target
    valid = ~np.isnan(target).any(axis=1)
    if start is None:
        start = target[np.argmax(valid)] if valid.any() else STAND_INIT[HEAD]
    start = clamp_head(np.asarray(start, dtype=float))
    held = hold_last_valid(target, valid, start)  # the last valid target over NaN frames
    # joints.rate_limit works on full (T, 15) poses; only the head columns matter here.
    full = np.zeros((n, len(JOINT_INDEX)))
    full[:, HEAD] = held
    full_start = np.zeros(len(JOINT_INDEX))
    full_start[HEAD] = start
    return rate_limit(full, fps, start=full_start)[:, HEAD]
