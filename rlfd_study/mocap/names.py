"""Joint naming schemes: any common BVH naming -> the CMU ASF bones configs name.

Configs name joints one way, by CMU ASF bone (``lhumerus``, ``lwrist``, ``head``, ...),
whatever the file. Rule (one for every scheme):

* **Normalise** each joint name: drop a namespace prefix up to the last ``:``
  (``mixamorig:``, ``mixamorig7:``, ``Character1:``) or a glued ``mixamorig``, drop a 3ds
  Max Biped ``Bip01`` prefix, lower-case, remove spaces, ``_``, ``.`` and ``-``.
* **Limbs and head by name**: each scheme (:data:`SCHEMES`) names the joints that carry
  the limb bones (clavicle, humerus, radius, wrist, hand, fingers, thumb, hipjoint, femur,
  tibia, foot, toes) on each side, and the head. The scheme of a file is the one whose
  table maps the most distinct bones (ties: the order of :data:`SCHEMES`).
* **Trunk by structure**, the same for every scheme: the pelvis (CMU ``root``) is the
  lowest common ancestor of the two thigh joints (so a floor node above the hips, as in
  Bandai-Namco files, is never the root); the thorax is the lowest common ancestor of the
  two arms and the head; the joints between pelvis and thorax are ``lowerback`` then
  ``upperback``; between thorax and head ``lowerneck`` then (the last) ``upperneck``; a
  joint between thorax and upper arm not named otherwise is the clavicle, between
  pelvis and thigh the hip joint. A file whose joints are CMU bone names uses them as is.
* A BVH joint carries the CMU bone **whose rotation it carries** (the bone that starts at
  it; docs/skeleton_formats.md, joint names). A canonical **point** (position form) is the
  bone's end: the start of the next mapped bone down the CMU chain, else the joint's own
  tip (its End Site or longest child), else (no joint at all) its parent bone's end. A
  file with one hand joint (the wrist) lets it carry both ``lwrist`` and ``lhand``.
* The file's own joint names are never replaced: canonical names are a second view
  (``Skeleton.canonical_points``), see :mod:`rlfd_study.mocap.motion`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

#: The CMU ASF bones (plus ``root``), parents first.
CMU_BONES: tuple[str, ...] = (
    "root",
    "lhipjoint",
    "lfemur",
    "ltibia",
    "lfoot",
    "ltoes",
    "rhipjoint",
    "rfemur",
    "rtibia",
    "rfoot",
    "rtoes",
    "lowerback",
    "upperback",
    "thorax",
    "lowerneck",
    "upperneck",
    "head",
    "lclavicle",
    "lhumerus",
    "lradius",
    "lwrist",
    "lhand",
    "lfingers",
    "lthumb",
    "rclavicle",
    "rhumerus",
    "rradius",
    "rwrist",
    "rhand",
    "rfingers",
    "rthumb",
)

#: The CMU bones that come as a left (``l...``) and a right (``r...``) one, without the side letter.
PAIRED_BONES: frozenset[str] = frozenset(b[1:] for b in CMU_BONES if b[0] == "l" and "r" + b[1:] in CMU_BONES)

#: The CMU bone that continues each bone's chain (its end point is that bone's start).
CHAIN_CHILD: dict[str, str] = {
    "lowerback": "upperback",
    "upperback": "thorax",
    "thorax": "lowerneck",
    "lowerneck": "upperneck",
    "upperneck": "head",
    **{
        f"{s}{a}": f"{s}{b}"
        for s in "lr"
        for a, b in (
            ("hipjoint", "femur"),
            ("femur", "tibia"),
            ("tibia", "foot"),
            ("foot", "toes"),
            ("clavicle", "humerus"),
            ("humerus", "radius"),
            ("radius", "wrist"),
            ("wrist", "hand"),
            ("hand", "fingers"),
        )
    },
}
#: The CMU parent of each bone (ASF hierarchy).
CMU_PARENT: dict[str, str] = {
    **{c: p for p, c in CHAIN_CHILD.items()},
    "lowerback": "root",
    "lhipjoint": "root",
    "rhipjoint": "root",
    "lclavicle": "thorax",
    "rclavicle": "thorax",
    "lthumb": "lwrist",
    "rthumb": "rwrist",
}


def _sides(table: dict[str, str]) -> dict[str, str]:
    """Expand ``{"Left{X}": "l{x}"}``-style templates to both sides."""
    out: dict[str, str] = {}
    for name, bone in table.items():
        if "{S}" in name or "{s}" in name or "{l}" in name:
            for big, small, prefix in (("Left", "L", "l"), ("Right", "R", "r")):
                out[name.replace("{S}", big).replace("{s}", small).replace("{l}", prefix)] = prefix + bone
        else:
            out[name] = bone
    return out


#: cgspeed "3dsMax-friendly" release (the CMU BVHs the tests read, e.g. 126_10.bvh). Checked
#: against the hierarchy of 126_10.bvh: each joint's child offset is the ASF vector of the
#: bone named here (e.g. LeftShoulder -> LeftElbow is the humerus, LeftElbow -> LeftWrist
#: the radius).
MAX_ALIASES: dict[str, str] = _sides(
    {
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
    }
)

#: cgspeed "MotionBuilder-friendly" release (docs/skeleton_formats.md, joint names). Its
#: first frame is a T-pose (see :func:`rlfd_study.mocap.bvh.read_bvh`, ``drop_tpose``).
MB_ALIASES: dict[str, str] = _sides(
    {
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
    }
)


# -- naming schemes (normalised names) ----------------------------------------------------
def normalize(name: str) -> str:
    """A joint name reduced for matching (see the module docstring)."""
    n = name.rsplit(":", 1)[-1]
    n = re.sub(r"[\s_.\-]+", "", n).lower()
    n = re.sub(r"^mixamorig\d*", "", n)
    n = re.sub(r"^bip0*\d+", "", n)
    return n


def namespace_prefix(names: Iterable[str]) -> str:
    """The namespace prefix shared by the joint names (``mixamorig7:``), or ``""``."""
    prefixes = {n.rsplit(":", 1)[0] + ":" if ":" in n else "" for n in names}
    if len(prefixes) == 1:
        return prefixes.pop()
    glued = {m.group(0) for n in names if (m := re.match(r"^mixamorig\d*", n, re.IGNORECASE))}
    return glued.pop() if len(glued) == 1 else ""


_LIMB = (
    "clavicle",
    "humerus",
    "radius",
    "wrist",
    "hand",
    "fingers",
    "thumb",
    "hipjoint",
    "femur",
    "tibia",
    "foot",
    "toes",
)


@dataclass(frozen=True)
class Scheme:
    """One naming scheme: limb joint names per side style, plus the head."""

    name: str
    exporters: str
    #: side style -> {name without side: limb bone}; styles: "leftright" (LeftArm),
    #: "letter" (lShldr, LThumb), "suffix" (UpperArm_L, upper_arm.L, thigh_l)
    limbs: dict[str, dict[str, str]]
    head: tuple[str, ...] = ("head",)

    def table(self) -> dict[str, str]:
        """Normalised joint name -> CMU bone."""
        out = {normalize(h): "head" for h in self.head}
        for style, names in self.limbs.items():
            for base, bone in names.items():
                for side, word in (("l", "left"), ("r", "right")):
                    key = {"leftright": word + base, "letter": side + base, "suffix": base + side}[style]
                    out[key] = side + bone
        return out


#: Supported schemes, in tie-break order. ``cmu``: joints named by CMU bone.
SCHEMES: tuple[Scheme, ...] = (
    Scheme(
        "3dsmax",
        "cgspeed 3dsMax-friendly CMU conversion (126_10.bvh)",
        {
            "leftright": {
                "collar": "clavicle",
                "shoulder": "humerus",
                "elbow": "radius",
                "wrist": "wrist",
                "hip": "femur",
                "knee": "tibia",
                "ankle": "foot",
                "toe": "toes",
            },
            "letter": {"hipjoint": "hipjoint", "hand": "hand", "fingers": "fingers", "thumb": "thumb"},
        },
    ),
    Scheme(
        "humanik",
        "HumanIK / MotionBuilder: LaFAN1, Mixamo (any mixamorig prefix), cgspeed "
        "MotionBuilder-friendly CMU, MakeHuman CMU-MB, many Truebones packs",
        {
            "leftright": {
                "shoulder": "clavicle",
                "arm": "humerus",
                "forearm": "radius",
                "hand": "wrist",
                "fingerbase": "hand",
                "handindex1": "fingers",
                "handthumb1": "thumb",
                "upleg": "femur",
                "leg": "tibia",
                "foot": "foot",
                "toebase": "toes",
                "toe": "toes",
            },
            "letter": {"hipjoint": "hipjoint", "thumb": "thumb"},
        },
    ),
    Scheme(
        "daz",
        "Daz / Poser, cgspeed Daz-friendly CMU conversion",
        {
            "letter": {
                "collar": "clavicle",
                "shldr": "humerus",
                "forearm": "radius",
                "hand": "wrist",
                "index1": "fingers",
                "thumb1": "thumb",
                "buttock": "hipjoint",
                "thigh": "femur",
                "shin": "tibia",
                "foot": "foot",
                "toe": "toes",
            }
        },
    ),
    Scheme(
        "biped",
        "3ds Max Biped (Bip01 ...): Truebones packs, Character Studio exports",
        {
            "letter": {
                "clavicle": "clavicle",
                "upperarm": "humerus",
                "forearm": "radius",
                "hand": "wrist",
                "finger1": "fingers",
                "finger0": "thumb",
                "thigh": "femur",
                "calf": "tibia",
                "foot": "foot",
                "toe0": "toes",
            }
        },
    ),
    Scheme(
        "suffix",
        "side as a suffix: Bandai-Namco (UpperArm_L), Blender/Rigify (upper_arm.L), "
        "MakeHuman (upperarm01.L, game-engine upperarm_l), Unreal (thigh_l)",
        {
            "suffix": {
                "shoulder": "clavicle",
                "clavicle": "clavicle",
                "upperarm": "humerus",
                "upperarm01": "humerus",
                "lowerarm": "radius",
                "lowerarm01": "radius",
                "forearm": "radius",
                "hand": "wrist",
                "wrist": "wrist",
                "upperleg": "femur",
                "upperleg01": "femur",
                "thigh": "femur",
                "lowerleg": "tibia",
                "lowerleg01": "tibia",
                "shin": "tibia",
                "calf": "tibia",
                "foot": "foot",
                "toes": "toes",
                "toe": "toes",
                "ball": "toes",
                "toe11": "toes",
            }
        },
    ),
)
_CMU_TABLE = {b: b for b in CMU_BONES}


def _label(scheme: str, norm: set[str], prefix: str) -> str:
    """Which exporter family within a scheme the names point to (for ``info``)."""
    if scheme == "humanik":
        if prefix.lower().startswith("mixamorig"):
            return "mixamo"
        if norm & {"lhipjoint", "rhipjoint", "lowerback", "leftfingerbase"}:
            return "motionbuilder"
        return "humanik"
    if scheme == "suffix":
        if {"upperlegl", "lowerlegl"} <= norm:
            return "bandai-namco"
        if "upperarm01l" in norm:
            return "makehuman"
        if {"thighl", "calfl"} <= norm:
            return "unreal"
        return "blender"
    return scheme


@dataclass(frozen=True)
class NameMap:
    """How one file's joints map to CMU bones."""

    scheme: str  # a Scheme name, "cmu" or "unknown"
    label: str  # exporter family: 3dsmax, motionbuilder, humanik, mixamo, daz, biped, bandai-namco, ...
    prefix: str  # namespace prefix stripped for matching ("" if none)
    bone_nodes: dict[str, int]  # CMU bone -> node carrying its rotation
    canonical_points: dict[str, int]  # CMU bone -> node at its end point
    by_name: frozenset[str] = frozenset()  # bones matched by name (the rest: structure)
    shared: dict[str, str] = field(default_factory=dict)  # bone -> bone whose joint it shares

    @property
    def unmapped(self) -> list[str]:
        """CMU bones with no joint of their own in the file (their point is a stand-in)."""
        return [b for b in CMU_BONES if b not in self.bone_nodes]


def _lca(parents: Sequence[int], nodes: list[int]) -> int | None:
    if not nodes:
        return None

    def chain(j: int) -> list[int]:
        out = []
        while j >= 0:
            out.append(j)
            j = parents[j]
        return out[::-1]

    paths = [chain(j) for j in nodes]
    common = None
    for level in zip(*paths):
        if len(set(level)) != 1:
            break
        common = level[0]
    return common


def _between(parents: Sequence[int], top: int, bottom: int) -> list[int] | None:
    """Nodes strictly between ancestor ``top`` and ``bottom`` (top first), None if not an ancestor."""
    out = []
    j = parents[bottom]
    while j >= 0 and j != top:
        out.append(j)
        j = parents[j]
    return out[::-1] if j == top else None


def map_names(
    names: Sequence[str],
    parents: Sequence[int],
    end_sites: set[int] | frozenset[int] = frozenset(),
    offsets: np.ndarray | None = None,
) -> NameMap:
    """Map a joint tree to CMU bones (module docstring). ``offsets`` pick a joint's tip
    among several children (the longest); without them the first child is its tip."""
    joints = [j for j in range(len(names)) if j not in end_sites]
    norm = {j: normalize(names[j]) for j in joints}
    norm_set = set(norm.values())
    prefix = namespace_prefix([names[j] for j in joints])
    best, best_table = _best_scheme(norm_set)
    bone_nodes: dict[str, int] = {}
    for j in joints:  # parents first: the first joint to claim a bone keeps it
        bone = best_table.get(norm[j])
        if bone is not None and bone not in bone_nodes:
            bone_nodes[bone] = j
    by_name = frozenset(bone_nodes)
    if best not in ("cmu", "unknown"):
        _structure(bone_nodes, parents)
    shared: dict[str, str] = {}
    for s in "lr":
        if f"{s}wrist" in bone_nodes and f"{s}hand" not in bone_nodes:
            bone_nodes[f"{s}hand"] = bone_nodes[f"{s}wrist"]
            shared[f"{s}hand"] = f"{s}wrist"
    if "root" not in bone_nodes and best != "unknown":
        bone_nodes["root"] = 0
    canonical = {} if best == "unknown" else _canonical_points(bone_nodes, parents, offsets)
    return NameMap(
        best,
        _label(best, norm_set, prefix) if best != "unknown" else "unknown",
        prefix,
        bone_nodes,
        canonical,
        by_name,
        shared,
    )


def _best_scheme(norm_set: set[str]) -> tuple[str, dict[str, str]]:
    """The naming scheme matching the most distinct bones (CMU's own names when they match
    at least as many limbs), with its table; ``unknown`` below 4 bones."""
    best, best_hits, best_table = "unknown", 0, {}
    cmu_hits = len({b for b in norm_set if b in _CMU_TABLE and b[1:] in _LIMB})
    for scheme in SCHEMES:
        table = scheme.table()
        hits = len({table[n] for n in norm_set if n in table and table[n] != "head"})
        if hits > best_hits:
            best, best_hits, best_table = scheme.name, hits, table
    if cmu_hits >= 4 and cmu_hits >= best_hits:
        best, best_hits, best_table = "cmu", cmu_hits, _CMU_TABLE
    if best_hits < 4:
        best, best_table = "unknown", {}
    return best, best_table


def _canonical_points(
    bone_nodes: dict[str, int], parents: Sequence[int], offsets: np.ndarray | None = None
) -> dict[str, int]:
    """The node at the start of every CMU bone: the joint of the next bone of its chain,
    else the tip of its own joint, else its parent's point."""
    import numpy as np

    children: dict[int, list[int]] = {}
    for j, p in enumerate(parents):
        if p >= 0:
            children.setdefault(p, []).append(j)

    def tip(j: int) -> int:
        kids = children.get(j, [])
        if not kids:
            return j
        if offsets is None or len(kids) == 1:
            return kids[0]
        return max(kids, key=lambda k: float(np.linalg.norm(offsets[k])))

    canonical: dict[str, int] = {}
    for bone in CMU_BONES:  # parents first, so a parent's end is known
        if bone == "root":
            canonical[bone] = bone_nodes["root"]
            continue
        c = CHAIN_CHILD.get(bone)
        while c is not None and c not in bone_nodes:
            c = CHAIN_CHILD.get(c)
        if c is not None:
            canonical[bone] = bone_nodes[c]
        elif bone in bone_nodes:
            canonical[bone] = tip(bone_nodes[bone])
        elif CMU_PARENT.get(bone) in canonical:
            canonical[bone] = canonical[CMU_PARENT[bone]]
    return canonical


def _structure(bone_nodes: dict[str, int], parents: Sequence[int]) -> None:
    """Fill the trunk bones (pelvis, spine, neck, clavicles, hip joints) by structure."""
    claimed = set(bone_nodes.values())

    def put(bone: str, node: int) -> None:
        if bone not in bone_nodes and node not in claimed:
            bone_nodes[bone] = node
            claimed.add(node)

    thighs = [bone_nodes[b] for b in ("lfemur", "rfemur") if b in bone_nodes]
    pelvis = _lca(parents, thighs) if len(thighs) == 2 else None
    if pelvis is not None and pelvis not in thighs:
        bone_nodes["root"] = pelvis
        claimed.add(pelvis)
    arm = lambda s: bone_nodes.get(f"{s}clavicle", bone_nodes.get(f"{s}humerus"))  # noqa: E731
    tops = [n for n in (arm("l"), arm("r"), bone_nodes.get("head")) if n is not None]
    thorax = _lca(parents, tops) if len(tops) >= 2 else None
    if thorax is not None and thorax not in tops and thorax not in claimed:
        put("thorax", thorax)
    if "thorax" in bone_nodes and "root" in bone_nodes:
        spine = _between(parents, bone_nodes["root"], bone_nodes["thorax"]) or []
        for bone, node in zip(("lowerback", "upperback"), spine):
            put(bone, node)
    if "thorax" in bone_nodes and "head" in bone_nodes:
        neck = _between(parents, bone_nodes["thorax"], bone_nodes["head"]) or []
        if neck:
            put("lowerneck", neck[0])
        if len(neck) >= 2:
            put("upperneck", neck[-1])
    for s in "lr":
        if "thorax" in bone_nodes and f"{s}humerus" in bone_nodes:
            between = _between(parents, bone_nodes["thorax"], bone_nodes[f"{s}humerus"]) or []
            if between:
                put(f"{s}clavicle", between[0])
        if "root" in bone_nodes and f"{s}femur" in bone_nodes:
            between = _between(parents, bone_nodes["root"], bone_nodes[f"{s}femur"]) or []
            if between:
                put(f"{s}hipjoint", between[0])


def convention(names: Iterable[str]) -> str:
    """The exporter family of a file's joint names (``cmu``, ``3dsmax``,
    ``motionbuilder``, ``humanik``, ``mixamo``, ``daz``, ``biped``, ``bandai-namco``,
    ``blender``, ``makehuman``, ``unreal`` or ``unknown``); names only, no structure."""
    names = list(names)
    return map_names(names, [-1] + [0] * (len(names) - 1)).label
