"""Pepper as a :class:`~.model.Robot`: the bundled folder ``rlfd_study/data/robots/pepper/``
(``robot.yaml``, ``pepper.xml``, ``scene.xml``, ``correspondence.yaml``) with Pepper's own
forward kinematics (:mod:`.pepper_kinematics`). docs/pepper_kinematics.md has the numbers
and conventions: joints carry the NAOqi names, bodies the URDF link names, the root body
``base_footprint`` stands on the floor under the knee axis.
"""

from __future__ import annotations

from pathlib import Path

from rlfd_study.robot.description import read_description
from rlfd_study.robot.model import Robot
from rlfd_study.robot.pepper_kinematics import PepperKinematics


def build(folder: Path) -> Robot:
    """Pepper from its folder of package data."""
    d = read_description(folder / "robot.yaml")
    c = d.chains
    return Robot(
        name=d.name,
        title=d.title,
        joint_names=d.joint_names,
        lower=d.lower,
        upper=d.upper,
        velocity=d.velocity,
        mjcf=d.mjcf,
        scene=d.scene,
        correspondence=d.correspondence,
        root_body=d.root_body,
        gaze_site=d.gaze_site,
        head=c["head"],
        arms={"L": c["left_arm"], "R": c["right_arm"]},
        trunk=c["trunk"],
        rest_pose=d.rest_pose,
        envelope=d.envelope,
        groups=d.groups,
        fk_bodies=d.fk_bodies,
        kinematics=PepperKinematics(d.index, d.rest_pose),
    )
