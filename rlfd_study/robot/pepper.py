"""The MJCF Pepper (``rlfd_study/data/robots/pepper.xml``): where it is, loading, qpos addresses,
scene placement.

Putting Pepper into a scene (render layer): :func:`pepper_fragments` returns the model's
``asset``, ``default``, ``worldbody`` and ``custom`` children as MJCF strings with every
name and class prefixed, and the root body ``<prefix>base_footprint`` placed at ``pos`` with
``yaw`` about z. Paste each string inside the scene's element of the same name; the scene
must use ``<compiler angle="radian"/>`` (the joint ranges are radians)::

    pos, yaw = base_pose(1.5)
    f = pepper_fragments("pepper/", pos=pos, yaw=yaw)
    xml = f'''<mujoco><compiler angle="radian"/>
      <asset>{f.asset}</asset><default>{f.default}</default>
      <worldbody>...floor, instructor...{f.worldbody}</worldbody><custom>{f.custom}</custom></mujoco>'''
    model = mujoco.MjModel.from_xml_string(xml)
    data.qpos[qpos_addresses(model, "pepper/")] = angles   # (15,) in JOINT_NAMES order

The gaze frame is the site ``<prefix>gaze`` (x-axis = gaze direction; its height above the
neck axis is :data:`rlfd_study.robot.kinematics.GAZE_HEIGHT`). MuJoCo is imported inside the
functions that need it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

# the bundled model files (rlfd_study/data/robots, found through importlib.resources)
from rlfd_study.data import PEPPER_XML, ROBOTS_DIR, SCENE_XML  # noqa: F401 - re-exported
from rlfd_study.robot.joints import JOINT_NAMES

GAZE_SITE = "gaze"

# Attributes that hold a name, per MJCF element, and attributes that refer to one.
_NAMED = {"body", "joint", "geom", "site", "camera", "light", "material", "texture", "mesh", "numeric"}
_REFS = ("class", "childclass", "material", "mesh", "texture")


class BasePose(NamedTuple):
    """Where ``base_footprint`` stands in the world: position (3,) and yaw (rad, about z)."""

    pos: np.ndarray
    yaw: float


@dataclass(frozen=True)
class PepperFragments:
    """MJCF children of ``asset``, ``default``, ``worldbody`` and ``custom`` for one Pepper."""

    asset: str
    default: str
    worldbody: str
    custom: str


def _require(path: Path) -> Path:
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} not found: give the path of an MJCF file (the bundled Pepper is {PEPPER_XML})"
        )
    return path


def load_model(path: Path | str = PEPPER_XML):
    """Compile the bundled ``pepper.xml`` (or a scene that includes it) into an ``mujoco.MjModel``."""
    import mujoco

    return mujoco.MjModel.from_xml_path(str(_require(Path(path))))


def qpos_addresses(model, prefix: str = "") -> np.ndarray:
    """qpos index (15,) of each joint of :data:`JOINT_NAMES`, for ``data.qpos[addr] = angles``."""
    missing = [n for n in JOINT_NAMES if _joint_id(model, prefix + n) < 0]
    if missing:
        raise ValueError(f"model has no Pepper joints {[prefix + n for n in missing]}")
    return np.array([model.joint(prefix + n).qposadr[0] for n in JOINT_NAMES], dtype=int)


def velocity_limits(model, prefix: str = "") -> np.ndarray:
    """Max joint velocity (rad/s, JOINT_NAMES order) recorded in the model's custom numerics."""
    return np.array([model.numeric(f"{prefix}velocity/{n}").data[0] for n in JOINT_NAMES])


def _joint_id(model, name: str) -> int:
    import mujoco

    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)


def base_pose(distance_m: float) -> BasePose:
    """Pepper at ``(distance, 0, 0)`` facing -x, toward the instructor at the origin facing +x."""
    return BasePose(np.array([float(distance_m), 0.0, 0.0]), float(np.pi))


def _yaw_quat(yaw: float) -> str:
    return f"{np.cos(yaw / 2):.12g} 0 0 {np.sin(yaw / 2):.12g}"


def pepper_fragments(
    prefix: str = "pepper/", pos=(0.0, 0.0, 0.0), yaw: float = 0.0, path: Path | str = PEPPER_XML
) -> PepperFragments:
    """Pepper's MJCF pieces with names and classes prefixed, its base placed at ``pos``, ``yaw``.

    Pure string work on ``pepper.xml`` (no MuJoCo); see the module docstring.
    """
    root = ET.parse(_require(Path(path))).getroot()
    for el in root.iter():
        if el.tag in _NAMED and "name" in el.attrib:
            el.set("name", prefix + el.get("name"))
        if el.tag == "default" and "class" in el.attrib:
            el.set("class", prefix + el.get("class"))
        elif el.tag != "default":
            for attr in _REFS:
                if attr in el.attrib:
                    el.set(attr, prefix + el.get(attr))
    world = root.find("worldbody")
    base = world.find("body")
    base.set("pos", " ".join(f"{float(v):.12g}" for v in pos))
    base.set("quat", _yaw_quat(float(yaw)))

    def children(tag: str) -> str:
        el = root.find(tag)
        if el is None:
            return ""
        for sub in el.iter():
            sub.tail = None if sub is not el else sub.tail
        return "".join(ET.tostring(c, encoding="unicode") for c in el)

    return PepperFragments(children("asset"), children("default"), children("worldbody"), children("custom"))
