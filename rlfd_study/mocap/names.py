"""Joint-name alias tables: CMU ASF bone names <-> the two common CMU BVH namings.

Configs name joints one way, by CMU ASF bone, whatever the file. A BVH joint is mapped
to the ASF bone **whose rotation it carries** (the bone that starts at that joint;
HUMAN_SKELETON_NOTES.md section 4.2). The two cgspeed releases disagree on some names
(``Neck`` is ``upperneck`` in the 3dsMax-friendly release but ``lowerneck`` in the
MotionBuilder-friendly one; ``LeftShoulder`` is ``lhumerus`` vs ``lclavicle``), so the
table is chosen per file by :func:`convention` from names only one release uses.
"""
from __future__ import annotations

from collections.abc import Iterable

#: The CMU ASF bones (plus ``root``), parents first.
CMU_BONES: tuple[str, ...] = (
    "root",
    "lhipjoint", "lfemur", "ltibia", "lfoot", "ltoes",
    "rhipjoint", "rfemur", "rtibia", "rfoot", "rtoes",
    "lowerback", "upperback", "thorax", "lowerneck", "upperneck", "head",
    "lclavicle", "lhumerus", "lradius", "lwrist", "lhand", "lfingers", "lthumb",
    "rclavicle", "rhumerus", "rradius", "rwrist", "rhand", "rfingers", "rthumb",
)


def _sides(table: dict[str, str]) -> dict[str, str]:
    """Expand ``{"Left{X}": "l{x}"}``-style templates to both sides."""
    out: dict[str, str] = {}
    for name, bone in table.items():
        if "{S}" in name or "{s}" in name:
            for big, small, prefix in (("Left", "L", "l"), ("Right", "R", "r")):
                out[name.replace("{S}", big).replace("{s}", small).replace("{l}", prefix)] = prefix + bone
        else:
            out[name] = bone
    return out


#: cgspeed "3dsMax-friendly" release (the BVHs in ../shared, e.g. 126_10.bvh). Checked
#: against the hierarchy of 126_10.bvh: each joint's child offset is the ASF vector of the
#: bone named here (e.g. LeftShoulder -> LeftElbow is the humerus, LeftElbow -> LeftWrist
#: the radius).
MAX_ALIASES: dict[str, str] = _sides({
    "Hips": "root",
    "{s}HipJoint": "hipjoint",
    "{S}Hip": "femur",
    "{S}Knee": "tibia",
    "{S}Ankle": "foot",
    "{S}Toe": "toes",
    "lowerback": "lowerback",
    "Chest": "upperback",
    "Chest2": "thorax",
    "lowerneck": "lowerneck",
    "Neck": "upperneck",
    "Head": "head",
    "{S}Collar": "clavicle",
    "{S}Shoulder": "humerus",
    "{S}Elbow": "radius",
    "{S}Wrist": "wrist",
    "{l}hand": "hand",
    "{s}Fingers": "fingers",
    "{s}Thumb": "thumb",
})

#: cgspeed "MotionBuilder-friendly" release (HUMAN_SKELETON_NOTES.md section 4.2). Its
#: first frame is a T-pose (see :func:`rlfd_study.mocap.bvh.read_bvh`, ``drop_tpose``).
MB_ALIASES: dict[str, str] = _sides({
    "Hips": "root",
    "{s}HipJoint": "hipjoint",
    "{S}UpLeg": "femur",
    "{S}Leg": "tibia",
    "{S}Foot": "foot",
    "{S}ToeBase": "toes",
    "LowerBack": "lowerback",
    "Spine": "upperback",
    "Spine1": "thorax",
    "Neck": "lowerneck",
    "Neck1": "upperneck",
    "Head": "head",
    "{S}Shoulder": "clavicle",
    "{S}Arm": "humerus",
    "{S}ForeArm": "radius",
    "{S}Hand": "wrist",
    "{S}FingerBase": "hand",
    "{S}HandIndex1": "fingers",
    "{s}Thumb": "thumb",
})

#: Names that only one release uses (decide the convention of a file).
_MAX_ONLY = {"LeftCollar", "RightCollar", "Chest", "Chest2", "LeftHip", "RightHip", "LeftKnee", "LeftElbow", "LeftWrist"}
_MB_ONLY = {"LeftUpLeg", "RightUpLeg", "LeftArm", "RightArm", "LeftForeArm", "Spine1", "Neck1", "LeftFingerBase"}

CONVENTIONS = ("cmu", "3dsmax", "motionbuilder", "unknown")


def convention(names: Iterable[str]) -> str:
    """Which naming a file uses: ``cmu`` (ASF bone names), ``3dsmax``, ``motionbuilder``
    or ``unknown``; decided by names that only one convention uses."""
    names = set(names)
    mb, mx = len(names & _MB_ONLY), len(names & _MAX_ONLY)
    if mb or mx:
        return "motionbuilder" if mb > mx else "3dsmax"
    if len(names & set(CMU_BONES[1:])) >= max(3, len(names) // 2):
        return "cmu"
    return "unknown"


def aliases(names: Iterable[str]) -> dict[str, str]:
    """File joint name -> CMU ASF bone, for the names of one file (unknown names left out).

    CMU bone names stand for themselves in every convention; the rest come from the table
    of the file's :func:`convention`.
    """
    names = list(names)
    table = {"3dsmax": MAX_ALIASES, "motionbuilder": MB_ALIASES}.get(convention(names), {})
    out: dict[str, str] = {}
    for n in names:
        if n in table:
            out[n] = table[n]
        elif n in CMU_BONES:
            out[n] = n
    return out
