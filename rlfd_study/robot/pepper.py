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
    return d.robot(PepperKinematics(d.index, d.rest_pose))
