"""Approximate imitation (paper Section 3.3, Algorithm 2), the direction-matching
alternative (docs/pepper_kinematics.md, arm angles from directions) and an imitation fidelity figure.

Algorithm 2, as implemented (``method="algorithm2"``, the default):

* The correspondence (the robot's ``correspondence.yaml``, e.g.
  ``rlfd_study/data/robots/pepper/correspondence.yaml``) maps a human frame, measured
  against a human parent frame, to a short chain of robot joints with their axes.
* **Rotation alignment** from the two rest poses: the human rest pose is the skeleton with
  every local rotation identity (the CMU T-pose: arms out sideways, every node frame
  aligned with the world: x forward, y left, z up); Pepper's zero pose has every joint
  frame aligned the same way, arms pointing forward. ``Rotate_align`` takes the robot
  link's rest direction onto the human bone's rest direction, so the instructor's T-pose
  maps to Pepper's arms out sideways and hanging arms to hanging arms. Its twist about the
  link puts Pepper's ElbowRoll axis on the instructor's elbow hinge along the whole arm
  (``hinge`` in the file; :func:`hinge_axis`), so the elbow bends in the instructor's
  bending plane; elsewhere the twist is the shortest arc.
* **Translation alignment**: the shift that puts the human bone end on the robot link end
  (``rest * (robot length - human length)``). It moves frames, not their orientation, so
  it does not change any angle; it is kept on :class:`Alignment` for inspection.
* Per frame: ``T_i' = Translate_align * T_i * Rotate_align``; the rotation of the aligned
  frame relative to the aligned parent frame is ``B^-1 Q A`` (``Q`` the human relative
  rotation, ``A`` this entry's alignment, ``B`` the alignment of the entry whose human bone
  is the parent, identity otherwise); inverted where the robot joints move the parent
  (Pepper's legs move relative to the torso).
* **Euler angles and DoF truncation**: scipy's intrinsic Euler decomposition in the robot
  chain's own axis order, followed by the missing axes in x, y, z order; the first
  ``len(joints)`` angles are kept, the rest dropped. The paper's (roll, pitch, yaw) are
  "first, second, third rotation of the chain": for Pepper's shoulder they are
  ShoulderPitch (y), ShoulderRoll (z), ElbowYaw (x); for the elbow (1 DoF) only the first,
  ElbowRoll (z); for the head, HeadYaw (z) then HeadPitch (y).

Three departures from the paper's text, each with the literal behaviour kept:

* **Torso reference** (``torso_reference``, ``engagement.imitation_torso_reference``): the
  paper measures the trunk against the world (the pelvis heading). A performer who lies
  prone (swimming) or on a bench (breast stroke) is then 70-90 degrees "bowed", beyond
  Pepper's +-59.5 degree HipPitch, and the hips sit at the limit in ~96 % of frames while
  the stroke's torso motion is lost. ``clip`` measures the trunk against the performer's
  reference posture over the clip (:func:`torso_reference_frame`: the clip's mean thorax
  orientation in a heading frame that stays defined when lying), i.e. the reference
  becomes the parent entry's rotation alignment, so Pepper shows the changes of the torso.
  ``clip`` is the default for every skill, so one study has one reference (the hips at
  their limits under each: the README's imitation section; the price: a boxer's constant
  crouch is not shown, only its changes). ``auto`` takes ``clip`` only when the world-referenced trunk
  angle of the median frame is outside Pepper's hip range, else ``world`` (a reference per
  clip). ``world`` is the closest reading of the paper's text (its trunk against the world;
  the heading frame is this package's choice), the one ``engagement.preset: paper`` takes.
* **ElbowYaw near a straight elbow** (:func:`condition_elbow_yaw`): with the elbow
  straight, the forearm's direction carries no twist about the upper arm, so ElbowYaw is
  ill-conditioned there (a 1e-6 degree input change can swing it ~1 rad: a visible flick).
  Each frame moves ElbowYaw toward its new value only by the weight
  ``min(1, sin(bend) / sin 25deg)`` (``bend``: the instructor's elbow angle; the twist's
  sensitivity to the input grows as ``1 / sin(bend)``), holding the last well-conditioned value as the
  elbow straightens (deterministic, continuous in the input); a twist beyond Pepper's
  +-119.5 degree range holds the end of the range on the side the joint is at, so a twist
  whose Euler angle flips between +pi and -pi cannot swing the forearm across the range.
* **Body clearance** (``body_clearance``, ``engagement.imitation_body_clearance``): the
  mapped angles ignore the robot's shape, so a boxer's guard puts Pepper's forearms through
  its chest tablet; :func:`rlfd_study.engagement.body_clearance.clear_of_body` rolls such an
  arm outward at the shoulder just enough to clear the body, smoothly, after the limits and the
  delay below (the rest pose held until the buffer fills stays as it is).

Every function takes the robot (:class:`~rlfd_study.robot.model.Robot`) it imitates with:
its joint table, rest pose, joint roles (``arms``, ``head``, ``trunk``) and kinematics; the
text above describes Pepper, the bundled robot.

Then angles are clamped to the joint ranges, delayed by ``round(delay * fps)`` frames
(the robot holds its rest pose, StandInit with the arms hanging, until the buffer fills)
and rate-limited to Pepper's joint velocities. The base never travels.

Imitation style: ``anatomical`` (default; the instructor's left arm drives Pepper's left
arm, a head turn to the instructor's left turns Pepper's head to its own left) or
``mirror`` (as a mirror image: the human pose is reflected in its sagittal plane, left and
right swapped, before the same mapping).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)
from scipy.spatial.transform import Rotation

from rlfd_study.choices import IMITATION_METHODS, IMITATION_STYLES, TORSO_REFERENCES
from rlfd_study.engagement.body_clearance import clear_of_body
from rlfd_study.engagement.settings import DEFAULT_IMITATION, ImitationSettings
from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion
from rlfd_study.mocap.names import PAIRED_BONES
from rlfd_study.robot.model import Robot

ELBOW_FULL_WEIGHT = np.radians(
    25.0
)  # ElbowYaw follows fully from this elbow bend on (see condition_elbow_yaw)
ROOT_HEADING = "root_heading"
_MIRROR = np.diag([1.0, -1.0, 1.0])  # reflection in the sagittal (x-z) plane


#: Algorithm 2 as the paper states it: the trunk against the world, ElbowYaw unconditioned, the
#: arms free to pass through the robot's body
LITERAL = ImitationSettings(torso_reference="world", elbow_yaw_hold=False, body_clearance=False)


@dataclass(frozen=True)
class Correspondence:
    """One entry of the correspondence file (see the file's header for the fields)."""

    human: str
    parent: str
    joints: tuple[str, ...]
    axes: str
    rest: np.ndarray
    signs: np.ndarray
    invert: bool = False
    line: int | None = None
    #: (human bone, robot axis vector scaled by the sign): the twist of the alignment puts
    #: this robot joint axis on that bone's hinge axis (see :func:`hinge_axis`)
    hinge: tuple[str, np.ndarray] | None = None
    length: float = 0.0  #: robot link length (m), for the translation alignment

    @property
    def sequence(self) -> str:
        """scipy intrinsic Euler sequence: the chain's axes, then the missing ones."""
        rest = [a for a in "xyz" if a not in self.axes]
        return (self.axes + "".join(rest)).upper()


@dataclass(frozen=True)
class Alignment:
    """Rest-pose alignment of one entry: rotation ``A`` (human frame -> aligned frame) and
    the translation alignment (metres, in the parent frame)."""

    rotation: Rotation
    translation: np.ndarray


def mirror_bone(name: str) -> str:
    """``lhumerus`` <-> ``rhumerus``; unpaired bones (thorax, head, ...) unchanged."""
    if name[:1] in ("l", "r") and name[1:] in PAIRED_BONES:
        return ("r" if name[0] == "l" else "l") + name[1:]
    return name


def _bone_name(name: str, file: str, line: int | None, field: str) -> str:
    from rlfd_study.mocap import names as aliases

    if name == ROOT_HEADING and field.endswith("parent"):
        return name
    if name in aliases.CMU_BONES:
        return name
    found = {t[name] for t in (aliases.MB_ALIASES, aliases.MAX_ALIASES) if name in t}
    if len(found) == 1:
        return found.pop()
    if len(found) > 1:
        raise InputError(
            f"{name!r} names different CMU bones in the two BVH releases ({', '.join(sorted(found))}); "
            "use the CMU bone name",
            file=file,
            line=line,
            field=field,
        )
    raise InputError(
        f"unknown human joint {name!r}; expected a CMU bone ({', '.join(aliases.CMU_BONES)}) or a BVH alias",
        file=file,
        line=line,
        field=field,
    )


_ENTRY_KEYS = ("human", "parent", "joints", "axes", "rest", "sign", "invert", "hinge", "length")
_SHAPE = "joints must be a list of names and rest a 3-vector"
#: what load_correspondence passes every entry's validators (file, line, where, robot, driven, index)
_Context = dict[str, Any]
_ABSENT: Any = object()  # a required key the entry does not give


def _problem(info: ValidationInfo, message: str, part: str = "") -> InputError:
    """An InputError at the entry being validated (context: file, line, where)."""
    ctx = cast(_Context, info.context)
    return InputError(message, file=ctx["file"], line=ctx["line"], field=ctx["where"] + part)


class _EntrySpec(BaseModel):
    """One entry of the correspondence file (the fields of :class:`Correspondence`).

    Checked in the order of the fields, then of :meth:`_robot_side`; the first problem is
    raised at once as an InputError at the entry's line (context ``file``, ``line``,
    ``where`` = ``entries[i]``, ``driven``: robot joint -> index of the entry driving it,
    ``robot``: the :class:`~rlfd_study.robot.model.Robot` whose joints these are).
    """

    model_config = ConfigDict(arbitrary_types_allowed=True)
    human: str = Field(_ABSENT, validate_default=True)
    parent: str = Field(_ABSENT, validate_default=True)
    joints: tuple[str, ...] = Field(_ABSENT, validate_default=True)
    axes: str = Field(_ABSENT, validate_default=True)
    rest: np.ndarray = Field(_ABSENT, validate_default=True)
    sign: Any = _ABSENT  # default: +1 per joint
    invert: Any = False
    hinge: Any = _ABSENT  # default: none
    length: Any = 0.0

    @model_validator(mode="before")
    @classmethod
    def _mapping(cls, entry: Any, info: ValidationInfo) -> Any:
        if not isinstance(entry, dict):
            raise _problem(info, "expected a mapping with human, parent, joints, axes, rest")
        unknown = set(entry) - set(_ENTRY_KEYS)
        if unknown:
            raise _problem(info, f"unknown keys {sorted(unknown)}")
        return entry

    @field_validator("human", "parent", "joints", "axes", "rest", mode="before")
    @classmethod
    def _given(cls, v: Any, info: ValidationInfo) -> Any:
        """Each required key present and of its shape (bone names resolved), in field order."""
        if v is _ABSENT:
            raise _problem(info, f"missing key {info.field_name!r}")
        ctx = cast(_Context, info.context)
        try:
            if info.field_name in ("human", "parent"):
                return _bone_name(str(v), ctx["file"], ctx["line"], f"{ctx['where']}.{info.field_name}")
            if info.field_name == "joints":
                return tuple(str(j) for j in v)
            if info.field_name == "axes":
                return str(v).lower()
            return np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise _problem(info, _SHAPE) from None

    @model_validator(mode="after")
    def _robot_side(self, info: ValidationInfo) -> _EntrySpec:
        """The robot joints, their axes, the rest direction, signs, hinge and link length."""
        self._check_joints(info)
        joints, axes = self.joints, self.axes
        one_each = len(axes) == len(joints) and not set(axes) - set("xyz") and len(set(axes)) == len(axes)
        if not 1 <= len(joints) <= 3 or not one_each:
            raise _problem(
                info,
                f"axes must give one distinct axis (x, y or z) per joint, got {axes!r} for "
                f"{len(joints)} joints",
                ".axes",
            )
        if self.rest.shape != (3,) or np.linalg.norm(self.rest) < 1e-9:
            raise _problem(info, "rest must be a non-zero 3-vector", ".rest")
        self.sign = self._signs(info)
        self.hinge = self._hinge(info)
        try:
            self.length = float(self.length)
        except (TypeError, ValueError):
            raise _problem(info, "length must be a number of metres", ".length") from None
        self.invert = bool(self.invert)
        return self

    def _check_joints(self, info: ValidationInfo) -> None:
        ctx = cast(_Context, info.context)
        driven, robot = ctx["driven"], ctx["robot"]
        for j in self.joints:
            if j not in robot.joint_names:
                raise _problem(
                    info,
                    f"unknown {robot.title} joint {j!r}; expected one of {', '.join(robot.joint_names)}",
                    ".joints",
                )
            if j in driven:
                raise _problem(
                    info, f"{robot.title} joint {j!r} is already driven by entries[{driven[j]}]", ".joints"
                )
            driven[j] = cast(_Context, info.context)["index"]

    def _signs(self, info: ValidationInfo) -> np.ndarray:
        try:
            signs = np.asarray([1] * len(self.joints) if self.sign is _ABSENT else self.sign, dtype=float)
        except (TypeError, ValueError):
            signs = np.empty(0)
        if signs.shape != (len(self.joints),) or not np.all(np.isin(signs, (-1.0, 1.0))):
            raise _problem(info, "sign must list +1 or -1 per joint", ".sign")
        return signs

    def _hinge(self, info: ValidationInfo) -> tuple[str, np.ndarray] | None:
        h = self.hinge
        if h is _ABSENT:
            return None
        if (
            not isinstance(h, dict)
            or set(h) - {"bone", "axis", "sign"}
            or str(h.get("axis", "")).lower() not in ("x", "y", "z")
            or h.get("sign", 1) not in (1, -1)
        ):
            raise _problem(info, "hinge must be {bone: <CMU bone>, axis: x|y|z, sign: 1|-1}", ".hinge")
        vec = np.eye(3)["xyz".index(str(h["axis"]).lower())] * float(h.get("sign", 1))
        ctx = cast(_Context, info.context)
        return _bone_name(str(h.get("bone")), ctx["file"], ctx["line"], f"{ctx['where']}.hinge.bone"), vec


def load_correspondence(robot: Robot, path: str | Path | None = None) -> list[Correspondence]:
    """Read and check a correspondence YAML for ``robot`` (default: the robot's own file)."""
    from rlfd_study.yamlload import load_with_lines  # one parse (libyaml), alias/depth caps, UTF-8 offsets

    path = Path(path) if path is not None else robot.correspondence
    file = str(path)
    data, lines = load_with_lines(path, "correspondence file")
    if not isinstance(data, dict) or not isinstance(data.get("entries"), list) or not data["entries"]:
        raise InputError(
            "expected a mapping with a non-empty list 'entries'", file=file, line=1, field="entries"
        )
    out: list[Correspondence] = []
    driven: dict[str, int] = {}
    for i, entry in enumerate(data["entries"]):
        line = lines.line(("entries", i))
        context = {
            "file": file,
            "line": line,
            "where": f"entries[{i}]",
            "driven": driven,
            "index": i,
            "robot": robot,
        }
        try:
            e = _EntrySpec.model_validate(entry, context=context)
        except ValidationError as exc:  # the validators raise InputError themselves; this is a safety net
            raise InputError(exc.errors()[0]["msg"], file=file, line=line, field=f"entries[{i}]") from None
        out.append(
            Correspondence(
                e.human,
                e.parent,
                e.joints,
                e.axes,
                e.rest / np.linalg.norm(e.rest),
                e.sign,
                e.invert,
                line,
                e.hinge,
                e.length,
            )
        )
    return out


def check_skeleton(
    entries: list[Correspondence], motion: Motion, style: str = "anatomical", file: str | None = None
) -> None:
    """Every bone the correspondence reads exists in this motion's skeleton (``file``: the
    correspondence file, named in the error)."""
    bones = motion.skeleton.bone_nodes
    missing: dict[str, int | None] = {}  # every bone without a counterpart, at its first entry's line
    for e in entries:
        for name in (e.human, e.parent) + ((e.hinge[0],) if e.hinge else ()):
            if name == ROOT_HEADING:
                continue
            name = mirror_bone(name) if style == "mirror" else name
            if name not in bones or name not in motion.skeleton.canonical_points:
                missing.setdefault(name, e.line)
    if missing:
        naming = motion.notes.naming if motion.notes is not None else "?"
        raise InputError(
            f"the motion's skeleton ({motion.source or 'clip'}, naming {naming}) has no joint for "
            f"{', '.join(missing)}, which the correspondence needs (mapped: {', '.join(sorted(bones))}); "
            "see `rlfd-study mocap info` for how its joints were mapped",
            file=file,
            line=next(iter(missing.values())),
            field="human",
        )


# -- human side ---------------------------------------------------------------------------
@dataclass(frozen=True)
class HumanPose:
    """World rotations and positions of every node, mirrored when asked (one FK pass)."""

    motion: Motion
    rotations: Rotation  # flattened (T * J,)
    positions: np.ndarray  # (T, J, 3)
    mirror: bool

    @classmethod
    def of(cls, motion: Motion, style: str = "anatomical") -> HumanPose:
        if style not in IMITATION_STYLES:
            raise InputError(
                f"imitation style must be one of {', '.join(IMITATION_STYLES)}, got {style!r}",
                field="imitation_style",
            )
        pos, quats = motion.forward_kinematics()
        return cls(motion, Rotation.from_quat(quats.reshape(-1, 4)), pos, style == "mirror")

    def _node_world(self, node: int) -> Rotation:
        t, j = self.positions.shape[:2]
        return self.rotations[np.arange(t) * j + node]

    def world(self, bone: str) -> Rotation:
        """World rotation (T,) of the frame of CMU ``bone`` (or the root heading)."""
        sk = self.motion.skeleton
        src = mirror_bone(bone) if self.mirror else bone
        if bone == ROOT_HEADING:
            fwd = self._node_world(sk.bone_nodes.get("root", 0)).apply([1.0, 0.0, 0.0])
            r = Rotation.from_euler("z", np.arctan2(fwd[:, 1], fwd[:, 0])[:, None])
        else:
            r = self._node_world(sk.bone_nodes[src])
        return _mirror_rot(r) if self.mirror else r

    def local(self, bone: str) -> Rotation:
        """Local rotation (T,) of CMU ``bone`` relative to its parent node (mirrored when asked)."""
        src = mirror_bone(bone) if self.mirror else bone
        r = Rotation.from_quat(self.motion.rotations[:, self.motion.skeleton.bone_nodes[src]])
        return _mirror_rot(r) if self.mirror else r

    def point(self, bone: str) -> np.ndarray:
        """World position (T, 3) of the end point of CMU ``bone``."""
        src = mirror_bone(bone) if self.mirror else bone
        p = self.positions[:, self.motion.skeleton.canonical_points[src]]
        return p @ _MIRROR if self.mirror else p

    def rest_direction(self, bone: str) -> tuple[np.ndarray, float]:
        """Unit rest direction of ``bone`` (world-aligned rest axes) and its length."""
        sk = self.motion.skeleton
        src = mirror_bone(bone) if self.mirror else bone
        v = np.asarray(sk.offsets[sk.canonical_points[src]], dtype=float)
        if self.mirror:
            v = _MIRROR @ v
        n = float(np.linalg.norm(v))
        return (v / n if n > 1e-9 else np.array([0.0, 0.0, 1.0])), n


def _mirror_rot(r: Rotation) -> Rotation:
    m = r.as_matrix()
    return Rotation.from_matrix(_MIRROR @ m @ _MIRROR)


def _shortest_arc(a: np.ndarray, b: np.ndarray) -> Rotation:
    """The smallest rotation taking unit vector ``a`` onto unit vector ``b``."""
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(np.dot(a, b))
    if s < 1e-9:
        if c > 0:
            return Rotation.identity()
        perp = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return Rotation.from_rotvec(np.pi * perp / np.linalg.norm(perp))
    return Rotation.from_rotvec(axis / s * np.arctan2(s, c))


def hinge_axis(human: HumanPose, bone: str, across: np.ndarray) -> np.ndarray | None:
    """The hinge axis of ``bone`` (unit, rest axes, perpendicular to ``across``): the
    dominant axis of its local rotations over the clip, oriented so its mean angle is
    positive. A skeleton carries no joint-axis frames (a BVH has none; our ASF motion model
    keeps rotations in world-aligned rest axes), so this is where the elbow's flexion axis
    comes from; for a CMU ASF elbow (one DoF) it is exact. None when the bone never turns.
    """
    v = human.local(bone).as_rotvec()
    v = v - np.outer(v @ across, across)
    scatter = v.T @ v
    if np.trace(scatter) < 1e-8:
        return None
    axis = np.linalg.eigh(scatter)[1][:, -1]
    if np.sum(v @ axis) < 0:
        axis = -axis
    return axis / np.linalg.norm(axis)


def _two_vector(r1: np.ndarray, r2: np.ndarray, h1: np.ndarray, h2: np.ndarray) -> Rotation:
    """The rotation taking r1 onto h1 and r2 (made perpendicular to r1) onto h2's direction."""

    def basis(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        b = b - np.dot(b, a) * a
        b = b / np.linalg.norm(b)
        return np.column_stack([a, b, np.cross(a, b)])

    return Rotation.from_matrix(basis(h1, h2) @ basis(r1, r2).T)


def posture_heading(human: HumanPose) -> Rotation:
    """Heading (T,) of the pelvis about the world vertical, defined for lying performers too.

    ``root_heading`` turns the pelvis's forward axis into a yaw; for a prone performer that
    axis points at the floor and its yaw is noise (126_03: spread over 400 degrees). Here
    the pelvis axis taken is the one horizontal in the clip's mean posture: the forward axis
    made perpendicular to the clip's mean "up" seen from the pelvis, or the pelvis's long
    axis when the forward axis is near vertical on average (lying face down or up)."""
    sk = human.motion.skeleton
    pel = human._node_world(sk.bone_nodes.get("root", 0))
    if human.mirror:
        pel = _mirror_rot(pel)
    up_b = pel.inv().apply([0.0, 0.0, 1.0]).mean(axis=0)
    up_b /= max(np.linalg.norm(up_b), 1e-12)
    axis = np.array([1.0, 0.0, 0.0])
    for cand in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])):
        flat = cand - np.dot(cand, up_b) * up_b
        if np.linalg.norm(flat) > 0.5:
            axis = flat / np.linalg.norm(flat)
            break
    f = pel.apply(axis)
    return Rotation.from_euler("z", np.unwrap(np.arctan2(f[:, 1], f[:, 0]))[:, None])


def torso_reference_frame(human: HumanPose, bone: str = "thorax") -> Rotation:
    """World rotation (T,) of the performer's reference torso frame: the posture heading
    times the clip's mean orientation of ``bone`` relative to it (scipy's chordal mean).
    The trunk measured against it is the change of the torso, not its constant posture."""
    heading = posture_heading(human)
    mean = (heading.inv() * human.world(bone)).mean()
    return heading * mean


def _trunk_entries(entries: list[Correspondence]) -> list[Correspondence]:
    return [e for e in entries if e.parent == ROOT_HEADING]


def choose_torso_reference(
    robot: Robot, entries: list[Correspondence], human: HumanPose, reference: str = "auto"
) -> str:
    """``world`` or ``clip`` for ``reference`` (``auto``: ``clip`` when the world-referenced
    trunk angle of the median frame lies outside the robot's range for any trunk joint the
    correspondence drives, i.e. the performer's posture is out of reach; else ``world``)."""
    if reference not in TORSO_REFERENCES:
        raise InputError(
            f"torso reference must be one of {', '.join(TORSO_REFERENCES)}, got {reference!r}",
            field="imitation_torso_reference",
        )
    if reference != "auto":
        return reference
    trunk = _trunk_entries(entries)
    if not trunk:
        return "world"
    q = algorithm2_angles(robot, trunk, human, LITERAL)
    cols = [robot.index(j) for e in trunk for j in e.joints]
    med = np.median(q[:, cols], axis=0)
    return "clip" if np.any((med < robot.lower[cols]) | (med > robot.upper[cols])) else "world"


def elbow_bend(human: HumanPose) -> np.ndarray:
    """The instructor's elbow bend (T, 2; left, right; radians): the angle between upper arm
    and forearm, 0 = straight, where the forearm says nothing about the twist."""
    out = []
    for side in ("L", "R"):
        u, f = human_arm_directions(human, side)
        out.append(np.arccos(np.clip(np.sum(u * f, axis=1), -1, 1)))
    return np.stack(out, axis=1)


def condition_elbow_yaw(
    robot: Robot, q: np.ndarray, start: np.ndarray | None = None, bend: np.ndarray | None = None
) -> np.ndarray:
    """Elbow yaw (both sides, ``robot.arms``) blended toward a hold as the elbow straightens.

    ``y[t] = y[t-1] + w[t] * (yaw[t] - y[t-1])``, ``w = min(1, sin(bend) /
    sin 25deg)`` with ``bend`` (T, 2: the instructor's elbow bend, :func:`elbow_bend`; default
    the unclamped ElbowRoll of the same frame); ``y[-1]`` is ``start``
    (default the rest pose's, the pose before the clip). With the elbow bent 25 degrees or more it is the input; with
    it straight the last well-conditioned value is held, so an ill-conditioned ElbowYaw
    cannot flick the forearm. A target beyond the range is the range's end on the held
    value's side (the clamp alone jumps from one end to the other when the twist passes
    180 degrees). Returns a copy of ``q`` (T, n_joints)."""
    q = np.array(q, dtype=float, copy=True)
    sides = [k for k, s in enumerate(("L", "R")) if robot.arms[s]]  # a robot may lack an arm
    if not sides:
        return q
    yaw = [robot.arms[("L", "R")[k]][2] for k in sides]
    roll = [robot.arms[("L", "R")[k]][3] for k in sides]
    bend = np.minimum(np.abs(q[:, roll] if bend is None else np.asarray(bend)[:, sides]), np.pi / 2)
    w = np.minimum(1.0, np.sin(bend) / np.sin(ELBOW_FULL_WEIGHT))
    src = q[:, yaw]
    lo, hi = robot.lower[yaw], robot.upper[yaw]
    y = np.asarray(robot.rest_pose if start is None else start, dtype=float)[yaw].copy()
    for t in range(q.shape[0]):
        x = src[t]
        # a twist beyond the range (the Euler angle flips sign as it passes 180 deg): the end of
        # the range on the held value's side, so the forearm does not swing across the range
        x = np.where((x < lo) | (x > hi), np.where(y - lo < hi - y, lo, hi), x)
        y = y + w[t] * (x - y)
        q[t, yaw] = y
    return q


def alignments(entries: list[Correspondence], human: HumanPose) -> dict[str, Alignment]:
    """Rotation and translation alignment of every entry, keyed by its human bone.

    The rotation takes the robot rest link onto the human rest bone; its twist about the
    link is the shortest arc, or, for entries with a ``hinge``, the one that puts that robot
    joint axis (Pepper's ElbowRoll) on the human hinge axis (the instructor's elbow), so
    the elbow bends in the instructor's bending plane.
    """
    out: dict[str, Alignment] = {}
    for e in entries:
        d_h, len_h = human.rest_direction(e.human)
        rot = _shortest_arc(e.rest, d_h)
        if e.hinge is not None:
            axis = hinge_axis(human, e.hinge[0], d_h)
            if axis is not None and abs(np.dot(e.hinge[1], e.rest)) < 0.9:
                rot = _two_vector(e.rest, e.hinge[1], d_h, axis)
        out[e.human] = Alignment(rot, e.rest * (e.length - len_h))
    return out


def _held_elbow_yaw(robot: Robot, q: np.ndarray, human: HumanPose, settings: ImitationSettings) -> np.ndarray:
    """``q`` with elbow yaw held near a straight elbow when ``settings.elbow_yaw_hold`` says so."""
    return condition_elbow_yaw(robot, q, bend=elbow_bend(human)) if settings.elbow_yaw_hold else q


def algorithm2_angles(
    robot: Robot, entries: list[Correspondence], human: HumanPose, settings: ImitationSettings = LITERAL
) -> np.ndarray:
    """Undelayed, unclamped robot angles (T, n_joints) from Algorithm 2; undriven joints at rest.

    ``settings.torso_reference`` ``clip``/``auto``: entries measured against ``root_heading`` (the
    trunk) are measured against :func:`torso_reference_frame` instead (the reference acts as
    the parent's rotation alignment). ``settings.elbow_yaw_hold``: :func:`condition_elbow_yaw`.
    The method, style and correspondence of ``settings`` are not read here (``entries`` and
    ``human`` already carry them)."""
    t = human.positions.shape[0]
    q = np.tile(robot.rest_pose, (t, 1))
    align = alignments(entries, human)
    ref = choose_torso_reference(robot, entries, human, settings.torso_reference)
    for e in entries:
        a = align[e.human].rotation
        b = align[e.parent].rotation if e.parent in align else Rotation.identity()
        parent = human.world(e.parent)
        if ref == "clip" and e.parent == ROOT_HEADING:
            parent = torso_reference_frame(human, e.human)
        rel = b.inv() * parent.inv() * human.world(e.human) * a
        if e.invert:
            rel = rel.inv()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # gimbal lock: scipy sets the last angle to 0
            ang = rel.as_euler(e.sequence)
        for k, joint in enumerate(e.joints):
            q[:, robot.index(joint)] = e.signs[k] * ang[:, k]
    return _held_elbow_yaw(robot, q, human, settings)


# -- direction method (docs/pepper_kinematics.md) -----------------------------------------
def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def human_arm_directions(human: HumanPose, side: str) -> tuple[np.ndarray, np.ndarray]:
    """Instructor's upper-arm and forearm unit directions (T, 3) in the thorax frame
    (shoulder = end of the clavicle, elbow = end of the humerus, wrist = end of lwrist)."""
    s = side.lower()
    thorax = human.world("thorax").inv()
    shoulder, elbow, wrist = (human.point(f"{s}{b}") for b in ("clavicle", "humerus", "wrist"))
    return _unit(thorax.apply(elbow - shoulder)), _unit(thorax.apply(wrist - elbow))


def direction_angles(
    robot: Robot, entries: list[Correspondence], human: HumanPose, settings: ImitationSettings = LITERAL
) -> np.ndarray:
    """Undelayed robot angles (T, n_joints): arms from the robot's closed form
    (``robot.kinematics.arm_angles``; Pepper's: docs/pepper_kinematics.md), head and trunk
    from those of docs/skeleton_formats.md; joints the closed forms do not cover (WristYaw)
    from Algorithm 2. Only joints the correspondence drives are set.
    ``settings`` as in :func:`algorithm2_angles`."""
    q = algorithm2_angles(robot, entries, human)
    ref = choose_torso_reference(robot, entries, human, settings.torso_reference)
    driven = {robot.index(j) for e in entries for j in e.joints}
    for side in ("L", "R"):
        cols = robot.arms[side]
        if not driven.intersection(cols):
            continue
        u, f = human_arm_directions(human, side)
        ang = robot.kinematics.arm_angles(u, f, side)
        for k, c in enumerate(cols):
            if c in driven:
                q[:, c] = ang[:, k]
    yaw, pitch = robot.head
    if driven & {yaw, pitch}:
        h = (human.world("thorax").inv() * human.world("head")).apply([1.0, 0.0, 0.0])
        if yaw in driven:
            q[:, yaw] = np.arctan2(h[:, 1], h[:, 0])
        if pitch in driven:
            q[:, pitch] = np.arctan2(-h[:, 2], np.hypot(h[:, 0], h[:, 1]))
    lean, tilt = robot.trunk or (-1, -1)  # no trunk joints (NAO): never driven
    if driven & {lean, tilt}:
        base = torso_reference_frame(human, "thorax") if ref == "clip" else human.world(ROOT_HEADING)
        up = (base.inv() * human.world("thorax")).apply([0.0, 0.0, 1.0])
        if lean in driven:
            q[:, lean] = -np.arctan2(up[:, 0], up[:, 2])
        if tilt in driven:
            q[:, tilt] = np.arcsin(np.clip(up[:, 1], -1, 1))
    return _held_elbow_yaw(robot, q, human, settings)


# -- delay, limits, fidelity ----------------------------------------------------------------
def delay_frames(delay_s: float, fps: float) -> int:
    """``round(delay * fps)``: 0.5, 1 and 2 s are 15, 30 and 60 frames at 30 fps.

    A negative delay is an error; a delay that is not a whole number of frames (off by
    more than 1 % of a frame) is an error too, so what a study reports is what plays.
    """
    if not 0 <= delay_s < np.inf:
        raise InputError(f"the delay must be zero or positive, got {delay_s} s", field="delay")
    if not 0 < fps < np.inf:
        raise InputError(f"frame rate must be positive, got {fps}", field="fps")
    n = int(round(delay_s * fps))
    if abs(delay_s * fps - n) > 0.01:
        raise InputError(
            f"a delay of {delay_s} s is {delay_s * fps:.3f} frames at {fps} fps; "
            "use a whole number of frames",
            field="delay",
        )
    return n


def delay_and_limit(robot: Robot, q: np.ndarray, delay: int, fps: float) -> np.ndarray:
    """Clamp, delay by ``delay`` frames (the rest pose until the buffer fills), rate-limit."""
    q = robot.clamp(q)
    out = np.tile(robot.rest_pose, (q.shape[0], 1))
    if delay < q.shape[0]:
        out[delay:] = q[: q.shape[0] - delay]
    return robot.clamp(robot.rate_limit(out, fps, start=robot.rest_pose))


def imitate(
    robot: Robot,
    motion: Motion,
    settings: ImitationSettings = DEFAULT_IMITATION,
    *,
    delay_s: float = 0.0,
    fps: float | None = None,
    human: HumanPose | None = None,
) -> np.ndarray:
    """``robot``'s joint targets (T, n_joints), delayed, clamped and rate-limited, for ``motion``
    imitated as ``settings`` say (:data:`LITERAL`: Algorithm 2 as the paper states it), the arms
    kept out of the robot's body with ``settings.body_clearance`` (:func:`.body_clearance.clear_of_body`).
    ``human``: the instructor's pose of ``motion`` in ``settings.style``, when already at hand."""
    method, correspondence = settings.method, settings.correspondence
    if method not in IMITATION_METHODS:
        raise InputError(
            f"imitation method must be one of {', '.join(IMITATION_METHODS)}, got {method!r}",
            field="imitation_method",
        )
    fps = motion.fps if fps is None else fps
    d = delay_frames(delay_s, fps)
    path = robot.correspondence if correspondence is None else correspondence
    entries = load_correspondence(robot, path)
    check_skeleton(entries, motion, settings.style, str(path))
    human = human if human is not None else HumanPose.of(motion, settings.style)
    angles = algorithm2_angles if method == "algorithm2" else direction_angles
    q = delay_and_limit(robot, angles(robot, entries, human, settings), d, fps)
    # the rest pose held until the buffer fills stays as it is
    return clear_of_body(robot, q, fps, hold=d) if settings.body_clearance else q


def robot_arm_directions(robot: Robot, angles: np.ndarray) -> dict[str, np.ndarray]:
    """The robot's upper-arm and forearm unit directions (T, 3) in its torso frame (its
    numpy FK); keys ``L_upper_arm``, ``L_forearm``, ``R_upper_arm``, ``R_forearm``."""
    fk = robot.kinematics.fk(angles)
    inv = np.swapaxes(fk.torso_rot, -1, -2)
    out = {}
    for side, (s, e, w) in (
        ("L", (fk.l_shoulder, fk.l_elbow, fk.l_wrist)),
        ("R", (fk.r_shoulder, fk.r_elbow, fk.r_wrist)),
    ):
        out[f"{side}_upper_arm"] = _unit(np.einsum("...ij,...j->...i", inv, e - s))
        out[f"{side}_forearm"] = _unit(np.einsum("...ij,...j->...i", inv, w - e))
    return out


def fidelity(robot: Robot, angles: np.ndarray, human: HumanPose, delay: int = 0) -> dict[str, float]:
    """Mean angle (degrees) between the instructor's and the robot's upper-arm and forearm
    directions, each in its own torso frame; the robot at frame t against the instructor at
    ``t - delay`` (frames before the buffer fills are left out). Keys: ``upper_arm``,
    ``forearm``, ``mean``."""
    t = angles.shape[0]
    if delay >= t:
        return {"upper_arm": float("nan"), "forearm": float("nan"), "mean": float("nan")}
    dirs = robot_arm_directions(robot, angles[delay:])
    errs: dict[str, list[np.ndarray]] = {"upper_arm": [], "forearm": []}
    for side in ("L", "R"):
        if not robot.arms[side]:
            continue
        u, f = human_arm_directions(human, side)
        for key, h in (("upper_arm", u), ("forearm", f)):
            r = dirs[f"{side}_{key}"]
            cos = np.clip(np.sum(h[: t - delay] * r, axis=1), -1, 1)
            errs[key].append(np.degrees(np.arccos(cos)))
    out = {k: float(np.mean(np.concatenate(v))) for k, v in errs.items()}
    out["mean"] = (out["upper_arm"] + out["forearm"]) / 2
    return out
