"""What the rest of the package knows about a robot: one :class:`Robot` value.

Engagement, rendering and QA take a ``Robot`` and never ask which one it is. A robot is
one folder of package data (``rlfd_study/data/robots/<name>/``: MJCF, scene, correspondence,
``robot.yaml``, read by :mod:`.description`) plus its forward kinematics (a
:class:`Kinematics`), put together by :mod:`.registry` (``load_robot(name)``).

Conventions every robot follows: joint-angle arrays are ``(..., n_joints)`` in
:attr:`Robot.joint_names` order, radians; the MJCF's root body stands on the floor facing
+x; frames are x forward, y to the robot's left, z up.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np

from rlfd_study.robot import joints as J
from rlfd_study.robot import mjcf


class BasePose(NamedTuple):
    """Where the robot's root body stands in the world: position (3,) and yaw (rad, about z)."""

    pos: np.ndarray
    yaw: float


class BodyPoints(NamedTuple):
    """Forward kinematics result, all in the root body's frame; leading axes as the angles'."""

    torso_rot: np.ndarray  #: (..., 3, 3) torso frame axes (columns)
    torso_pos: np.ndarray  #: (..., 3) torso origin
    neck: np.ndarray  #: (..., 3) head yaw/pitch axis intersection
    head_rot: np.ndarray  #: (..., 3, 3) head frame (after the pitch joint); column 0 = gaze direction
    gaze: np.ndarray  #: (..., 3) gaze origin (the gaze site)
    head_top: np.ndarray  #: (..., 3)
    l_shoulder: np.ndarray
    l_elbow: np.ndarray
    l_wrist: np.ndarray
    r_shoulder: np.ndarray
    r_elbow: np.ndarray
    r_wrist: np.ndarray

    @property
    def gaze_dir(self) -> np.ndarray:
        """(..., 3) unit gaze direction (head frame x-axis)."""
        return self.head_rot[..., :, 0]


class Kinematics(Protocol):
    """A robot's forward kinematics in plain numpy (tested against MuJoCo's on its MJCF).

    ``neck`` (3,): the head's yaw/pitch axes' intersection in the torso frame; ``gaze_height``:
    the gaze origin's height above the pitch axis (the ``b`` of the gaze closed form)."""

    @property
    def neck(self) -> np.ndarray: ...

    @property
    def gaze_height(self) -> float: ...

    def fk(self, angles: np.ndarray) -> BodyPoints:
        """Joint positions and frames for ``angles (..., n_joints)``."""
        ...

    def torso_transform(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Torso pose in the root frame: ``(rot (..., 3, 3), pos (..., 3))``."""
        ...

    def arm_angles(self, upper: np.ndarray, forearm: np.ndarray, side: str) -> np.ndarray:
        """The arm chain's four angles (T, 4) pointing the upper arm and forearm along unit
        directions (T, 3) in the torso frame (the direction method of imitation)."""
        ...


def world_to_base(points_world: np.ndarray, base_pos: Any, base_yaw: float) -> np.ndarray:
    """World points (..., 3) into the frame of a root body at ``base_pos``, ``base_yaw``."""
    rel = np.asarray(points_world, dtype=float) - np.asarray(base_pos, dtype=float)
    c, s = np.cos(base_yaw), np.sin(base_yaw)
    # R_z(yaw)^T @ rel
    return np.stack(
        [c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1], rel[..., 2]], axis=-1
    )


@dataclass(frozen=True, eq=False)
class Robot:
    """One robot, as engagement, rendering and QA use it (compared by identity: the
    registry hands out one value per robot)."""

    #: registry key and the name prefix of its bodies in a stimulus scene (``<name>/``)
    name: str
    #: how messages name it ("Pepper")
    title: str
    #: joint names in array order (every joint-angle array of the package)
    joint_names: tuple[str, ...]
    #: (n_joints,) lower joint limits, rad
    lower: np.ndarray
    #: (n_joints,) upper joint limits, rad
    upper: np.ndarray
    #: (n_joints,) velocity limits, rad/s
    velocity: np.ndarray
    #: the MJCF of the robot alone (root body on the floor, facing +x)
    mjcf: Path
    #: the MJCF scene that includes it (floor, light, cameras)
    scene: Path
    #: the default human-to-robot joint correspondence (Algorithm 2's input)
    correspondence: Path
    #: the MJCF's root body
    root_body: str
    #: the MJCF site whose x-axis is the gaze direction
    gaze_site: str
    #: [yaw, pitch] indices of the head joints (index lists, ready for ``angles[:, robot.head]``)
    head: list[int]
    #: "L" / "R": [shoulder pitch, shoulder roll, elbow yaw, elbow roll] indices ([] for a missing arm)
    arms: Mapping[str, list[int]]
    #: [pitch, roll] indices of the joints that lean the torso (+pitch back, +roll left); [] for none
    trunk: list[int]
    #: (n_joints,) the rest pose (Pepper: StandInit)
    rest_pose: np.ndarray
    #: (K, n_joints) poses spanning its reach, kept in view by the camera fit
    envelope: np.ndarray
    #: the joint groups QA reports, name -> indices (in report order)
    groups: Mapping[str, list[int]]
    #: the MJCF body at each :class:`BodyPoints` point (what its FK is checked against)
    fk_bodies: Mapping[str, str]
    #: its forward kinematics
    kinematics: Kinematics
    #: the height (m) of the platform it stands on in a stimulus (0: the floor; NAO: a table)
    platform_m: float = 0.0
    #: how far (m) it stands toward the audience (-y, the side the cameras film from) off the
    #: instructor's line, turned to face the instructor (0: on the line; NAO: nearer the camera)
    downstage_m: float = 0.0
    #: the files it is built from (robot.yaml, its MJCF or URDF, the URDF's meshes): what the
    #: inputs hash of a study covers for a lab's robot folder
    files: tuple[Path, ...] = ()

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def prefix(self) -> str:
        """The name prefix of its bodies, joints and sites in a composed scene."""
        return f"{self.name}/"

    def index(self, name: str) -> int:
        """The array index of joint ``name`` (KeyError for a joint it does not have)."""
        return self.joint_names.index(name) if name in self.joint_names else _missing(self, name)

    def clamp(self, angles: np.ndarray) -> np.ndarray:
        """Clip angles (..., n_joints) to the joint ranges."""
        return np.clip(angles, self.lower, self.upper)

    def rate_limit(self, angles: np.ndarray, fps: float, start: np.ndarray | None = None) -> np.ndarray:
        """A (T, n_joints) trajectory with each joint's frame-to-frame change within its
        velocity limit, from ``start`` (default: the first frame)."""
        return J.rate_limit(angles, self.velocity, fps, start)

    def base_pose(self, distance_m: float) -> BasePose:
        """Where it stands in a stimulus: at ``(distance, -downstage, platform)`` facing the
        instructor at the origin (who faces +x), on the floor or on its platform's top; with
        ``downstage_m`` 0 (Pepper) at ``(distance, 0, 0)`` facing -x."""
        d, side = float(distance_m), float(self.downstage_m)
        return BasePose(np.array([d, -side, float(self.platform_m)]), float(np.pi - np.arctan2(side, d)))

    def world_to_torso(self, points_world: np.ndarray, angles: np.ndarray, base_pos: Any, base_yaw: float):
        """World points (..., 3) into its torso frame (paper Fig. attention-tf); ``angles``
        (..., n_joints) or (n_joints,) move the torso over the root body at ``base_pos``, ``base_yaw``."""
        t_rot, t_pos = self.kinematics.torso_transform(angles)
        rel = world_to_base(points_world, base_pos, base_yaw) - t_pos
        return np.einsum("...ji,...j->...i", t_rot, rel)

    def qpos_addresses(self, model: Any, prefix: str = "") -> np.ndarray:
        """qpos index (n_joints,) of each joint in ``model``, for ``data.qpos[addr] = angles``."""
        return mjcf.qpos_addresses(model, self.joint_names, prefix, self.title)


def _missing(robot: Robot, name: str) -> int:
    raise KeyError(f"{robot.title} has no joint {name!r}")
