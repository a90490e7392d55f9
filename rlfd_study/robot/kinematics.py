"""Pepper forward kinematics in plain numpy (no MuJoCo), for gaze and imitation.

The chain and numbers are those of the bundled ``pepper.xml`` (SoftBank's URDF re-rooted at
``base_footprint``, docs/pepper_kinematics.md: joint table, re-rooting); the tests check this module
against MuJoCo's FK of that file. Frames: x forward, y to the robot's left, z up.
``base_footprint`` is on the floor under the knee axis; the ``torso`` frame is the NAOqi
torso frame (0.820 m up at the zero pose). Angles are ``(..., 15)`` arrays in
:data:`rlfd_study.robot.joints.JOINT_NAMES` order; every function broadcasts over the
leading axes.

Re-rooted legs: ``T_base_torso = Tr(0,0,.334) Ry(-k) Tr(0,0,.268) Ry(-h) Tr(0,0,.079)
Rx(-r) Tr(-2e-5,0,.139)`` (k, h, r = KneePitch, HipPitch, HipRoll), the inverse of the
URDF's torso-to-footprint chain, so +HipPitch leans the torso back and +HipRoll tilts it
left, as on the real robot.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.robot.joints import JOINT_INDEX

# Offsets (m) from the URDF joint table (docs/pepper_kinematics.md).
TIBIA_Z = 0.334  #: base_footprint -> knee axis
THIGH = 0.268  #: knee axis -> HipPitch axis
HIP = 0.079  #: HipPitch axis -> HipRoll axis
TORSO_FROM_HIP = np.array([-0.00002, 0.0, 0.139])  #: HipRoll axis -> torso origin (in torso)
NECK = np.array([-0.038, 0.0, 0.1699])  #: HeadYaw/HeadPitch axes, torso frame
SHOULDER_L = np.array([-0.057, 0.14974, 0.08682])  #: LShoulderPitch/Roll, torso frame
SHOULDER_R = SHOULDER_L * [1.0, -1.0, 1.0]
ELBOW_L = np.array([0.1812, 0.015, 0.00013])  #: LElbowYaw origin in LBicep
ELBOW_R = ELBOW_L * [1.0, -1.0, 1.0]
ELBOW_PITCH = -0.157079  #: fixed -9 deg pre-rotation of the elbow frame
FOREARM = np.array([0.15, 0.0, 0.0])  #: elbow -> WristYaw origin
#: Gaze origin in the Head frame: the eye row (CameraDepth height), the ``gaze`` site of
#: pepper.xml. Its height above the HeadPitch axis is the ``b`` of the gaze closed form.
GAZE_ORIGIN = np.array([0.1, 0.0, 0.1194])
GAZE_HEIGHT = float(GAZE_ORIGIN[2])
HEAD_TOP = np.array([0.0041, 0.0, 0.2159])  #: HeadTouchMiddle frame, top of the head


class PepperPoints(NamedTuple):
    """FK result, all in the ``base_footprint`` frame; leading axes as the input angles."""

    torso_rot: np.ndarray  #: (..., 3, 3) torso frame axes (columns) in base_footprint
    torso_pos: np.ndarray  #: (..., 3) torso origin
    neck: np.ndarray  #: (..., 3) HeadYaw/HeadPitch axis intersection
    head_rot: np.ndarray  #: (..., 3, 3) Head frame (after HeadPitch); column 0 = gaze direction
    gaze: np.ndarray  #: (..., 3) gaze origin (the ``gaze`` site)
    head_top: np.ndarray  #: (..., 3)
    l_shoulder: np.ndarray
    l_elbow: np.ndarray
    l_wrist: np.ndarray
    r_shoulder: np.ndarray
    r_elbow: np.ndarray
    r_wrist: np.ndarray

    @property
    def gaze_dir(self) -> np.ndarray:
        """(..., 3) unit gaze direction (Head frame x-axis)."""
        return self.head_rot[..., :, 0]


def _rot(axis: str, angle: np.ndarray) -> np.ndarray:
    """Elementary rotation matrices (..., 3, 3) about ``axis`` for an array of angles."""
    angle = np.asarray(angle, dtype=float)
    return Rotation.from_euler(axis, angle.reshape(-1, 1)).as_matrix().reshape(angle.shape + (3, 3))


def _apply(rot: np.ndarray, vec: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", rot, vec)


def _angle(angles: np.ndarray, name: str) -> np.ndarray:
    return angles[..., JOINT_INDEX[name]]


def torso_transform(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Torso pose in ``base_footprint`` from the leg joints: ``(rot (...,3,3), pos (...,3))``.

    Only HipRoll, HipPitch and KneePitch of ``angles (..., 15)`` are used.
    """
    angles = np.asarray(angles, dtype=float)
    r_knee = _rot("y", -_angle(angles, "KneePitch"))
    r_hip = _rot("y", -_angle(angles, "HipPitch"))
    r_roll = _rot("x", -_angle(angles, "HipRoll"))
    r_hip_total = r_knee @ r_hip
    rot = r_hip_total @ r_roll
    pos = (
        np.array([0.0, 0.0, TIBIA_Z])
        + _apply(r_knee, np.array([0.0, 0.0, THIGH]))
        + _apply(r_hip_total, np.array([0.0, 0.0, HIP]))
        + _apply(rot, TORSO_FROM_HIP)
    )
    return rot, pos


def pepper_fk(angles: np.ndarray) -> PepperPoints:
    """Joint positions and frames of Pepper for ``angles (..., 15)`` (radians, JOINT_NAMES order)."""
    angles = np.asarray(angles, dtype=float)
    if angles.shape[-1:] != (len(JOINT_INDEX),):
        raise ValueError(f"angles must have shape (..., {len(JOINT_INDEX)}), got {angles.shape}")
    t_rot, t_pos = torso_transform(angles)

    def in_base(vec_torso: np.ndarray) -> np.ndarray:
        return t_pos + _apply(t_rot, vec_torso)

    head_rot = t_rot @ _rot("z", _angle(angles, "HeadYaw")) @ _rot("y", _angle(angles, "HeadPitch"))
    neck = in_base(NECK)

    def arm(side: str, shoulder_off: np.ndarray, elbow_off: np.ndarray):
        shoulder = in_base(shoulder_off)
        r_bicep = (
            t_rot
            @ _rot("y", _angle(angles, f"{side}ShoulderPitch"))
            @ _rot("z", _angle(angles, f"{side}ShoulderRoll"))
        )
        elbow = shoulder + _apply(r_bicep, elbow_off)
        r_forearm = (
            r_bicep
            @ _rot("y", np.full(angles.shape[:-1], ELBOW_PITCH))
            @ _rot("x", _angle(angles, f"{side}ElbowYaw"))
            @ _rot("z", _angle(angles, f"{side}ElbowRoll"))
        )
        wrist = elbow + _apply(r_forearm, FOREARM)
        return shoulder, elbow, wrist

    l_sh, l_el, l_wr = arm("L", SHOULDER_L, ELBOW_L)
    r_sh, r_el, r_wr = arm("R", SHOULDER_R, ELBOW_R)
    return PepperPoints(
        torso_rot=t_rot,
        torso_pos=t_pos,
        neck=neck,
        head_rot=head_rot,
        gaze=neck + _apply(head_rot, GAZE_ORIGIN),
        head_top=neck + _apply(head_rot, HEAD_TOP),
        l_shoulder=l_sh,
        l_elbow=l_el,
        l_wrist=l_wr,
        r_shoulder=r_sh,
        r_elbow=r_el,
        r_wrist=r_wr,
    )


def world_to_base(points_world: np.ndarray, base_pos, base_yaw: float) -> np.ndarray:
    """World points (..., 3) into the ``base_footprint`` frame of a Pepper at ``base_pos``, ``base_yaw``."""
    rel = np.asarray(points_world, dtype=float) - np.asarray(base_pos, dtype=float)
    c, s = np.cos(base_yaw), np.sin(base_yaw)
    # R_z(yaw)^T @ rel
    return np.stack(
        [c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1], rel[..., 2]], axis=-1
    )


def world_to_torso(points_world: np.ndarray, angles: np.ndarray, base_pos, base_yaw: float) -> np.ndarray:
    """World (sensor-frame) points (..., 3) into Pepper's torso frame (paper Fig. attention-tf).

    ``angles`` (..., 15) or (15,) give the leg joints, which move the torso over the fixed
    base; ``base_pos`` (3,) and ``base_yaw`` (rad, about world z) place ``base_footprint``.
    """
    t_rot, t_pos = torso_transform(angles)
    rel = world_to_base(points_world, base_pos, base_yaw) - t_pos
    return np.einsum("...ji,...j->...i", t_rot, rel)
