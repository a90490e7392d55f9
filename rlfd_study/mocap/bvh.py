"""BVH reader: any channel order per joint, position channels on any joint, End Sites.

Semantics (Biovision; docs/skeleton_formats.md, BVH): a joint's rotation channels
are degrees composed **in the listed order** (``Zrotation Xrotation Yrotation`` ->
``Rz @ Rx @ Ry``, scipy intrinsic ``from_euler("ZXY", ...)``); position channels
**replace** the joint's OFFSET for that frame (for the root they are its position).
An ``End Site`` becomes the node ``<Joint>_end``. Joint names may contain spaces (3ds Max
Biped: ``Bip01 L Thigh``); any line ending (LF, CRLF, CR, mixed) and tabs are fine.

BVH files do not say their unit, up axis, rest pose or naming; the reader decides each by
one rule and records it in ``Motion.notes`` (``rlfd-study mocap info`` prints it):

* **Naming**: :mod:`rlfd_study.mocap.names` (CMU, cgspeed 3dsMax/MotionBuilder/Daz,
  HumanIK/LaFAN1, Mixamo with any ``mixamorig*:`` prefix, Biped/Truebones,
  Bandai-Namco, Blender, MakeHuman, Unreal); the file's own names are kept as they are.
* **Up axis** (y or z; ``up=`` overrides): the axis along which the head is above the
  pelvis and the feet below it, in the rest pose (all rotations zero) when that is a
  standing figure, else in the first frame (head above the pelvis). Without a recognised
  head and feet: the axis of the larger rest-pose extent (said so). **Forward**: the axis
  the standing rest pose faces (left hip to right hip, crossed with up), snapped to a file
  axis; it becomes +x.
* **Rest pose**: the all-zero pose when it is a standing figure (every CMU-style file,
  Mixamo, Blender); otherwise (exporters that put OFFSETs along each bone's own axis,
  e.g. LaFAN1, 3ds Max Biped) the frames are re-expressed so the first frame is the rest
  pose (:func:`~rlfd_study.mocap.motion.rebase_rest`), and the figure is turned to face
  +x from its hips. Joint positions are the file's either way.
* **Root**: the pelvis (never a floor node). When the only joints that translate over time
  are the pelvis and nodes above it (a static floor/reference node whose ``Hips`` carries
  the path, MotionBuilder and Bandai-Namco layouts) those nodes are dropped and the pelvis
  becomes the root (:func:`reroot_at_pelvis`); every other joint keeps its position.
* **Unit** (``scale=`` overrides: meters per file unit or a name in :data:`UNITS`): the
  stature measured three ways, in this order: the head-to-ankle length along the bones
  (needs a recognised naming; pose-independent), the standing height over the first
  frames, the rest-pose height. The first that is an adult's 1.2-2.1 m in exactly one of
  m, dm, CMU units (x 0.056444), inch, cm, mm decides (the ranges do not overlap). When
  none is and the naming gives the head-to-ankle length (a figure of no standard size: a
  Mixamo character 3.9 m tall in cm, a cgspeed Daz-friendly file 2.47 m tall in cm), the
  unit that brings that length nearest the adult range (by ratio) is taken and the figure
  is scaled to :data:`STATURE_M`, said so in ``notes.rescaled``; without a recognised head
  and ankles: an error naming ``--scale``.
* **First frame**: dropped only when it really is a rest pose (standing rest pose, every
  joint within 30 degrees of it) far from the motion that follows (the jump to frame 2 is
  at least 10 degrees at some joint and 4 times the largest frame-to-frame change over the
  next 30 frames): the cgspeed MotionBuilder-friendly T-pose. ``drop_tpose=True/False``
  forces it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.errors import InputError
from rlfd_study.mocap import names as namelib
from rlfd_study.mocap.motion import (
    CMU_UNIT_M,
    INCH_M,
    Motion,
    ReadNotes,
    Skeleton,
    StatureRescale,
    face_plus_x,
    heading_yaw,
    rebase_rest,
    to_world_frame,
)
from rlfd_study.mocap.tokens import parse_number, read_clip_text

#: Unit names accepted for ``scale`` (meters per file unit).
UNITS: dict[str, float] = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "in": INCH_M, "cmu": CMU_UNIT_M}
_UNIT_ALIASES = {
    "meter": "m",
    "metre": "m",
    "decimeter": "dm",
    "decimetre": "dm",
    "centimeter": "cm",
    "centimetre": "cm",
    "millimeter": "mm",
    "millimetre": "mm",
    "inch": "in",
    "inches": "in",
}
#: Adult stature (m) every unit decision aims at; the unit ranges it implies do not overlap.
ADULT_M = (1.2, 2.1)
#: Stature (m, head-to-ankle along the bones) a figure that no unit makes an adult is scaled
#: to: an adult's typical size, so staging, the camera and Pepper's gaze see a person.
STATURE_M = 1.70
_TPOSE_NEAR_DEG, _TPOSE_JUMP_DEG, _TPOSE_RATIO = 30.0, 10.0, 4.0

_CHANNELS = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"}
_TOKEN = re.compile(r"[{}]|[^\s{}]+")


@dataclass(frozen=True)
class BvhData:
    """A BVH file as written: tree, channels and raw values (file units, degrees)."""

    names: list[str]
    parents: list[int]
    offsets: np.ndarray  # (J, 3)
    channels: list[list[str]]  # per node ([] for end sites)
    end_sites: set[int]
    frame_time: float
    values: np.ndarray  # (T, n_channels)


class _Hierarchy:
    """The HIERARCHY section as a token stream (``(token, line)``), read into the node
    lists of :class:`BvhData` by recursive descent."""

    def __init__(self, toks: list[tuple[str, int]], path: str, motion_line: int) -> None:
        self.toks, self.path, self.motion_line = toks, path, motion_line
        self.pos = 0
        self.names: list[str] = []
        self.parents: list[int] = []
        self.offsets: list[list[float]] = []
        self.channels: list[list[str]] = []
        self.end_sites: set[int] = set()

    def error(self, message: str, line: int) -> InputError:
        return InputError(message, file=self.path, line=line)

    def take(self, expect: str | None = None) -> tuple[str, int]:
        if self.pos >= len(self.toks):
            want = f"{expect!r}" if expect else "more of the hierarchy"
            raise self.error(f"hierarchy ends early: expected {want} before MOTION", self.motion_line + 1)
        tok, ln = self.toks[self.pos]
        self.pos += 1
        if expect is not None and tok != expect:
            raise self.error(f"expected {expect!r}, got {tok!r}", ln)
        return tok, ln

    def take_name(self) -> tuple[str, int]:
        """A joint name: the rest of its line (names may contain spaces)."""
        name, ln = self.take()
        toks = self.toks
        while self.pos < len(toks) and toks[self.pos][1] == ln and toks[self.pos][0] not in "{}":
            name += " " + toks[self.pos][0]
            self.pos += 1
        return name, ln

    def read(self) -> None:
        """``HIERARCHY ROOT <name> { ... }`` and nothing after it."""
        self.take("HIERARCHY")
        self.take("ROOT")
        root, ln = self.take_name()
        self.read_node(root, -1, ln)
        if self.pos < len(self.toks):
            tok, ln = self.toks[self.pos]
            raise self.error(
                f"expected MOTION after the root joint's closing '}}', got {tok!r} (one ROOT per file)", ln
            )

    def read_offset(self) -> list[float]:
        self.take("OFFSET")
        out = []
        for _ in range(3):
            tok, ln = self.take()
            out.append(parse_number(tok, self.path, ln, "an OFFSET coordinate"))
        return out

    def read_channels(self, name: str) -> list[str]:
        """``CHANNELS <count> <name>...``: 0 to 6 distinct channel names."""
        self.take("CHANNELS")
        count_tok, ln = self.take()
        try:
            count = int(count_tok)
        except ValueError:
            raise self.error(f"expected a channel count after CHANNELS, got {count_tok!r}", ln) from None
        if not 0 <= count <= 6:
            raise self.error(f"expected 0 to 6 channels, got {count}", ln)
        chans: list[str] = []
        for _ in range(count):
            ch, ln = self.take()
            if ch not in _CHANNELS:
                raise self.error(f"expected a channel such as Zrotation or Xposition, got {ch!r}", ln)
            if ch in chans:
                raise self.error(f"channel {ch} listed twice for joint {name!r}", ln)
            chans.append(ch)
        return chans

    def read_node(self, name: str, parent: int, line: int) -> None:
        """A joint's block: ``{ OFFSET CHANNELS (JOINT | End Site)* }``."""
        if name in self.names:
            raise self.error(f"joint name {name!r} used twice (expected unique joint names)", line)
        index = len(self.names)
        self.names.append(name)
        self.parents.append(parent)
        self.take("{")
        self.offsets.append(self.read_offset())
        self.channels.append(self.read_channels(name))
        while True:
            tok, ln = self.take()
            if tok == "}":
                return
            if tok == "JOINT":
                child, cln = self.take_name()
                self.read_node(child, index, cln)
            elif tok == "End":
                self.read_end_site(name, index, ln)
            else:
                raise self.error(f"expected JOINT, End Site or '}}', got {tok!r}", ln)

    def read_end_site(self, name: str, index: int, line: int) -> None:
        """``End Site { OFFSET }``: the node ``<joint>_end``, at most one per joint."""
        self.take("Site")
        site = f"{name}_end"
        if site in self.names:
            raise self.error(f"joint {name!r} has two End Sites (expected at most one)", line)
        self.end_sites.add(len(self.names))
        self.names.append(site)
        self.parents.append(index)
        self.channels.append([])
        self.take("{")
        self.offsets.append(self.read_offset())
        self.take("}")


def _header_line(lines: list[str], i: int, label: str, path: str) -> tuple[str, int]:
    """The value of line ``i`` (0-based), which must read ``<label>: <value>``, and its 1-based line."""
    if i >= len(lines):
        raise InputError(f"expected a '{label}' line", file=path, line=i + 1)
    head, sep, rest = lines[i].partition(":")
    if not sep or head.strip().lower() != label.lower():
        raise InputError(f"expected '{label}: ...', got {lines[i].strip()!r}", file=path, line=i + 1)
    return rest.strip(), i + 1


def _motion_header(lines: list[str], motion_line: int, path: str) -> tuple[int, float]:
    """``Frames: <n>`` and ``Frame Time: <seconds>`` on the two lines after MOTION."""
    frames_text, ln = _header_line(lines, motion_line + 1, "Frames", path)
    try:
        n_frames = int(frames_text)
    except ValueError:
        raise InputError(
            f"expected a whole number of frames, got {frames_text!r}", file=path, line=ln
        ) from None
    if n_frames < 1:
        raise InputError(f"expected at least one frame, got Frames: {n_frames}", file=path, line=ln)
    time_text, ln = _header_line(lines, motion_line + 2, "Frame Time", path)
    frame_time = parse_number(time_text, path, ln, "the frame time")
    if frame_time <= 0 or not np.isfinite(1.0 / frame_time):  # 1e-320 s would be an infinite rate
        raise InputError(f"expected a positive frame time in seconds, got {time_text}", file=path, line=ln)
    return n_frames, frame_time


def _frame_rows(
    lines: list[str], first: int, n_frames: int, n_ch: int, path: str
) -> tuple[list[list[str]], list[int]]:
    """The data lines from ``first`` (0-based) on, split: exactly ``n_frames`` of ``n_ch``
    values each (blank lines skipped), with their 1-based line numbers."""
    rows: list[list[str]] = []
    row_lines: list[int] = []
    for i in range(first, len(lines)):
        parts = lines[i].split()
        if not parts:
            continue
        if len(rows) == n_frames:
            raise InputError(f"more data lines than 'Frames: {n_frames}' declares", file=path, line=i + 1)
        if len(parts) != n_ch:
            raise InputError(
                f"frame {len(rows) + 1} has {len(parts)} values; the hierarchy declares {n_ch} channels",
                file=path,
                line=i + 1,
            )
        rows.append(parts)
        row_lines.append(i + 1)
    if len(rows) < n_frames:
        raise InputError(
            f"file ends after {len(rows)} frames; 'Frames: {n_frames}' declares {n_frames} (truncated?)",
            file=path,
            line=len(lines),
        )
    return rows, row_lines


def _frame_values(rows: list[list[str]], row_lines: list[int], path: str) -> np.ndarray:
    """The rows as a finite (T, channels) array; the first bad value named with its line."""
    values = np.empty((len(rows), len(rows[0])))
    for r, parts in enumerate(rows):
        try:
            values[r] = np.asarray(parts, dtype=float)
        except ValueError:
            bad = next(p for p in parts if not _isparse_number(p))
            raise InputError(
                f"expected numbers in frame {r + 1}, got {bad!r}", file=path, line=row_lines[r]
            ) from None
    bad_rows = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad_rows.size:
        r = int(bad_rows[0])
        raise InputError(
            f"expected finite numbers in frame {r + 1} (NaN or infinity found)", file=path, line=row_lines[r]
        )
    return values


def parse_bvh(text: str, path: str = "<bvh>") -> BvhData:
    """Parse BVH text; any problem is an :class:`InputError` with the file and line."""
    lines = text.splitlines()
    motion_line = next((i for i, ln in enumerate(lines) if ln.strip().upper() == "MOTION"), None)
    if motion_line is None:
        raise InputError("expected a MOTION section after the HIERARCHY", file=path, line=len(lines) or 1)
    tree = _Hierarchy(
        [(m.group(0), i + 1) for i in range(motion_line) for m in _TOKEN.finditer(lines[i])],
        path,
        motion_line,
    )
    tree.read()
    n_frames, frame_time = _motion_header(lines, motion_line, path)
    n_ch = sum(len(c) for c in tree.channels)
    rows, row_lines = _frame_rows(lines, motion_line + 3, n_frames, n_ch, path)
    values = _frame_values(rows, row_lines, path)
    offsets = np.asarray(tree.offsets, dtype=float).reshape(-1, 3)
    return BvhData(tree.names, tree.parents, offsets, tree.channels, tree.end_sites, frame_time, values)


def _isparse_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _local_transforms(data: BvhData, path: str) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Per-frame local rotations (T, J, 4), root positions (T, 3) and translations."""
    t = data.values.shape[0]
    n = len(data.names)
    rot = np.zeros((t, n, 4))
    rot[..., 3] = 1.0
    trans = np.broadcast_to(data.offsets, (t, n, 3)).copy()
    moved = False
    col = 0
    for j, chans in enumerate(data.channels):
        cols = {ch: col + k for k, ch in enumerate(chans)}
        col += len(chans)
        rchans = [ch for ch in chans if ch.endswith("rotation")]
        if rchans:
            seq = "".join(ch[0] for ch in rchans)
            angles = data.values[:, [cols[ch] for ch in rchans]]
            rot[:, j] = Rotation.from_euler(seq, angles, degrees=True).as_quat()
        for axis, ch in enumerate(("Xposition", "Yposition", "Zposition")):
            if ch in cols:
                trans[:, j, axis] = data.values[:, cols[ch]]
                moved = moved or j > 0
    root = trans[:, 0].copy()
    if not moved:
        return rot, root, None
    # the root's own motion is root_positions; float noise of a writer (1e-6 of the skeleton's size) is not motion
    tol = 1e-6 * max(float(np.abs(trans[0, 1:]).max(initial=0.0)), 1e-3)
    if np.allclose(trans[:, 1:], trans[:1, 1:], rtol=0.0, atol=tol):
        folded = trans[0].copy()
        folded[0] = data.offsets[0]
        return rot, root, folded  # constant (e.g. LaFAN1's 6 channels on every joint): fold into the offsets
    return rot, root, trans


@dataclass(frozen=True)
class _Figure:
    """What the decisions read off a file: naming and first-frames geometry (file units, axes)."""

    names: namelib.NameMap
    rest: np.ndarray  # (J, 3) positions in the all-zero pose
    posed: np.ndarray  # (K, J, 3) positions over the first K frames
    offsets: np.ndarray  # (J, 3) offsets of the first frame (position channels applied)


def _fk(
    parents: list[int], offsets: np.ndarray, rot: np.ndarray, root: np.ndarray, trans: np.ndarray | None
) -> np.ndarray:
    sk = Skeleton(
        names=tuple(str(j) for j in range(len(parents))),
        parents=np.asarray(parents),
        offsets=offsets,
        points={},
    )
    return Motion(sk, 1.0, root, rot, translations=trans).forward_kinematics()[0]


def _figure(data: BvhData, rot: np.ndarray, root: np.ndarray, trans: np.ndarray | None) -> _Figure:
    k = min(data.values.shape[0], 10)
    tr = None if trans is None or trans.ndim == 2 else trans[:k]
    offsets = data.offsets if trans is None else (trans if trans.ndim == 2 else trans[0])
    nm = namelib.map_names(data.names, data.parents, data.end_sites, offsets)
    n = len(data.names)
    ident = np.zeros((1, n, 4))
    ident[..., 3] = 1.0
    rest = _fk(data.parents, offsets, ident, np.zeros((1, 3)), None)[0]
    posed = _fk(data.parents, offsets, rot[:k], root[:k], tr)
    return _Figure(nm, rest, posed, offsets)


def _landmarks(fig: _Figure) -> tuple[int | None, int | None, list[int]]:
    """Pelvis, head top and feet (ankles, toe ends) nodes, where the naming knows them."""
    nm = fig.names
    pelvis = nm.bone_nodes.get("root") if nm.scheme != "unknown" else None
    head = nm.canonical_points.get("head") if "head" in nm.bone_nodes else None
    feet = [nm.canonical_points[b] for b in ("ltibia", "rtibia", "ltoes", "rtoes") if b in nm.bone_nodes]
    return pelvis, head, sorted(set(feet))


def _path_length(parents: list[int], offsets: np.ndarray, a: int, b: int) -> float:
    """Length along the bones between nodes ``a`` and ``b``."""

    def up(j: int) -> list[int]:
        out = []
        while j >= 0:
            out.append(j)
            j = parents[j]
        return out

    pa, pb = up(a), up(b)
    common = next(j for j in pa if j in set(pb))
    seg = [j for j in pa[: pa.index(common)]] + [j for j in pb[: pb.index(common)]]
    return float(sum(np.linalg.norm(offsets[j]) for j in seg))


def _stature_chain(data: BvhData, fig: _Figure) -> float | None:
    nm = fig.names
    head = nm.canonical_points.get("head") if "head" in nm.bone_nodes else None
    ankles = [nm.canonical_points[b] for b in ("ltibia", "rtibia") if b in nm.bone_nodes]
    if head is None or not ankles:
        return None
    return float(np.mean([_path_length(data.parents, fig.offsets, head, a) for a in ankles]))


_AXES = {"y": 1, "z": 2}


@dataclass(frozen=True)
class _Body:
    """What the up axis is decided by: the pelvis, head top and feet nodes and the figure's
    size (stature, file units) that heights are measured in."""

    pelvis: int
    head: int
    feet: list[int]
    size: float


def _standing(p: np.ndarray, axis: int, body: _Body, need_feet: bool) -> float:
    """How far the head is above the pelvis along ``axis`` (fraction of the size), 0 when
    the figure does not stand along it."""
    h = (p[body.head, axis] - p[body.pelvis, axis]) / body.size
    f = (min(p[j, axis] for j in body.feet) - p[body.pelvis, axis]) / body.size if body.feet else -1.0
    return h if h > 0.2 and (f < -0.2 or not need_feet) else 0.0


def _largest_extent(p: np.ndarray, cand: list[str]) -> str:
    """The candidate axis along which the positions ``p`` spread furthest."""
    ext = {a: float(np.ptp(p[:, _AXES[a]])) for a in cand}
    return max(ext, key=ext.__getitem__)


def _named_up(fig: _Figure, body: _Body, cand: list[str]) -> tuple[str, str, bool]:
    """Up axis, why, and whether the rest pose stands: the rest pose if it stands (feet
    below), else the first frame's head above the pelvis, else the larger extent (a guess)."""
    score = {a: _standing(fig.rest, _AXES[a], body, True) for a in cand}
    best = max(score, key=score.__getitem__)
    if score[best] > 0:
        how = f"rest pose stands along {best}: head {score[best]:.2f} x stature above the pelvis, feet below"
        return best, how, True
    score = {a: _standing(fig.posed[0], _AXES[a], body, False) for a in cand}
    best = max(score, key=score.__getitem__)
    if score[best] > 0:
        return best, f"first frame: head {score[best]:.2f} x stature above the pelvis along {best}", False
    axis = _largest_extent(fig.posed[0], cand)
    how = f"GUESSED: the head is above the pelvis along neither axis; took {axis}, the larger first-frame extent"
    return axis, how, False


def _forward(fig: _Figure, axis: str, rest_standing: bool) -> tuple[np.ndarray, str]:
    """The file's forward axis and why: the way a standing rest pose faces (hips x up),
    else the usual default for that up axis."""
    u = np.eye(3)[_AXES[axis]]
    left = _left_vector(fig.rest, fig.names) if rest_standing else None
    if left is not None:
        f = np.cross(left, u)
        f -= u * (f @ u)
        if np.linalg.norm(f) > 1e-9:
            k = int(np.argmax(np.abs(f)))
            return np.eye(3)[k] * np.sign(f[k]), "the rest pose faces it (left-right hips x up)"
    fwd = np.array([0.0, 0.0, 1.0]) if axis == "y" else np.array([0.0, -1.0, 0.0])
    return fwd, "GUESSED: the default for this up axis (no hips recognised)"


def decide_axes(data: BvhData, fig: _Figure, up: str | None, path: str) -> tuple[np.ndarray, dict]:
    """World-from-file rotation and how it was decided (module docstring: Up axis)."""
    if up is not None and up not in _AXES:
        raise InputError(f"expected up axis y or z, got {up!r}", field="--up")
    pelvis, head, feet = _landmarks(fig)
    chain = _stature_chain(data, fig)
    named = pelvis is not None and head is not None
    size = chain if chain and chain > 0 else float(np.ptp(fig.rest, axis=0).max() or 1.0)
    cand = [up] if up else ["y", "z"]
    if pelvis is not None and head is not None:  # named
        axis, how, rest_standing = _named_up(fig, _Body(pelvis, head, feet, size), cand)
    else:
        axis, rest_standing = _largest_extent(fig.rest, cand), False
        how = f"GUESSED (no head/pelvis recognised): {axis}, the larger rest-pose extent"
    if up:
        how = f"--up {up} given" + (f"; {how}" if how else "")
    u = np.eye(3)[_AXES[axis]]
    fwd, fwd_how = _forward(fig, axis, rest_standing)
    axes = np.stack([fwd, np.cross(u, fwd), u])
    name = ("+" if fwd.sum() > 0 else "-") + "xyz"[int(np.argmax(np.abs(fwd)))]
    if named and not rest_standing:
        name, fwd_how = "hips", "the first frame's hips (left-right x up) are turned to face +x"
    info = {
        "up": axis,
        "forward": name,
        "axes_reason": f"up {axis}: {how}; forward {name}: {fwd_how}",
        "rest_standing": rest_standing,
        "named": named,
    }
    return axes, info


def _left_vector(p: np.ndarray, nm: namelib.NameMap) -> np.ndarray | None:
    """Subject's right-to-left vector from the hips (else the shoulders)."""
    for pair in (("lfemur", "rfemur"), ("lhumerus", "rhumerus"), ("lclavicle", "rclavicle")):
        if all(b in nm.bone_nodes for b in pair):
            v = p[nm.bone_nodes[pair[0]]] - p[nm.bone_nodes[pair[1]]]
            if np.linalg.norm(v) > 1e-9:
                return v
    return None


class UnitChoice(NamedTuple):
    """Meters per file unit, the unit's name, why, and the stature rescale (None when the
    unit alone makes the figure an adult, or ``--scale`` was given)."""

    scale_m: float
    unit: str
    reason: str
    rescaled: StatureRescale | None = None


def nearest_adult_unit(stature: float) -> str:
    """The unit in which ``stature`` (file units) comes nearest an adult's :data:`ADULT_M`,
    by ratio (a figure 3.9 m tall in cm is nearer than 0.39 m in mm)."""
    lo, hi = ADULT_M

    def off(unit: str) -> float:
        m = stature * UNITS[unit]
        return abs(float(np.log(m / min(max(m, lo), hi))))

    return min(UNITS, key=off)


def rescale_to_stature(what: str, stature: float) -> UnitChoice:
    """The nearest unit and the factor that brings ``stature`` (file units) to
    :data:`STATURE_M` (module docstring: Unit)."""
    unit = nearest_adult_unit(stature)
    measured_m = stature * UNITS[unit]
    factor = STATURE_M / measured_m
    lo, hi = ADULT_M
    reason = (
        f"RESCALED: {what} {stature:.4g} file units is an adult's {lo}-{hi} m in no unit of "
        f"{', '.join(UNITS)}; {unit} comes nearest ({measured_m:.2f} m), so the figure is scaled by "
        f"{factor:.4g} to {STATURE_M:.2f} m (--scale, or a skill's `scale:`, overrides)"
    )
    fit = StatureRescale(unit, what, stature, measured_m, STATURE_M, factor, reason)
    return UnitChoice(UNITS[unit] * factor, unit, reason, fit)


def decide_scale(
    scale: float | str | None, data: BvhData, fig: _Figure, up_axis: int, rest_standing: bool, path: str
) -> UnitChoice:
    """Meters per file unit, its name, why and any stature rescale (module docstring: Unit)."""
    if scale is not None:
        s = resolve_scale(scale, data, path)
        name = next((k for k, v in UNITS.items() if v == s), f"{s:g} m per unit")
        return UnitChoice(s, name, f"--scale {scale} given")
    measures = []
    chain = _stature_chain(data, fig)
    if chain:
        measures.append(("head-to-ankle length along the bones", chain))
    posed = float(np.max(np.ptp(fig.posed[..., up_axis], axis=1)))
    measures.append(("standing height over the first frames", posed))
    if rest_standing:
        measures.append(("rest-pose height", float(np.ptp(fig.rest[:, up_axis]))))
    lo, hi = ADULT_M
    for what, value in measures:
        fits = [u for u, s in UNITS.items() if lo <= value * s <= hi]
        if len(fits) == 1:
            u = fits[0]
            return UnitChoice(UNITS[u], u, f"{what} {value:.4g} file units = {value * UNITS[u]:.2f} m in {u}")
    if chain:  # a recognised figure of no standard size: the nearest unit, scaled to STATURE_M
        return rescale_to_stature(*measures[0])
    seen = "; ".join(f"{w} {v:.4g}" for w, v in measures)
    raise InputError(
        f"cannot tell the length unit: {seen} (file units); none is an adult's {lo}-{hi} m in "
        f"{', '.join(UNITS)}; pass --scale (in a study YAML: the skill's `scale:`), meters per file unit "
        f"or one of {', '.join(UNITS)}",
        file=path,
        line=1,
    )


def infer_scale(data: BvhData, path: str, up: str | None = None) -> float:
    """Meters per file unit (see the module docstring)."""
    rot, root, trans = _local_transforms(data, path)
    fig = _figure(data, rot, root, trans)
    _, info = decide_axes(data, fig, up, path)
    return decide_scale(None, data, fig, _AXES[info["up"]], info["rest_standing"], path).scale_m


def resolve_scale(scale: float | str | None, data: BvhData, path: str, up: str | None = None) -> float:
    if scale is None:
        return infer_scale(data, path, up)
    if isinstance(scale, str):
        key = _UNIT_ALIASES.get(scale.strip().lower(), scale.strip().lower())
        if key not in UNITS:
            raise InputError(
                f"unknown unit {scale!r}; expected a number of meters per file unit or one of "
                f"{', '.join(UNITS)}",
                field="--scale",
            )
        return UNITS[key]
    if not np.isfinite(scale) or scale <= 0:
        raise InputError(
            f"scale must be a positive number of meters per file unit, got {scale}", field="--scale"
        )
    return float(scale)


def _angles_deg(q: np.ndarray) -> np.ndarray:
    """Rotation angle (degrees) of quaternions (..., 4)."""
    w = np.clip(np.abs(q[..., 3]) / np.linalg.norm(q, axis=-1), 0.0, 1.0)
    return np.degrees(2.0 * np.arccos(w))


def decide_first_frame(
    rot: np.ndarray, nm: namelib.NameMap, rest_standing: bool, channels: list[list[str]]
) -> tuple[bool, str]:
    """Whether frame 1 is a rest pose far from the motion that follows (module docstring)."""
    t = rot.shape[0]
    if t < 3:
        return False, f"kept (only {t} frames: too few to tell a rest frame from motion)"
    if not rest_standing:
        return False, "kept (the file has no standing rest pose to compare with)"
    pelvis = nm.bone_nodes.get("root", 0)
    js = [
        j for j, ch in enumerate(channels) if j not in (0, pelvis) and any(c.endswith("rotation") for c in ch)
    ]
    if not js:
        return False, "kept (no joint rotations)"
    q = rot[:32, js]  # frame 1, frame 2 and the 30 frames after them
    t = q.shape[0]
    near = float(_angles_deg(q[0]).max())
    rel = Rotation.from_quat(q[:-1].reshape(-1, 4)).inv() * Rotation.from_quat(q[1:].reshape(-1, 4))
    step = np.degrees(rel.magnitude()).reshape(t - 1, len(js)).max(axis=1)
    jump, later = float(step[0]), float(step[1:31].max())
    far = jump >= _TPOSE_JUMP_DEG and jump >= _TPOSE_RATIO * later
    if near <= _TPOSE_NEAR_DEG and far:
        return True, (
            f"dropped: a rest pose (every joint within {near:.0f} deg of it), {jump:.0f} deg from "
            f"frame 2 (frame-to-frame changes after it: at most {later:.1f} deg)"
        )
    return False, (
        f"kept (not a rest pose far from the motion: frame 1 is up to {near:.0f} deg from the rest "
        f"pose at a joint and {jump:.1f} deg from frame 2; later frame-to-frame changes up to {later:.1f} deg)"
    )


class _FileArrays(NamedTuple):
    """A clip's local rotations (T, J, 4), root path (T, 3) and position-channel
    translations (None, (J, 3) when constant, else (T, J, 3)) in file units and axes."""

    rot: np.ndarray
    root: np.ndarray
    trans: np.ndarray | None


class _WorldArrays(NamedTuple):
    """A clip's node offsets, root path, local rotations and per-frame translations (or
    None) in meters, z up."""

    offsets: np.ndarray
    root: np.ndarray
    rot: np.ndarray
    trans: np.ndarray | None


def _first_frame_choice(
    drop_tpose: bool | None, rot: np.ndarray, nm: namelib.NameMap, rest_standing: bool, data: BvhData
) -> tuple[bool, str]:
    """``drop_tpose`` when given, else :func:`decide_first_frame`; with the reason."""
    if drop_tpose is None:
        return decide_first_frame(rot, nm, rest_standing, data.channels)
    return drop_tpose, "dropped (asked for)" if drop_tpose else "kept (asked for)"


def _in_world(
    data: BvhData, local: _FileArrays, axes: np.ndarray, scale: float, drop: bool, path: str
) -> _WorldArrays:
    """The file's transforms (without frame 1 when ``drop``) in meters, z up, facing +x."""
    rot, root, trans = local
    if drop:
        if data.values.shape[0] < 2:
            raise InputError("cannot drop the first frame of a one-frame file", file=path, line=1)
        rot, root = rot[1:], root[1:]
        if trans is not None and trans.ndim == 3:
            trans = trans[1:]
    offsets = data.offsets if trans is None or trans.ndim == 3 else trans
    off_w, root_w, rot_w = to_world_frame(offsets, root, rot, scale, axes=axes)
    trans_w = None if trans is None or trans.ndim == 2 else trans @ axes.T * scale
    return _WorldArrays(off_w, root_w, rot_w, trans_w)


def _rest_at_first_frame(data: BvhData, nm: namelib.NameMap, w: _WorldArrays) -> tuple[_WorldArrays, str]:
    """Frames re-expressed so frame 1 is the rest pose (:func:`rebase_rest`), turned to
    face +x from the hips when they are known; with the reason for ``notes``."""
    reason = (
        "the all-zero pose is no standing figure (OFFSETs along each bone's own axis?): "
        "frames re-expressed so frame 1 is the rest pose"
    )
    sk0 = Skeleton(tuple(data.names), np.asarray(data.parents), w.offsets, {})

    def first_frame(root: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tr = None if w.trans is None else w.trans[:1]
        return Motion(sk0, 1.0, root[:1], rot[:1], translations=tr).forward_kinematics()

    root_w, rot_w = w.root, w.rot
    left = _left_vector(first_frame(root_w, rot_w)[0][0], nm)
    if left is not None:
        f = np.cross(left, [0.0, 0.0, 1.0])
        if np.hypot(f[0], f[1]) > 1e-9:
            root_w, rot_w = face_plus_x(root_w, rot_w, float(np.arctan2(f[1], f[0])))
            reason += "; turned to face +x from the hips"
    quats = first_frame(root_w, rot_w)[1]
    off_w, rot_w, trans_w = rebase_rest(np.asarray(data.parents), w.offsets, rot_w, quats[0], w.trans)
    return _WorldArrays(off_w, root_w, rot_w, trans_w), reason


def _naming_detail(nm: namelib.NameMap) -> str:
    detail = f"prefix {nm.prefix!r} stripped for matching" if nm.prefix else ""
    if nm.shared:
        shared = [f"{b} shares the joint of {o}" for b, o in nm.shared.items()]
        detail = "; ".join(filter(None, [detail] + shared))
    return detail


def bvh_to_motion(
    data: BvhData,
    path: str = "<bvh>",
    *,
    scale: float | str | None = None,
    up: str | None = None,
    drop_tpose: bool | None = None,
) -> Motion:
    """Convert parsed BVH to a :class:`Motion` in meters, z up, root at the origin facing
    +x (every decision by the rules of the module docstring, recorded in ``notes``)."""
    local = _FileArrays(*_local_transforms(data, path))
    fig = _figure(data, *local)
    nm = fig.names
    axes, ax = decide_axes(data, fig, up, path)
    s, unit, unit_reason, rescaled = decide_scale(
        scale, data, fig, _AXES[ax["up"]], ax["rest_standing"], path
    )
    drop, first = _first_frame_choice(drop_tpose, local.rot, nm, ax["rest_standing"], data)
    w = _in_world(data, local, axes, s, drop, path)
    rest, rest_reason = "file", "the all-zero pose is a standing figure: its frames are the rest frames"
    if not ax["rest_standing"]:
        rest = "first frame"
        w, rest_reason = _rest_at_first_frame(data, nm, w)
    skeleton = Skeleton(
        names=tuple(data.names),
        parents=np.asarray(data.parents),
        offsets=w.offsets,
        points={n: j for j, n in enumerate(data.names)},
        canonical_points=dict(nm.canonical_points),
        bone_nodes=dict(nm.bone_nodes),
        end_sites=frozenset(data.end_sites),
    )
    motion = Motion(skeleton, frame_rate(data.frame_time), w.root, w.rot, source=path, translations=w.trans)
    motion, dropped = reroot_at_pelvis(motion)
    if dropped:
        rest_reason += (
            f"; {', '.join(dropped)} (above the pelvis) dropped: it moved the pelvis by translation, "
            "so the pelvis is the root"
        )
    p0 = motion.clip_frames(0, 1).forward_kinematics()[0][0]
    notes = ReadNotes(
        naming=nm.label,
        naming_detail=_naming_detail(nm),
        unmapped=tuple(b for b in nm.unmapped),
        unit=unit,
        scale_m=s,
        unit_reason=unit_reason,
        up=ax["up"],
        forward=ax["forward"],
        axes_reason=ax["axes_reason"],
        rest=rest,
        rest_reason=rest_reason,
        first_frame=first,
        height_m=float(np.ptp(p0[:, 2])),
        rescaled=rescaled,
    )
    return replace(motion, notes=notes)


def reroot_at_pelvis(motion: Motion) -> tuple[Motion, list[str]]:
    """Make the pelvis the root when the only joints that translate over time are the
    pelvis and the nodes above it (a floor or reference node whose child ``Hips`` carries
    the body's path, as MotionBuilder and Bandai-Namco write it): the nodes above the
    pelvis are dropped (named in the result), every joint below keeps its world position,
    and the clip has rotational joints only (what the instructor needs). Otherwise the
    motion is returned as is."""
    sk = motion.skeleton
    pelvis = sk.bone_nodes.get("root", 0)
    tr = motion.translations
    if tr is None or pelvis == 0:
        return motion, []
    parents = np.asarray(sk.parents)
    chain = set()
    j = pelvis
    while j > 0:
        chain.add(j)
        j = int(parents[j])
    keep = [pelvis] + [k for k in range(pelvis + 1, sk.n_nodes) if _descends(parents, k, pelvis)]
    others = set(range(1, sk.n_nodes)) - set(keep) - chain
    size = max(float(np.abs(sk.offsets).max(initial=0.0)), 1e-3)
    moving = {k for k in range(1, sk.n_nodes) if np.abs(tr[:, k] - tr[:1, k]).max() > 1e-6 * size}
    if others or not moving or not moving <= chain:
        return motion, []
    pos, quats = motion.forward_kinematics()
    index = {old: new for new, old in enumerate(keep)}
    offsets = tr[0, keep].copy()  # the kept joints' translations are constant: their offsets
    offsets[0] = 0.0
    rot = motion.rotations[:, keep].copy()
    rot[:, 0] = quats[:, pelvis]
    root, rot = face_plus_x(pos[:, pelvis], rot, heading_yaw(rot[0, 0]))  # the pelvis's heading now
    skeleton = Skeleton(
        names=tuple(sk.names[k] for k in keep),
        parents=np.asarray([-1] + [index[int(parents[k])] for k in keep[1:]]),
        offsets=offsets,
        points={n: index[j] for n, j in sk.points.items() if j in index},
        canonical_points={n: index[j] for n, j in sk.canonical_points.items() if j in index},
        bone_nodes={n: index[j] for n, j in sk.bone_nodes.items() if j in index},
        end_sites=frozenset(index[j] for j in sk.end_sites if j in index),
    )
    out = replace(motion, skeleton=skeleton, root_positions=root, rotations=rot, translations=None)
    return out, [sk.names[0]] + [sk.names[k] for k in sorted(chain - {pelvis})]


def _descends(parents: np.ndarray, node: int, top: int) -> bool:
    while node > top:
        node = int(parents[node])
    return node == top


def frame_rate(frame_time: float) -> float:
    """Frames per second of a Frame Time; rounded when the file's digits stand for a whole
    rate (``.0083333`` -> 120, not 120.0005)."""
    fps = 1.0 / frame_time
    whole = round(fps)
    return float(whole) if whole > 0 and abs(fps - whole) < 1e-4 * fps else fps


def format_bvh(data: BvhData, digits: int = 4) -> str:
    """BVH text of ``data`` (tabs, LF line endings, fixed-point numbers)."""
    out = ["HIERARCHY"]
    kids: dict[int, list[int]] = {}
    for j, p in enumerate(data.parents):
        kids.setdefault(p, []).append(j)

    def num(v: float) -> str:
        text = f"{v:.{digits}f}"
        return "0." + "0" * digits if text.strip("-0.") == "" else text

    def node(j: int, depth: int) -> None:
        tab = "\t" * depth
        if j in data.end_sites:
            out.extend(
                [
                    f"{tab}End Site",
                    f"{tab}{{",
                    f"{tab}\tOFFSET " + " ".join(num(v) for v in data.offsets[j]),
                    f"{tab}}}",
                ]
            )
            return
        out.append(f"{tab}{'ROOT' if data.parents[j] < 0 else 'JOINT'} {data.names[j]}")
        out.append(f"{tab}{{")
        out.append(f"{tab}\tOFFSET " + " ".join(num(v) for v in data.offsets[j]))
        out.append(f"{tab}\tCHANNELS {len(data.channels[j])} " + " ".join(data.channels[j]))
        for k in kids.get(j, []):
            node(k, depth + 1)
        out.append(f"{tab}}}")

    node(0, 0)
    out.extend(["MOTION", f"Frames: {data.values.shape[0]}", f"Frame Time: {data.frame_time:.7f}"])
    out.extend(" ".join(num(v) for v in row) for row in data.values)
    return "\n".join(out) + "\n"


def read_bvh(
    path: str | Path,
    *,
    scale: float | str | None = None,
    up: str | None = None,
    drop_tpose: bool | None = None,
) -> Motion:
    """Read a BVH file into a :class:`Motion` (see the module docstring for units/T-pose)."""
    p = str(path)
    text = read_clip_text(path, "BVH", "UTF-8 text")
    return bvh_to_motion(parse_bvh(text, p), p, scale=scale, up=up, drop_tpose=drop_tpose)
