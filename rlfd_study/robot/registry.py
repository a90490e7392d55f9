"""The robots a study can name (``robot:`` in the study YAML): name -> :class:`~.model.Robot`.

Each entry is a folder of package data (``rlfd_study/data/robots/<name>/``) and the
function that builds the robot from it. Pepper's forward kinematics is its own code; NAO's
is read from its MJCF's frames (:mod:`.folder`), as is that of a lab's own robot, whose
folder a study names by its path (:func:`load_robot` takes a folder too). A new bundled robot
is one such folder and one entry in :data:`ROBOTS`.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from pathlib import Path

from rlfd_study.robot import folder, pepper
from rlfd_study.robot.model import Robot

#: name -> builder(folder) -> Robot
ROBOTS: dict[str, Callable[[Path], Robot]] = {"pepper": pepper.build, "nao": folder.build}
#: the robot of a study that names none
DEFAULT_ROBOT = "pepper"


def is_robot_folder(name: str) -> bool:
    """Whether ``robot:`` names a folder (a path) rather than a registered robot."""
    return name not in ROBOTS and ("/" in name or "\\" in name or name.startswith("."))


@cache
def load_robot(name: str = DEFAULT_ROBOT) -> Robot:
    """The registered robot ``name``, or the robot of the folder at path ``name`` (one value
    per name: built once, then cached). A folder's problems: one InputError naming them all."""
    from rlfd_study.data import ROBOTS_DIR
    from rlfd_study.errors import unknown_name

    if is_robot_folder(name):
        return folder.build(Path(name))
    if name not in ROBOTS:
        raise unknown_name("robot", name, ROBOTS, where="the registry has", field="robot")
    return ROBOTS[name](ROBOTS_DIR / name)
