"""The virtual instructor: an MJCF humanoid generated from a :class:`Skeleton`, posed per frame.

Every non-end-site node of the skeleton becomes a body ``{prefix}{node}`` at its rest
offset in the parent body (rest frames are world-aligned, as in the motion model), with a
free joint on the root and a ball joint on every other body; end sites become sites.
So MuJoCo's forward kinematics of ``instructor_qpos(motion)`` reproduces
``motion.forward_kinematics()`` exactly (a test checks it to 1e-6 m).

Looks: a capsule per bone (radius by CMU bone, zero-length bones skipped), a sphere for
the head, small spheres for the hands and boxes for the feet; skin, shirt, trousers and
shoe materials. Geoms never collide (the instructor is kinematic).
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion, Skeleton

#: Capsule radius (m) by CMU bone; other bones get ``0.03``.
RADII: dict[str, float] = {
    "root": 0.09,
    "lhipjoint": 0.08,
    "rhipjoint": 0.08,
    "lowerback": 0.11,
    "upperback": 0.12,
    "thorax": 0.12,
    "lowerneck": 0.05,
    "upperneck": 0.05,
    "head": 0.05,
    "lclavicle": 0.05,
    "rclavicle": 0.05,
    "lhumerus": 0.045,
    "rhumerus": 0.045,
    "lradius": 0.037,
    "rradius": 0.037,
    "lwrist": 0.033,
    "rwrist": 0.033,
    "lhand": 0.03,
    "rhand": 0.03,
    "lfingers": 0.02,
    "rfingers": 0.02,
    "lthumb": 0.013,
    "rthumb": 0.013,
    "lfemur": 0.07,
    "rfemur": 0.07,
    "ltibia": 0.05,
    "rtibia": 0.05,
    "lfoot": 0.035,
    "rfoot": 0.035,
    "ltoes": 0.03,
    "rtoes": 0.03,
}
#: Material by CMU bone (default: shirt).
_SKIN = {
    "lowerneck",
    "upperneck",
    "head",
    "lradius",
    "rradius",
    "lwrist",
    "rwrist",
    "lhand",
    "rhand",
    "lfingers",
    "rfingers",
    "lthumb",
    "rthumb",
}
_TROUSERS = {"root", "lhipjoint", "rhipjoint", "lfemur", "rfemur", "ltibia", "rtibia"}
_SHOES = {"lfoot", "rfoot", "ltoes", "rtoes"}
MATERIALS: dict[str, str] = {
    "skin": "0.87 0.69 0.57 1",
    "shirt": "0.18 0.42 0.74 1",
    "trousers": "0.20 0.22 0.28 1",
    "shoes": "0.08 0.08 0.09 1",
}
_MIN_BONE_M = 1e-4


def _material(bone: str | None) -> str:
    if bone in _SKIN:
        return "skin"
    if bone in _TROUSERS:
        return "trousers"
    if bone in _SHOES:
        return "shoes"
    return "shirt"


def _v(x: np.ndarray) -> str:
    return " ".join(f"{float(c):.9g}" for c in x)


def body_order(skeleton: Skeleton) -> list[int]:
    """Nodes that are bodies (not end sites), in MuJoCo body order (XML depth-first)."""
    out: list[int] = []

    def visit(j: int) -> None:
        out.append(j)
        for c in skeleton.children(j):
            if c not in skeleton.end_sites:
                visit(c)

    visit(0)
    return out


@dataclass(frozen=True)
class InstructorXML:
    """MJCF fragments of the instructor: ``assets`` (materials), ``body`` (for worldbody)."""

    assets: str
    body: str
    prefix: str
    bodies: tuple[int, ...]  # skeleton nodes, in body order

    def standalone(self, stage: bool = True, props: tuple = ()) -> str:
        """A complete, loadable model: the instructor, plus a floor and a light unless
        ``stage=False`` (for attaching into a scene that has its own), plus ``props``
        (:class:`rlfd_study.render.support.Prop` boxes standing on the floor: the bench or
        seat a lying or seated performer rests on)."""
        floor_assets = (
            (
                '    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.55 0.55" rgb2="0.45 0.45 0.45" width="256" height="256"/>\n'
                '    <material name="floor" texture="grid" texrepeat="8 8"/>\n'
            )
            if stage
            else ""
        )
        floor = (
            (
                '    <light name="key" pos="1 -1 3" dir="-0.3 0.3 -1" directional="true"/>\n'
                '    <geom name="floor" type="plane" size="5 5 0.05" material="floor"/>\n'
            )
            if stage
            else ""
        )
        prop_assets = (
            '    <material name="support" rgba="0.46 0.40 0.34 1" specular="0.1" shininess="0.2"/>\n'
            if props
            else ""
        )
        prop_geoms = "".join(
            f'    <geom name={quoteattr(f"{p.name}_{i}" if i else p.name)} type="box" '
            f'pos="{p.pos[0]:.6g} {p.pos[1]:.6g} {p.size[2] / 2:.6g}" '
            f'size="{p.size[0] / 2:.6g} {p.size[1] / 2:.6g} {p.size[2] / 2:.6g}" material="support" '
            f'contype="0" conaffinity="0" group="1"/>\n'
            for i, p in enumerate(props)
        )
        return (
            '<mujoco model="instructor">\n'
            '  <compiler angle="radian"/>\n'
            '  <visual><headlight ambient="0.4 0.4 0.4"/></visual>\n'
            "  <asset>\n"
            f"{floor_assets}{self.assets}{prop_assets}"
            "  </asset>\n"
            "  <worldbody>\n"
            f"{floor}{prop_geoms}{self.body}"
            "  </worldbody>\n"
            "</mujoco>\n"
        )


def instructor_xml(skeleton: Skeleton, prefix: str = "instructor/") -> InstructorXML:
    """Generate the instructor's MJCF from a skeleton (see the module docstring)."""
    mat = {k: f"{prefix}{k}" for k in MATERIALS}
    assets = "".join(
        f'    <material name={quoteattr(mat[k])} rgba="{rgba}" specular="0.2" shininess="0.3"/>\n'
        for k, rgba in MATERIALS.items()
    )
    writer = _BodyWriter(skeleton, prefix, mat)
    writer.visit(0, 2)
    return InstructorXML(
        assets=assets, body="\n".join(writer.lines) + "\n", prefix=prefix, bodies=tuple(body_order(skeleton))
    )


def _bone_of(sk: Skeleton) -> dict[int, str]:
    """Node -> CMU bone name. (mocap #13) joints no CMU bone names (a Mixamo file's extra
    finger joints) look like their parent's bone."""
    bone_of = {node: bone for bone, node in sk.bone_nodes.items()}
    for j in range(1, sk.n_nodes):
        if j not in bone_of and int(sk.parents[j]) in bone_of:
            bone_of[j] = bone_of[int(sk.parents[j])]
    return bone_of


def _above_pelvis(sk: Skeleton) -> set[int]:
    """Nodes above the pelvis (a floor node, Bandai-Namco): they draw nothing."""
    above, p = set(), int(sk.parents[sk.bone_nodes.get("root", 0)])
    while p >= 0:
        above.add(p)
        p = int(sk.parents[p])
    return above


class _BodyWriter:
    """Writes the nested ``<body>`` elements of a skeleton, one node at a time."""

    COMMON = 'contype="0" conaffinity="0" group="1"'

    def __init__(self, sk: Skeleton, prefix: str, mat: dict[str, str]) -> None:
        self.sk, self.prefix, self.mat = sk, prefix, mat
        self.bone_of = _bone_of(sk)
        self.above_pelvis = _above_pelvis(sk)
        self.head_node = sk.bone_nodes.get("head")
        self.hand_nodes = {sk.bone_nodes.get(b) for b in ("lhand", "rhand")} - {None}
        self.foot_nodes = {sk.bone_nodes.get(b) for b in ("lfoot", "rfoot")} - {None}
        self.lines: list[str] = []

    def visit(self, j: int, depth: int) -> None:
        sk, prefix, lines = self.sk, self.prefix, self.lines
        tab = "  " * depth
        pos = np.zeros(3) if j == 0 else sk.offsets[j]
        lines.append(f'{tab}<body name={quoteattr(prefix + sk.names[j])} pos="{_v(pos)}">')
        inner = tab + "  "
        if j == 0:
            lines.append(f"{inner}<freejoint name={quoteattr(prefix + sk.names[j])}/>")
        else:
            lines.append(f'{inner}<joint name={quoteattr(prefix + sk.names[j])} type="ball" damping="0"/>')
        lines.append(f'{inner}<inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>')
        kids = sk.children(j)
        self._bone_geoms(j, kids, inner)
        if j in self.hand_nodes:
            lines.append(
                f'{inner}<geom type="sphere" size="0.045" pos="0 0 0" material={quoteattr(self.mat["skin"])} {self.COMMON}/>'
            )
        if j in self.foot_nodes:
            self._shoe(kids, inner)
        for c in kids:
            if c in sk.end_sites:
                lines.append(
                    f'{inner}<site name={quoteattr(prefix + sk.names[c])} pos="{_v(sk.offsets[c])}" size="0.01" group="3"/>'
                )
            else:
                self.visit(c, depth + 1)
        lines.append(f"{tab}</body>")

    def _bone_geoms(self, j: int, kids, inner: str) -> None:
        """A capsule to each child (a sphere for the head; feet get a shoe instead)."""
        bone = self.bone_of.get(j)
        material = self.mat[_material(bone)]
        radius = RADII.get(bone or "", 0.03)
        common = self.COMMON
        for c in kids:
            off = self.sk.offsets[c]
            length = float(np.linalg.norm(off))
            if length < _MIN_BONE_M or j in self.above_pelvis:
                continue
            if j == self.head_node:
                r = float(np.clip(0.55 * length, 0.08, 0.12))
                self.lines.append(
                    f'{inner}<geom type="sphere" size="{r:.4g}" pos="{_v(off / 2)}" material={quoteattr(material)} {common}/>'
                )
            elif j in self.foot_nodes:
                continue  # drawn as a shoe below
            else:
                self.lines.append(
                    f'{inner}<geom type="capsule" size="{radius:.4g}" fromto="0 0 0 {_v(off)}" material={quoteattr(material)} {common}/>'
                )

    def _shoe(self, kids, inner: str) -> None:
        ends = [self.sk.offsets[c] for c in kids if np.linalg.norm(self.sk.offsets[c]) >= _MIN_BONE_M]
        if ends:
            off = ends[0]
            length = float(np.linalg.norm(off))
            self.lines.append(
                f'{inner}<geom type="ellipsoid" size="0.05 0.05 {max(0.5 * length + 0.03, 0.06):.4g}" pos="{_v(off / 2)}" '
                f'zaxis="{_v(off / length)}" material={quoteattr(self.mat["shoes"])} {self.COMMON}/>'
            )


def instructor_qpos(motion: Motion) -> np.ndarray:
    """qpos (T, 7 + 4 * (bodies - 1)): free joint xyz + quat wxyz, then each ball joint's
    quat wxyz, in body order (:func:`body_order`)."""
    if motion.translations is not None:
        raise InputError(
            "this motion moves joints by translation (BVH position channels on non-root joints); "
            "the instructor has rotational joints only",
            file=motion.source or None,
        )
    order = body_order(motion.skeleton)
    t = motion.n_frames
    q = motion.rotations[:, order][..., [3, 0, 1, 2]]  # xyzw -> wxyz
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    out = np.empty((t, 3 + 4 * len(order)))
    out[:, :3] = motion.root_positions
    out[:, 3:] = q.reshape(t, -1)
    return out
