"""A robot's MJCF file: loading, qpos addresses of its joints, and pasting it into a scene.

Putting a robot into a scene by hand (the render layer attaches it with ``MjSpec``
instead): :func:`fragments` returns the model's ``asset``, ``default``, ``worldbody`` and
``custom`` children as MJCF strings with every name and class prefixed, and the root body
placed at ``pos`` with ``yaw`` about z. Paste each string inside the scene's element of the
same name; the scene must use ``<compiler angle="radian"/>`` (the joint ranges are radians)::

    robot = load_robot("pepper")
    pos, yaw = robot.base_pose(1.5)
    f = fragments(robot.mjcf, "pepper/", pos=pos, yaw=yaw)
    xml = f'''<mujoco><compiler angle="radian"/>
      <asset>{f.asset}</asset><default>{f.default}</default>
      <worldbody>...floor, instructor...{f.worldbody}</worldbody><custom>{f.custom}</custom></mujoco>'''
    model = mujoco.MjModel.from_xml_string(xml)
    data.qpos[robot.qpos_addresses(model, "pepper/")] = angles   # in robot.joint_names order

MuJoCo is imported inside the functions that need it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np

# Attributes that hold a name, per MJCF element, and attributes that refer to one.
_NAMED = {"body", "joint", "geom", "site", "camera", "light", "material", "texture", "mesh", "numeric"}
_REFS = ("class", "childclass", "material", "mesh", "texture")


@dataclass(frozen=True)
class Fragments:
    """MJCF children of ``asset``, ``default``, ``worldbody`` and ``custom`` for one robot."""

    asset: str
    default: str
    worldbody: str
    custom: str


def _require(path: Path) -> Path:
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: give the path of an MJCF file")
    return path


def load_model(path: Path | str):
    """Compile an MJCF file (a robot or a scene that includes it) into an ``mujoco.MjModel``."""
    import mujoco

    return mujoco.MjModel.from_xml_path(str(_require(Path(path))))


def qpos_addresses(model, names: Sequence[str], prefix: str = "", title: str = "robot") -> np.ndarray:
    """qpos index of each joint of ``names`` (with ``prefix``), for ``data.qpos[addr] = angles``."""
    missing = [n for n in names if _joint_id(model, prefix + n) < 0]
    if missing:
        raise ValueError(f"model has no {title} joints {[prefix + n for n in missing]}")
    return np.array([model.joint(prefix + n).qposadr[0] for n in names], dtype=int)


def velocity_limits(model, names: Sequence[str], prefix: str = "") -> np.ndarray:
    """Max joint velocity (rad/s, ``names`` order) recorded in the model's custom numerics
    ``velocity/<joint>``."""
    return np.array([model.numeric(f"{prefix}velocity/{n}").data[0] for n in names])


def _joint_id(model, name: str) -> int:
    import mujoco

    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)


def _yaw_quat(yaw: float) -> str:
    return f"{np.cos(yaw / 2):.12g} 0 0 {np.sin(yaw / 2):.12g}"


def fragments(path: Path | str, prefix: str, pos=(0.0, 0.0, 0.0), yaw: float = 0.0) -> Fragments:
    """The MJCF pieces of ``path`` with names and classes prefixed, its root body placed at
    ``pos``, ``yaw``. Pure string work (no MuJoCo); see the module docstring."""
    root = ET.parse(_require(Path(path))).getroot()
    for el in root.iter():
        if el.tag in _NAMED and "name" in el.attrib:
            el.set("name", prefix + el.attrib["name"])
        if el.tag == "default" and "class" in el.attrib:
            el.set("class", prefix + el.attrib["class"])
        elif el.tag != "default":
            for attr in _REFS:
                if attr in el.attrib:
                    el.set(attr, prefix + el.attrib[attr])
    world = cast(ET.Element, root.find("worldbody"))  # a robot MJCF has a worldbody with its root body
    base = cast(ET.Element, world.find("body"))
    base.set("pos", " ".join(f"{float(v):.12g}" for v in pos))
    base.set("quat", _yaw_quat(float(yaw)))

    def children(tag: str) -> str:
        el = root.find(tag)
        if el is None:
            return ""
        for sub in el.iter():
            sub.tail = None if sub is not el else sub.tail
        return "".join(ET.tostring(c, encoding="unicode") for c in el)

    return Fragments(children("asset"), children("default"), children("worldbody"), children("custom"))
