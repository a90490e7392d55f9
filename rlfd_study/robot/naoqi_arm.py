"""The closed-form arm angles of NAOqi's arm layout (Pepper and NAO): shoulder pitch, shoulder
roll, elbow yaw, elbow roll pointing the upper arm and forearm along given directions
(docs/pepper_kinematics.md 5.4). Pepper's hand-written kinematics and the generic chain read
from an MJCF both use it, each with its own elbow offset and elbow-frame pitch (pure numpy)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.robot.joints import hold_last_valid


def naoqi_arm_angles(
    upper: np.ndarray,
    forearm: np.ndarray,
    *,
    left: bool,
    delta: float,
    elbow_pitch: float,
    rest_pitch: float,
    rest_elbow_yaw: float,
) -> np.ndarray:
    """(T, 4) shoulder pitch, shoulder roll, elbow yaw, elbow roll from upper-arm and forearm
    unit directions (T, 3) in the torso frame. ``delta``: the shoulder roll the elbow's lateral
    offset adds (taken off); ``elbow_pitch``: the elbow frame's fixed pitch (undone). At the
    singularities (arm straight out sideways: pitch undefined; elbow straight: elbow yaw
    undefined) the last well-defined value is held, the rest pose's before it."""
    u, f = upper, forearm
    pitch = np.arctan2(-u[:, 2], u[:, 0])
    pitch = hold_last_valid(pitch, np.hypot(u[:, 0], u[:, 2]) > 0.05, rest_pitch)
    roll = np.arcsin(np.clip(u[:, 1], -1, 1)) - delta
    bicep = Rotation.from_euler("YZ", np.stack([pitch, roll], axis=1))  # Ry(pitch) Rz(roll)
    g = (Rotation.from_euler("y", -elbow_pitch) * bicep.inv()).apply(f)
    if left:
        elbow_roll = -np.arccos(np.clip(g[:, 0], -1, 1))
        elbow_yaw = np.arctan2(-g[:, 2], -g[:, 1])
    else:
        elbow_roll = np.arccos(np.clip(g[:, 0], -1, 1))
        elbow_yaw = np.arctan2(g[:, 2], g[:, 1])
    elbow_yaw = hold_last_valid(elbow_yaw, np.abs(elbow_roll) > 0.05, rest_elbow_yaw)
    return np.stack([pitch, roll, elbow_yaw, elbow_roll], axis=1)
