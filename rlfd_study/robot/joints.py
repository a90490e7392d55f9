"""Pepper's actuated body joints: NAOqi names, ranges and velocity limits (pure data).

Values are SoftBank's URDF (``ros-naoqi/pepper_robot``), as tabulated in
``docs/pepper_kinematics.md`` (joint table); signs follow NAOqi (same file, signs).
``JOINT_NAMES`` is the order of every joint-angle array in this package (controller
output, trace columns, MJCF qpos mapping). The hands (LHand/RHand) are not angles and
are not driven by the engagement cues, so they are not listed.
"""

from __future__ import annotations

import numpy as np

#: name: (lower rad, upper rad, max velocity rad/s)
JOINT_TABLE: dict[str, tuple[float, float, float]] = {
    "HeadYaw": (-2.0857, 2.0857, 7.34),
    "HeadPitch": (-0.7069, 0.6370, 9.23),
    "LShoulderPitch": (-2.0857, 2.0857, 7.34),
    "LShoulderRoll": (0.0087, 1.5621, 9.23),
    "LElbowYaw": (-2.0857, 2.0857, 7.34),
    "LElbowRoll": (-1.5621, -0.0087, 9.23),
    "LWristYaw": (-1.8239, 1.8239, 17.38),
    "RShoulderPitch": (-2.0857, 2.0857, 7.34),
    "RShoulderRoll": (-1.5621, -0.0087, 9.23),
    "RElbowYaw": (-2.0857, 2.0857, 7.34),
    "RElbowRoll": (0.0087, 1.5621, 9.23),
    "RWristYaw": (-1.8239, 1.8239, 17.38),
    "HipRoll": (-0.5149, 0.5149, 2.27),
    "HipPitch": (-1.0385, 1.0385, 2.93),
    "KneePitch": (-0.5149, 0.5149, 2.93),
}

JOINT_NAMES: tuple[str, ...] = tuple(JOINT_TABLE)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(JOINT_NAMES)}
LOWER = np.array([JOINT_TABLE[n][0] for n in JOINT_NAMES])
UPPER = np.array([JOINT_TABLE[n][1] for n in JOINT_NAMES])
VELOCITY = np.array([JOINT_TABLE[n][2] for n in JOINT_NAMES])

#: ALRobotPosture "StandInit" (qiBullet's recorded values): the robot's rest pose, arms hanging.
STAND_INIT = np.array(
    [
        -0.008,
        -0.212,  # HeadYaw, HeadPitch
        1.580,
        0.117,
        -1.218,
        -0.518,
        -0.031,  # left arm
        1.580,
        -0.115,
        1.226,
        0.518,
        0.028,  # right arm
        -0.005,
        -0.026,
        0.000,  # HipRoll, HipPitch, KneePitch
    ]
)


def clamp(angles: np.ndarray) -> np.ndarray:
    """Clip angles (..., 15) to the joint ranges."""
    return np.clip(angles, LOWER, UPPER)


def hold_last_valid(values: np.ndarray, valid: np.ndarray, fallback) -> np.ndarray:
    """Where ``valid`` (T,) is False, hold the last valid value of ``values`` (T, ...);
    ``fallback`` before the first one. A vectorised forward fill over frames."""
    values = np.asarray(values)
    idx = np.where(valid, np.arange(len(values)), -1)
    np.maximum.accumulate(idx, out=idx)
    held = (idx >= 0).reshape((-1,) + (1,) * (values.ndim - 1))
    return np.where(held, values[np.maximum(idx, 0)], fallback)


def rate_limit(angles: np.ndarray, fps: float, start: np.ndarray | None = None) -> np.ndarray:
    """Limit frame-to-frame change of a (T, 15) trajectory to each joint's max velocity.

    A sequential filter (each frame depends on the one before), vectorised over joints.
    ``start`` is the pose before the first frame (default: the first frame itself).
    """
    angles = np.asarray(angles, dtype=float)
    out = np.empty_like(angles)
    step = VELOCITY / float(fps)
    prev = angles[0] if start is None else np.asarray(start, dtype=float)
    for t in range(angles.shape[0]):
        prev = prev + np.clip(angles[t] - prev, -step, step)
        out[t] = prev
    return out
