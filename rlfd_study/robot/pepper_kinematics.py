"""Pepper's forward kinematics in plain numpy (no MuJoCo): its :class:`~.model.Kinematics`.

The chain and numbers are those of the bundled ``pepper.xml`` (SoftBank's URDF re-rooted at
``base_footprint``, docs/pepper_kinematics.md: joint table, re-rooting); the tests check this module
against MuJoCo's FK of that file. Frames: x forward, y to the robot's left, z up.
``base_footprint`` is on the floor under the knee axis; the ``torso`` frame is the NAOqi
torso frame (0.820 m up at the zero pose). Angles are ``(..., 15)`` arrays in the order of
Pepper's ``robot.yaml`` (:attr:`PepperKinematics.index` maps the names); every function
broadcasts over the leading axes. :meth:`PepperKinematics.arm_angles` is the closed-form
inverse of the arm chain (docs/pepper_kinematics.md, arm angles from directions).

Re-rooted legs: ``T_base_torso = Tr(0,0,.334) Ry(-k) Tr(0,0,.268) Ry(-h) Tr(0,0,.079)
Rx(-r) Tr(-2e-5,0,.139)`` (k, h, r = KneePitch, HipPitch, HipRoll), the inverse of the
URDF's torso-to-footprint chain, so +HipPitch leans the torso back and +HipRoll tilts it
left, as on the real robot.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.robot.model import BodyPoints
from rlfd_study.robot.naoqi_arm import naoqi_arm_angles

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


def _rot(axis: str, angle: np.ndarray) -> np.ndarray:
    """Elementary rotation matrices (..., 3, 3) about ``axis`` for an array of angles."""
    angle = np.asarray(angle, dtype=float)
    return Rotation.from_euler(axis, angle.reshape(-1, 1)).as_matrix().reshape(angle.shape + (3, 3))


def _apply(rot: np.ndarray, vec: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", rot, vec)


_ELBOW_PRE = 0.157079  # the elbow frame's fixed -9 degree pitch, undone in arm_angles
_DELTA = float(np.arctan2(0.015, 0.1812))  # the elbow's 1.5 cm lateral offset (ELBOW_L)


@dataclass(frozen=True, eq=False)
class PepperKinematics:
    """Pepper's FK over angle arrays whose columns ``index`` names (joint -> column), and
    ``rest`` (the rest pose, whose arm angles hold at the arm's singularities)."""

    index: Mapping[str, int]
    rest: np.ndarray
    neck = NECK  # the Kinematics attributes (constants of the model, not fields)
    gaze_height = GAZE_HEIGHT

    def _angle(self, angles: np.ndarray, name: str) -> np.ndarray:
        return angles[..., self.index[name]]

    def torso_transform(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Torso pose in ``base_footprint`` from the leg joints: ``(rot (...,3,3), pos (...,3))``.

        Only HipRoll, HipPitch and KneePitch of ``angles (..., 15)`` are used.
        """
        angles = np.asarray(angles, dtype=float)
        r_knee = _rot("y", -self._angle(angles, "KneePitch"))
        r_hip = _rot("y", -self._angle(angles, "HipPitch"))
        r_roll = _rot("x", -self._angle(angles, "HipRoll"))
        r_hip_total = r_knee @ r_hip
        rot = r_hip_total @ r_roll
        pos = (
            np.array([0.0, 0.0, TIBIA_Z])
            + _apply(r_knee, np.array([0.0, 0.0, THIGH]))
            + _apply(r_hip_total, np.array([0.0, 0.0, HIP]))
            + _apply(rot, TORSO_FROM_HIP)
        )
        return rot, pos

    def fk(self, angles: np.ndarray) -> BodyPoints:
        """Joint positions and frames of Pepper for ``angles (..., 15)`` (radians)."""
        angles = np.asarray(angles, dtype=float)
        if angles.shape[-1:] != (len(self.index),):
            raise ValueError(f"angles must have shape (..., {len(self.index)}), got {angles.shape}")
        t_rot, t_pos = self.torso_transform(angles)
        a = self._angle

        def in_base(vec_torso: np.ndarray) -> np.ndarray:
            return t_pos + _apply(t_rot, vec_torso)

        head_rot = t_rot @ _rot("z", a(angles, "HeadYaw")) @ _rot("y", a(angles, "HeadPitch"))
        neck = in_base(NECK)

        def arm(side: str, shoulder_off: np.ndarray, elbow_off: np.ndarray):
            shoulder = in_base(shoulder_off)
            r_bicep = (
                t_rot
                @ _rot("y", a(angles, f"{side}ShoulderPitch"))
                @ _rot("z", a(angles, f"{side}ShoulderRoll"))
            )
            elbow = shoulder + _apply(r_bicep, elbow_off)
            r_forearm = (
                r_bicep
                @ _rot("y", np.full(angles.shape[:-1], ELBOW_PITCH))
                @ _rot("x", a(angles, f"{side}ElbowYaw"))
                @ _rot("z", a(angles, f"{side}ElbowRoll"))
            )
            wrist = elbow + _apply(r_forearm, FOREARM)
            return shoulder, elbow, wrist

        l_sh, l_el, l_wr = arm("L", SHOULDER_L, ELBOW_L)
        r_sh, r_el, r_wr = arm("R", SHOULDER_R, ELBOW_R)
        return BodyPoints(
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

    def arm_angles(self, upper: np.ndarray, forearm: np.ndarray, side: str) -> np.ndarray:
        """ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll (T, 4) from upper-arm and forearm
        unit directions (T, 3) in the torso frame (closed form, docs/pepper_kinematics.md 5.4).

        At the singularities (arm straight out sideways: pitch undefined; elbow straight:
        elbow yaw undefined) the last well-defined value is held (the rest pose's before it).
        """
        left = side == "L"
        return naoqi_arm_angles(
            upper,
            forearm,
            left=left,
            delta=_DELTA if left else -_DELTA,
            elbow_pitch=-_ELBOW_PRE,
            rest_pitch=self.rest[self.index[f"{side}ShoulderPitch"]],
            rest_elbow_yaw=self.rest[self.index[f"{side}ElbowYaw"]],
        )
