"""A corpus of small BVH files reproducing the traits of common exporters, and an
independent BVH parser + forward kinematics to check the reader against.

Nothing here is copied from third-party files: one human skeleton (meters, Y up, facing
+Z, x = the subject's left, arms out in a T) is written under each exporter's joint names,
channel orders, units, up axis, rest-pose convention and line endings, by the project's
own writer (``format_bvh``) plus text edits where an exporter's layout needs them.

The independent FK (:func:`reference_positions`) parses the *written text* with its own
few lines and composes hand-built rotation matrices, so it shares nothing with
``rlfd_study.mocap`` but the file format.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.mocap.bvh import BvhData, format_bvh

# -- one human, by role ------------------------------------------------------------------
#: (role, parent role, offset in meters: Y up, +X the subject's left, +Z forward).
#: ``l_``/``r_`` roles are per side (the x offset is mirrored); ``*_end`` are End Sites.
ROLES: list[tuple[str, str | None, tuple[float, float, float]]] = [
    ("pelvis", None, (0.0, 0.0, 0.0)),
    ("s_hipjoint", "pelvis", (0.0, 0.0, 0.0)),
    ("s_femur", "s_hipjoint", (0.09, -0.06, 0.0)),
    ("s_tibia", "s_femur", (0.0, -0.42, 0.01)),
    ("s_foot", "s_tibia", (0.0, -0.41, -0.02)),
    ("s_toes", "s_foot", (0.0, -0.05, 0.12)),
    ("s_toes_end", "s_toes", (0.0, 0.0, 0.05)),
    ("spine1", "pelvis", (0.0, 0.10, 0.0)),
    ("spine2", "spine1", (0.0, 0.12, 0.0)),
    ("thorax", "spine2", (0.0, 0.12, 0.0)),
    ("neck1", "thorax", (0.0, 0.07, 0.0)),
    ("neck2", "neck1", (0.0, 0.08, 0.0)),
    ("head", "neck2", (0.0, 0.10, 0.01)),
    ("head_end", "head", (0.0, 0.18, 0.0)),
    ("s_clavicle", "thorax", (0.03, 0.0, 0.0)),
    ("s_humerus", "s_clavicle", (0.15, 0.0, 0.0)),
    ("s_radius", "s_humerus", (0.29, 0.0, 0.0)),
    ("s_wrist", "s_radius", (0.25, 0.0, 0.0)),
    ("s_hand", "s_wrist", (0.0, 0.0, 0.0)),
    ("s_fingers", "s_hand", (0.05, 0.0, 0.0)),
    ("s_fingers_end", "s_fingers", (0.04, 0.0, 0.0)),
]
PELVIS_HEIGHT_M = 0.95


def stature_m() -> float:
    """The figure's head-to-ankle length along the bones (head top to each ankle, meters):
    what the BVH reader measures a stature by."""
    by_role = {role: (parent, np.linalg.norm(off)) for role, parent, off in ROLES}
    total, role = 0.0, "head_end"
    while role != "pelvis":
        parent, length = by_role[role]
        total, role = total + length, parent
    return total + sum(by_role[r][1] for r in ("s_hipjoint", "s_femur", "s_tibia", "s_foot"))


def _side_names(template: str, side: str) -> str:
    left = side == "l"
    return (
        template.replace("{Left}", "Left" if left else "Right")
        .replace("{L}", "L" if left else "R")
        .replace("{l}", "l" if left else "r")
        .replace("{SL}", "L" if left else "R")
    )


#: Exporter naming: role -> joint name (``{Left}``/``{L}``/``{l}`` stand for the side);
#: roles left out are merged into their parent (offsets added).
NAMINGS: dict[str, dict[str, str]] = {
    "3dsmax": {
        "pelvis": "Hips",
        "s_hipjoint": "{L}HipJoint",
        "s_femur": "{Left}Hip",
        "s_tibia": "{Left}Knee",
        "s_foot": "{Left}Ankle",
        "s_toes": "{Left}Toe",
        "spine1": "lowerback",
        "spine2": "Chest",
        "thorax": "Chest2",
        "neck1": "lowerneck",
        "neck2": "Neck",
        "head": "Head",
        "s_clavicle": "{Left}Collar",
        "s_humerus": "{Left}Shoulder",
        "s_radius": "{Left}Elbow",
        "s_wrist": "{Left}Wrist",
        "s_hand": "{l}hand",
        "s_fingers": "{L}Fingers",
    },
    "motionbuilder": {
        "pelvis": "Hips",
        "s_hipjoint": "{L}HipJoint",
        "s_femur": "{Left}UpLeg",
        "s_tibia": "{Left}Leg",
        "s_foot": "{Left}Foot",
        "s_toes": "{Left}ToeBase",
        "spine1": "LowerBack",
        "spine2": "Spine",
        "thorax": "Spine1",
        "neck1": "Neck",
        "neck2": "Neck1",
        "head": "Head",
        "s_clavicle": "{Left}Shoulder",
        "s_humerus": "{Left}Arm",
        "s_radius": "{Left}ForeArm",
        "s_wrist": "{Left}Hand",
        "s_hand": "{Left}FingerBase",
        "s_fingers": "{Left}HandIndex1",
    },
    "humanik": {
        "pelvis": "Hips",
        "s_femur": "{Left}UpLeg",
        "s_tibia": "{Left}Leg",
        "s_foot": "{Left}Foot",
        "s_toes": "{Left}Toe",
        "spine1": "Spine",
        "spine2": "Spine1",
        "thorax": "Spine2",
        "neck1": "Neck",
        "head": "Head",
        "s_clavicle": "{Left}Shoulder",
        "s_humerus": "{Left}Arm",
        "s_radius": "{Left}ForeArm",
        "s_wrist": "{Left}Hand",
    },
    "mixamo": None,  # HumanIK's names but the toes and an index finger: below
    "bandai-namco": {
        "pelvis": "Hips",
        "s_femur": "UpperLeg_{SL}",
        "s_tibia": "LowerLeg_{SL}",
        "s_foot": "Foot_{SL}",
        "s_toes": "Toes_{SL}",
        "spine1": "Spine",
        "thorax": "Chest",
        "neck1": "Neck",
        "head": "Head",
        "s_clavicle": "Shoulder_{SL}",
        "s_humerus": "UpperArm_{SL}",
        "s_radius": "LowerArm_{SL}",
        "s_wrist": "Hand_{SL}",
    },
    "blender": {
        "pelvis": "hips",
        "s_femur": "thigh.{SL}",
        "s_tibia": "shin.{SL}",
        "s_foot": "foot.{SL}",
        "s_toes": "toe.{SL}",
        "spine1": "spine",
        "thorax": "chest",
        "neck1": "neck",
        "head": "head",
        "s_clavicle": "shoulder.{SL}",
        "s_humerus": "upper_arm.{SL}",
        "s_radius": "forearm.{SL}",
        "s_wrist": "hand.{SL}",
    },
    "makehuman": {
        "pelvis": "root",
        "s_hipjoint": "pelvis.{SL}",
        "s_femur": "upperleg01.{SL}",
        "s_tibia": "lowerleg01.{SL}",
        "s_foot": "foot.{SL}",
        "s_toes": "toe1-1.{SL}",
        "spine1": "spine05",
        "spine2": "spine04",
        "thorax": "spine03",
        "neck1": "neck01",
        "neck2": "neck02",
        "head": "head",
        "s_clavicle": "clavicle.{SL}",
        "s_humerus": "upperarm01.{SL}",
        "s_radius": "lowerarm01.{SL}",
        "s_wrist": "wrist.{SL}",
    },
    "daz": {
        "pelvis": "hip",
        "s_hipjoint": "{l}Buttock",
        "s_femur": "{l}Thigh",
        "s_tibia": "{l}Shin",
        "s_foot": "{l}Foot",
        "s_toes": "{l}Toe",
        "spine1": "abdomen",
        "thorax": "chest",
        "neck1": "neck",
        "head": "head",
        "s_clavicle": "{l}Collar",
        "s_humerus": "{l}Shldr",
        "s_radius": "{l}ForeArm",
        "s_wrist": "{l}Hand",
        "s_fingers": "{l}Index1",
    },
    "biped": {
        "pelvis": "Bip01 Pelvis",
        "s_femur": "Bip01 {SL} Thigh",
        "s_tibia": "Bip01 {SL} Calf",
        "s_foot": "Bip01 {SL} Foot",
        "s_toes": "Bip01 {SL} Toe0",
        "spine1": "Bip01 Spine",
        "spine2": "Bip01 Spine1",
        "thorax": "Bip01 Spine2",
        "neck1": "Bip01 Neck",
        "head": "Bip01 Head",
        "s_clavicle": "Bip01 {SL} Clavicle",
        "s_humerus": "Bip01 {SL} UpperArm",
        "s_radius": "Bip01 {SL} Forearm",
        "s_wrist": "Bip01 {SL} Hand",
    },
    "cmu": {
        "pelvis": "root",
        "s_hipjoint": "{l}hipjoint",
        "s_femur": "{l}femur",
        "s_tibia": "{l}tibia",
        "s_foot": "{l}foot",
        "s_toes": "{l}toes",
        "spine1": "lowerback",
        "spine2": "upperback",
        "thorax": "thorax",
        "neck1": "lowerneck",
        "neck2": "upperneck",
        "head": "head",
        "s_clavicle": "{l}clavicle",
        "s_humerus": "{l}humerus",
        "s_radius": "{l}radius",
        "s_wrist": "{l}wrist",
        "s_hand": "{l}hand",
        "s_fingers": "{l}fingers",
    },
}
NAMINGS["mixamo"] = {**NAMINGS["humanik"], "s_toes": "{Left}ToeBase", "s_fingers": "{Left}HandIndex1"}

UNIT_M = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "in": 0.0254, "cmu": (1.0 / 0.45) * 2.54 / 100.0}
#: file axes from our Y-up build axes: Y up keeps them; Z up (Blender, 3ds Max) is
#: x = left, y = backward (the figure faces -y), z = up
Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclass
class Trait:
    """One exporter's traits."""

    name: str
    naming: str
    unit: str = "cm"
    order: str = "ZXY"  # rotation channel order of every joint
    up: str = "y"
    prefix: str = ""  # namespace prefix of every joint name (Mixamo)
    six_channels: bool = False  # position channels on every joint (LaFAN1)
    stretch: float = 0.0  # with six_channels: joints slide by this fraction of their offset per frame
    root_rotation_only: bool = False  # root without position channels
    bone_axis_offsets: bool = False  # OFFSETs along each bone's own axis (LaFAN1, Biped)
    floor_root: str | None = None  # a floor node above the pelvis (Bandai-Namco: joint_Root)
    pelvis_path: bool = (
        False  # with floor_root: the pelvis (position channels) carries the path, the floor node stays
    )
    newline: str = "\n"  # "\n", "\r\n" or "mixed"
    tpose_first: bool = False  # frame 1 is the rest T-pose, the motion starts far from it
    start_at_rest: bool = False  # the motion starts at the rest pose and moves slowly
    frames: int = 8
    size: float = 1.0  # the figure scaled by this (a character of no standard size)
    expect_label: str = ""
    expect_unmapped: set[str] = field(default_factory=set)


def build(trait: Trait, seed: int = 0) -> tuple[str, BvhData]:
    """The BVH text of ``trait`` and the data it was written from."""
    rng = np.random.default_rng(seed)
    naming = NAMINGS[trait.naming]
    # expand sides; merge roles the naming lacks
    nodes: list[tuple[str, str | None, np.ndarray, bool]] = []  # (name, parent name, offset, end site)
    role_name: dict[str, str] = {}
    expanded: list[tuple[str, str | None, np.ndarray]] = []
    for role, parent, off in ROLES:
        if role.startswith("s_"):
            for side in "lr":
                o = np.array(off) * (1 if side == "l" else -1, 1, 1)
                par = parent if parent is None or not parent.startswith("s_") else side + parent[1:]
                expanded.append((side + role[1:], par, o))
        else:
            expanded.append((role, parent, np.array(off)))
    carried: dict[str, tuple[str | None, np.ndarray]] = {}  # role -> (emitted ancestor name, offset from it)
    for role, parent, off in expanded:
        base = role[1:] if role[:2] in ("l_", "r_") else role
        side = role[0] if role[:2] in ("l_", "r_") else "l"
        key = "s" + base if role[:2] in ("l_", "r_") else role
        anc, anc_off = (None, np.zeros(3)) if parent is None else carried[parent]
        total = anc_off + off
        if role.endswith("_end"):
            nodes.append((f"{anc}_end", anc, total, True))
            continue
        if key in naming:
            name = trait.prefix + _side_names(naming[key], side)
            role_name[role] = name
            nodes.append((name, anc, total, False))
            carried[role] = (name, np.zeros(3))
        else:
            carried[role] = (anc, total)
    # an End Site per leaf joint without one (arms of namings without fingers)
    has_child = {p for _, p, _, _ in nodes}
    for name, _parent, off, end in list(nodes):
        if not end and name not in has_child:
            d = off / (np.linalg.norm(off) or 1.0)
            nodes.append((f"{name}_end", name, 0.08 * d, True))
    # parents first, children in written order
    order: list[int] = []

    def visit(i: int) -> None:
        order.append(i)
        for k, (_, p, _, _) in enumerate(nodes):
            if p == nodes[i][0] and not (nodes[i][3]):
                visit(k)

    root_i = next(i for i, n in enumerate(nodes) if n[1] is None)
    visit(root_i)
    nodes = [nodes[i] for i in order]
    if trait.floor_root:
        nodes = [(trait.floor_root, None, np.zeros(3), False)] + [
            (
                n,
                trait.floor_root if p is None else p,
                o + (np.array([0.0, PELVIS_HEIGHT_M, 0.0]) if p is None else 0),
                e,
            )
            for n, p, o, e in nodes
        ]
    names = [n for n, _, _, _ in nodes]
    parents = [-1 if p is None else names.index(p) for _, p, _, _ in nodes]
    offsets = np.array([o for _, _, o, _ in nodes], dtype=float)
    ends = {i for i, n in enumerate(nodes) if n[3]}
    joints = [i for i in range(len(nodes)) if i not in ends]
    # motion: local rotations (build axes), root path
    t = trait.frames
    frames = np.arange(t)
    rot = np.zeros((t, len(nodes), 4))
    rot[..., 3] = 1.0
    hang = {role_name.get(f"{s}_humerus"): (-1 if s == "l" else 1) * 70.0 for s in "lr"}
    for j in joints:
        base = rng.uniform(-12, 12, 3)
        rate = rng.uniform(-1.5, 1.5, 3)
        deg = base[None] + frames[:, None] * rate[None]
        if names[j] in hang:
            deg[:, 2] += hang[names[j]]  # arms hanging, about the forward axis
        if trait.start_at_rest:
            deg = frames[:, None] * rate[None] * 0.5
        rot[:, j] = Rotation.from_euler("xyz", deg, degrees=True).as_quat()
    if trait.tpose_first:
        rot[0] = [0.0, 0.0, 0.0, 1.0]
    root_pos = np.stack([0.02 * frames, PELVIS_HEIGHT_M + 0.005 * np.sin(frames), 0.03 * frames], axis=1)
    if trait.floor_root:
        root_pos[:, 1] = 0.0
    if trait.tpose_first or trait.start_at_rest:
        root_pos[0] = [0.0, PELVIS_HEIGHT_M if not trait.floor_root else 0.0, 0.0]
    # bone-axis offsets: node frames rotated by a constant C_j (the file's rest pose is no figure)
    if trait.bone_axis_offsets:
        offsets, rot = bone_axis_frames(parents, offsets, rot, joints, rng)
    # file axes and unit
    axes = np.eye(3) if trait.up == "y" else Z_UP
    change = Rotation.from_matrix(axes)
    k = trait.size / UNIT_M[trait.unit]
    offsets = offsets @ axes.T * k
    root_pos = root_pos @ axes.T * k
    flat = Rotation.from_quat(rot.reshape(-1, 4))
    rot = (change * flat * change.inv()).as_quat().reshape(rot.shape)
    # channels and values
    rchans = [f"{a}rotation" for a in trait.order]
    pchans = ["Xposition", "Yposition", "Zposition"]
    channels: list[list[str]] = []
    columns: list[np.ndarray] = []
    for j in range(len(nodes)):
        if j in ends:
            channels.append([])
            continue
        chans = []
        if trait.pelvis_path and j == 1:
            chans += pchans
            columns.append(root_pos + offsets[1])
        elif j == 0 and trait.pelvis_path:
            chans += pchans
            columns.append(np.zeros((t, 3)))
        elif j == 0 and not trait.root_rotation_only:
            chans += pchans
            columns.append(root_pos)
        elif j == 0:
            offsets[0] = root_pos[0]
        elif trait.six_channels:
            chans += pchans
            columns.append(offsets[j][None] * (1.0 + trait.stretch * frames[:, None]))
        chans += rchans
        columns.append(Rotation.from_quat(rot[:, j]).as_euler(trait.order, degrees=True))
        channels.append(chans)
    if trait.root_rotation_only:
        root_pos[:] = root_pos[0]
    values = np.concatenate(columns, axis=1)
    data = BvhData(names, parents, offsets, channels, ends, 1.0 / 30.0, values)
    text = format_bvh(data, digits=6)
    if trait.newline == "\r\n":
        text = text.replace("\n", "\r\n")
    elif trait.newline == "mixed":
        lines = text.split("\n")
        text = "".join(
            ln + ("\r\n" if i % 3 == 0 else "\r" if i % 3 == 1 else "\n") for i, ln in enumerate(lines[:-1])
        )
    return text, data


def bone_axis_frames(
    parents: list[int], offsets: np.ndarray, rot: np.ndarray, joints: list[int], rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """The same motion with every node frame turned by a constant ``C_j`` (its x axis
    along the bone, a random twist), as exporters that write OFFSETs along each bone's own
    axis do: offsets ``C_parent^-1 o``, rotations ``C_parent^-1 R C_j``; positions unchanged,
    the all-zero pose no longer a figure."""
    n = len(parents)
    c = []
    for j in range(n):
        kids = [k for k in range(n) if parents[k] == j]
        main = max(kids, key=lambda k: np.linalg.norm(offsets[k])) if kids else None
        if main is not None and np.linalg.norm(offsets[main]) > 1e-9:
            d = offsets[main] / np.linalg.norm(offsets[main])
            align = Rotation.align_vectors([d], [[1.0, 0.0, 0.0]])[0]  # x -> bone
        else:
            align = Rotation.identity()
        c.append(align * Rotation.from_euler("x", rng.uniform(-180, 180), degrees=True))
    new_off = offsets.copy()
    new_rot = rot.copy()
    for j in range(n):
        if parents[j] >= 0:
            new_off[j] = c[parents[j]].inv().apply(offsets[j])
    for j in joints:
        cp = c[parents[j]] if parents[j] >= 0 else Rotation.identity()
        new_rot[:, j] = (cp.inv() * Rotation.from_quat(rot[:, j]) * c[j]).as_quat()
    return new_off, new_rot


# -- independent parser and forward kinematics ----------------------------------------------
def _elementary(axis: str, deg: np.ndarray) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    m = np.zeros(a.shape + (3, 3))
    i = "XYZ".index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3  # cyclic: Ry has +sin at [0, 2]
    m[..., i, i] = 1.0
    m[..., j, j] = c
    m[..., k, k] = c
    m[..., j, k] = -s
    m[..., k, j] = s
    return m


def reference_positions(text: str) -> tuple[list[str], np.ndarray]:
    """Point names (joints, ``<joint>_end`` for End Sites) and world positions (T, P, 3)
    in file units and axes, composing channels in the listed order (Biovision)."""
    lines = re.split(r"\r\n|\r|\n", text)
    names, parents, offsets, chans = [], [], [], []
    stack: list[int] = []
    i = 0
    pending: int | None = None
    while lines[i].strip().upper() != "MOTION":
        toks = lines[i].split()
        i += 1
        if not toks:
            continue
        if toks[0] in ("ROOT", "JOINT"):
            names.append(" ".join(toks[1:]))
            parents.append(stack[-1] if stack else -1)
            offsets.append(None)
            chans.append([])
            pending = len(names) - 1
        elif toks[0] == "End":
            names.append(names[stack[-1]] + "_end")
            parents.append(stack[-1])
            offsets.append(None)
            chans.append([])
            pending = len(names) - 1
        elif toks[0] == "{":
            stack.append(pending)
        elif toks[0] == "}":
            stack.pop()
        elif toks[0] == "OFFSET":
            offsets[stack[-1]] = np.array([float(v) for v in toks[1:4]])
        elif toks[0] == "CHANNELS":
            chans[stack[-1]] = toks[2:]
    n_frames = int(lines[i + 1].split(":")[1])
    rows = [ln.split() for ln in lines[i + 3 :] if ln.strip()]
    values = np.array(rows, dtype=float)
    assert values.shape[0] == n_frames
    t = n_frames
    pos = np.zeros((t, len(names), 3))
    glob = np.zeros((t, len(names), 3, 3))
    col = 0
    for j in range(len(names)):
        local_t = np.broadcast_to(offsets[j], (t, 3)).copy()
        local_r = np.broadcast_to(np.eye(3), (t, 3, 3)).copy()
        for ch in chans[j]:
            v = values[:, col]
            col += 1
            if ch.endswith("position"):
                local_t[:, "XYZ".index(ch[0])] = v
            else:
                local_r = local_r @ _elementary(ch[0], v)
        p = parents[j]
        if p < 0:
            pos[:, j] = local_t
            glob[:, j] = local_r
        else:
            pos[:, j] = pos[:, p] + np.einsum("tij,tj->ti", glob[:, p], local_t)
            glob[:, j] = glob[:, p] @ local_r
    return names, pos


def pairwise(p: np.ndarray) -> np.ndarray:
    """(T, P, P) distances between every pair of points."""
    return np.linalg.norm(p[:, :, None] - p[:, None, :], axis=-1)


TRAITS: list[Trait] = [
    Trait("cgspeed_3dsmax", "3dsmax", unit="cmu", order="ZYX", expect_label="3dsmax"),
    Trait(
        "cgspeed_motionbuilder_tpose",
        "motionbuilder",
        unit="cmu",
        order="ZYX",
        newline="\r\n",
        tpose_first=True,
        expect_label="motionbuilder",
    ),
    Trait(
        "motionbuilder_starts_at_rest",
        "motionbuilder",
        unit="cm",
        order="ZYX",
        start_at_rest=True,
        expect_label="motionbuilder",
    ),
    Trait(
        "lafan1",
        "humanik",
        unit="cm",
        order="ZYX",
        six_channels=True,
        bone_axis_offsets=True,
        expect_label="humanik",
        expect_unmapped={"lhipjoint", "rhipjoint", "upperneck", "lfingers", "rfingers", "lthumb", "rthumb"},
    ),
    Trait("mixamo", "mixamo", unit="cm", order="ZXY", prefix="mixamorig:", expect_label="mixamo"),
    Trait(
        "mixamo7_inch_mixed_newlines",
        "mixamo",
        unit="in",
        order="XYZ",
        prefix="mixamorig7:",
        newline="mixed",
        expect_label="mixamo",
    ),
    Trait(
        "bandai_namco",
        "bandai-namco",
        unit="cm",
        order="YXZ",
        floor_root="joint_Root",
        expect_label="bandai-namco",
    ),
    Trait(
        "blender_z_up",
        "blender",
        unit="m",
        order="XYZ",
        up="z",
        root_rotation_only=True,
        expect_label="blender",
    ),
    Trait("makehuman_z_up_dm", "makehuman", unit="dm", order="ZYX", up="z", expect_label="makehuman"),
    Trait("daz_dm", "daz", unit="dm", order="XYZ", expect_label="daz"),
    Trait(
        "biped_truebones_z_up_mm",
        "biped",
        unit="mm",
        order="ZXY",
        up="z",
        bone_axis_offsets=True,
        newline="\r\n",
        expect_label="biped",
    ),
    Trait("cmu_names", "cmu", unit="cm", order="ZXY", expect_label="cmu"),
]


#: real files of no standard size (no unit makes them an adult: read scaled to a stated
#: stature): a Mixamo character 3.9 m tall in cm (ganimator's "Gangnam Style" Malcolm) and
#: a cgspeed Daz-friendly conversion 2.47 m tall in cm (CMU 102_01)
OVERSIZED: list[Trait] = [
    Trait(
        "mixamo_3_9m_cm",
        "mixamo",
        unit="cm",
        order="ZXY",
        prefix="mixamorig:",
        size=3.9 / stature_m(),
        expect_label="mixamo",
    ),
    Trait("daz_cgspeed_2_47m_cm", "daz", unit="cm", order="ZYX", size=2.47 / stature_m(), expect_label="daz"),
]


#: cgspeed 3dsMax-friendly names (the bundled demo) -> Mixamo names (without prefix)
TO_MIXAMO = {
    "Hips": "Hips",
    "lowerback": "Spine",
    "Chest": "Spine1",
    "Chest2": "Spine2",
    "lowerneck": "Neck",
    "Neck": "Neck1",
    "Head": "Head",
    "LHipJoint": "LHipJoint",
    "RHipJoint": "RHipJoint",
    **{
        f"{s}{a}": f"{s}{b}"
        for s in ("Left", "Right")
        for a, b in (
            ("Collar", "Shoulder"),
            ("Shoulder", "Arm"),
            ("Elbow", "ForeArm"),
            ("Wrist", "Hand"),
            ("Hip", "UpLeg"),
            ("Knee", "Leg"),
            ("Ankle", "Foot"),
            ("Toe", "ToeBase"),
        )
    },
    "lhand": "LeftHandMiddle1",
    "rhand": "RightHandMiddle1",
    "LFingers": "LeftHandIndex1",
    "RFingers": "RightHandIndex1",
    "LThumb": "LeftHandThumb1",
    "RThumb": "RightHandThumb1",
}


def mixamo_from(data: BvhData, prefix: str = "mixamorig:", unit: str = "cm") -> str:
    """The same motion under Mixamo joint names (``prefix``) in ``unit`` (from meters)."""
    names = []
    for j, n in enumerate(data.names):
        if j in data.end_sites:
            names.append(n)
        else:
            names.append(prefix + TO_MIXAMO[n])
    k = 1.0 / UNIT_M[unit]
    values = data.values.copy()
    col = 0
    for chans in data.channels:
        for ch in chans:
            if ch.endswith("position"):
                values[:, col] *= k
            col += 1
    return format_bvh(
        BvhData(
            names, data.parents, data.offsets * k, data.channels, data.end_sites, data.frame_time, values
        ),
        digits=6,
    )


def lafan_from(data: BvhData, seed: int = 0) -> str:
    """The same motion as LaFAN1 writes it: HumanIK names, cm, 6 channels on every joint
    (ZYX), OFFSETs along each bone's own axis (the all-zero pose is no figure)."""
    extra = {
        "LHipJoint": "LeftHipRoot",
        "RHipJoint": "RightHipRoot",
    }  # unnamed in HumanIK: found by structure
    names = [n if j in data.end_sites else extra.get(n, TO_MIXAMO[n]) for j, n in enumerate(data.names)]
    n = len(names)
    joints = [j for j in range(n) if j not in data.end_sites]
    t = data.values.shape[0]
    rot = np.zeros((t, n, 4))
    rot[..., 3] = 1.0
    root = np.zeros((t, 3))
    col = 0
    for j, chans in enumerate(data.channels):
        r = [c for c in chans if c.endswith("rotation")]
        idx = {c: col + k for k, c in enumerate(chans)}
        col += len(chans)
        if r:
            rot[:, j] = Rotation.from_euler(
                "".join(c[0] for c in r), data.values[:, [idx[c] for c in r]], degrees=True
            ).as_quat()
        if j == 0:
            root = data.values[:, [idx[c] for c in ("Xposition", "Yposition", "Zposition")]]
    offsets, rot = bone_axis_frames(
        data.parents, data.offsets.copy(), rot, joints, np.random.default_rng(seed)
    )
    k = 100.0
    columns, channels = [], []
    for j in range(n):
        if j in data.end_sites:
            channels.append([])
            continue
        channels.append(["Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"])
        columns.append(root * k if j == 0 else np.broadcast_to(offsets[j] * k, (t, 3)))
        columns.append(Rotation.from_quat(rot[:, j]).as_euler("ZYX", degrees=True))
    return format_bvh(
        BvhData(
            names,
            data.parents,
            offsets * k,
            channels,
            data.end_sites,
            data.frame_time,
            np.concatenate(columns, axis=1),
        ),
        digits=6,
    )
