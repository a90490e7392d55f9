"""The robots a study can name (``robot:`` in the study YAML): name -> :class:`~.model.Robot`.

Each entry is a folder of package data (``rlfd_study/data/robots/<name>/``) and the
function that builds the robot from it (its forward kinematics is code). A new robot is one
such folder and one entry in :data:`ROBOTS`.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from pathlib import Path

from rlfd_study.robot import pepper
from rlfd_study.robot.model import Robot

#: name -> builder(folder) -> Robot
ROBOTS: dict[str, Callable[[Path], Robot]] = {"pepper": pepper.build}
#: the robot of a study that names none
DEFAULT_ROBOT = "pepper"


@cache
def load_robot(name: str = DEFAULT_ROBOT) -> Robot:
    """The registered robot ``name`` (one value per name: built once, then cached)."""
    from rlfd_study.data import ROBOTS_DIR
    from rlfd_study.errors import unknown_name

    if name not in ROBOTS:
        raise unknown_name("robot", name, ROBOTS, where="the registry has", field="robot")
    return ROBOTS[name](ROBOTS_DIR / name)
