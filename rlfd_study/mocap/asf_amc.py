"""Acclaim ASF (skeleton) and AMC (motion) reader, the CMU originals.

Forward kinematics follows docs/skeleton_formats.md (ASF/AMC): a bone's rest frame is
``C`` (its ``axis`` angles, composed in the stated Euler order, first letter applied
first), its per-frame motion ``M`` (the AMC dof values in the bone's ``dof`` order, first
dof applied first; missing dofs are 0) and its local rotation, in world-aligned axes,
``L = C M C^-1``. Each bone becomes a node at its *start* carrying ``L``; the next bone's
node sits at ``length * direction`` from it; a leaf bone ``b`` gets the end node
``b_end``. The root's rotation uses the ``:root axis`` order and ``orientation`` as its C;
the AMC root translation is taken as absolute (the ``:root position`` field, 0 in CMU
files, is not added).

Units: lengths are ``value / length_unit * 0.0254`` meters (``:units length 0.45`` ->
x 0.056444), angles degrees or radians (``angle``; an AMC ``:DEGREES``/``:RADIANS``
overrides). AMC files carry no frame rate: CMU captured at 120 fps (``fps=``).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import cast

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import INCH_M, Motion, ReadNotes, Skeleton, to_world_frame
from rlfd_study.mocap.tokens import parse_number, read_clip_text

CMU_FPS = 120.0
_ROT_DOFS = ("rx", "ry", "rz")
_ROOT_CHANNELS = ("TX", "TY", "TZ", "RX", "RY", "RZ")
_ORDER = re.compile(r"^[XYZ]{1,3}$")


@dataclass
class AsfBone:
    name: str
    direction: np.ndarray  # (3,) unit vector, world rest frame
    length: float  # file units
    axis: tuple[float, float, float]
    axis_order: str  # e.g. "XYZ"
    dofs: tuple[str, ...]  # subset of rx ry rz in the file's order
    line: int


@dataclass
class AsfSkeleton:
    """An ASF file as written (file units and angle unit kept)."""

    path: str
    length_unit: float = 1.0
    degrees: bool = True
    root_order: tuple[str, ...] = _ROOT_CHANNELS
    root_axis: str = "XYZ"
    root_orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bones: dict[str, AsfBone] = field(default_factory=dict)
    children: dict[str, list[str]] = field(default_factory=dict)

    @property
    def scale(self) -> float:
        """Meters per file length unit."""
        return INCH_M / self.length_unit


def _tokens(text: str) -> list[tuple[int, list[str]]]:
    out = []
    for i, raw in enumerate(text.splitlines()):
        line = raw.split("#", 1)[0].strip()
        if line:
            out.append((i + 1, line.split()))
    return out


def _nums(toks: list[str], n: int, path: str, line: int, what: str) -> list[float]:
    if len(toks) < n:
        raise InputError(f"expected {n} numbers for {what}, got {len(toks)}", file=path, line=line)
    return [parse_number(t, path, line, what) for t in toks[:n]]


_SECTIONS = ("name", "version", "units", "documentation", "root", "bonedata", "hierarchy", "skin")


class _AsfReader:
    """Line-by-line state of :func:`parse_asf`: the current ``:section``, an open bone
    block (``begin`` ... ``end``) and whether the hierarchy's ``begin`` was seen."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.asf = AsfSkeleton(path=path)
        self.section: str | None = None
        self.bone: dict | None = None
        self.in_hier = False
        self.hier_seen = False

    def error(self, message: str, line: int) -> InputError:
        return InputError(message, file=self.path, line=line)

    def line(self, line: int, toks: list[str]) -> None:
        key = toks[0]
        if key.startswith(":"):
            self.open_section(line, key)
            return
        step = {
            "units": self.units,
            "root": self.root,
            "bonedata": self.bonedata,
            "hierarchy": self.hierarchy,
        }.get(self.section or "")
        if step is not None:
            step(line, toks)

    def open_section(self, line: int, key: str) -> None:
        if self.bone is not None:
            raise self.error(f"bone block opened at line {self.bone['line']} has no 'end' before {key}", line)
        self.section = key[1:].lower()
        self.in_hier = False
        if self.section not in _SECTIONS:
            raise self.error(f"unknown ASF section {key!r}", line)

    def units(self, line: int, toks: list[str]) -> None:
        key = toks[0]
        if key == "length" and len(toks) >= 2:
            self.asf.length_unit = parse_number(toks[1], self.path, line, "the length unit")
            if self.asf.length_unit <= 0:
                raise self.error(f"expected a positive length unit, got {toks[1]}", line)
        elif key == "angle" and len(toks) >= 2:
            unit = toks[1].lower()
            if unit not in ("deg", "rad"):
                raise self.error(f"expected 'angle deg' or 'angle rad', got {toks[1]!r}", line)
            self.asf.degrees = unit == "deg"

    def root(self, line: int, toks: list[str]) -> None:
        key = toks[0]
        if key == "order":
            order = tuple(t.upper() for t in toks[1:])
            if not order or any(t not in _ROOT_CHANNELS for t in order) or len(set(order)) != len(order):
                raise self.error(
                    f"expected root order channels among {' '.join(_ROOT_CHANNELS)}, "
                    f"got {' '.join(toks[1:])!r}",
                    line,
                )
            self.asf.root_order = order
        elif key == "axis":
            axis = toks[1].upper() if len(toks) >= 2 else ""
            if len(toks) < 2 or not _ORDER.match(axis) or len(set(axis)) != len(toks[1]):
                raise self.error(f"expected a root axis order such as XYZ, got {' '.join(toks[1:])!r}", line)
            self.asf.root_axis = toks[1].upper()
        elif key == "orientation":
            self.asf.root_orientation = tuple(_nums(toks[1:], 3, self.path, line, "the root orientation"))  # type: ignore[assignment]

    def bonedata(self, line: int, toks: list[str]) -> None:
        key = toks[0]
        if key == "begin":
            if self.bone is not None:
                raise self.error("expected 'end' before the next 'begin'", line)
            self.bone = {"line": line, "dofs": ()}
        elif key == "end":
            if self.bone is None:
                raise self.error("'end' without 'begin'", line)
            _finish_bone(self.asf, self.bone, self.path, line)
            self.bone = None
        elif self.bone is None:
            raise self.error(f"expected 'begin' to open a bone block, got {key!r}", line)
        else:
            self.bone_field(line, toks)

    def bone_field(self, line: int, toks: list[str]) -> None:
        """One ``name``/``direction``/``length``/``axis``/``dof`` line of an open bone block."""
        key, bone, path = toks[0], self.bone, self.path
        assert bone is not None
        if key == "name":
            if len(toks) < 2:
                raise self.error("expected a bone name after 'name'", line)
            bone["name"] = toks[1]
        elif key == "direction":
            bone["direction"] = _nums(toks[1:], 3, path, line, "the bone direction")
        elif key == "length":
            bone["length"] = _nums(toks[1:], 1, path, line, "the bone length")[0]
        elif key == "axis":
            vals = _nums(toks[1:], 3, path, line, "the bone axis")
            order = toks[4].upper() if len(toks) > 4 else "XYZ"
            if not _ORDER.match(order) or len(set(order)) != len(order):
                raise self.error(f"expected an axis order such as XYZ, got {order!r}", line)
            bone["axis"], bone["axis_order"] = tuple(vals), order
        elif key == "dof":
            dofs = tuple(t.lower() for t in toks[1:])
            if [d for d in dofs if d not in _ROT_DOFS] or len(set(dofs)) != len(dofs):
                raise self.error(
                    f"expected rotational dofs among rx ry rz (each once), got {' '.join(toks[1:])!r}", line
                )
            bone["dofs"] = dofs

    def hierarchy(self, line: int, toks: list[str]) -> None:
        self.hier_seen = True
        key = toks[0]
        if key == "begin":
            self.in_hier = True
        elif key == "end":
            self.in_hier = False
        elif self.in_hier:
            self.hierarchy_line(line, toks)

    def hierarchy_line(self, line: int, toks: list[str]) -> None:
        """``parent child...``: every name a bone of this ASF (the parent may be ``root``)."""
        parent = toks[0]
        if parent != "root" and parent not in self.asf.bones:
            raise self.error(f"hierarchy names {parent!r}, which is not a bone of this ASF", line)
        for child in toks[1:]:
            if child not in self.asf.bones:
                raise self.error(f"hierarchy names {child!r}, which is not a bone of this ASF", line)
            self.asf.children.setdefault(parent, []).append(child)

    def finish(self, last_line: int) -> AsfSkeleton:
        """The skeleton, once every bone is closed and reachable once from ``root``."""
        asf, bone = self.asf, self.bone
        if bone is not None:
            raise self.error(f"bone block opened at line {bone['line']} has no 'end' (truncated?)", last_line)
        if not asf.bones:
            raise self.error("expected a :bonedata section with at least one bone", last_line)
        if not self.hier_seen or "root" not in asf.children:
            raise self.error("expected a :hierarchy section starting at 'root'", last_line)
        _check_reachable(asf, self.path)
        return asf


def _check_reachable(asf: AsfSkeleton, path: str) -> None:
    """Every bone appears once in the hierarchy below ``root``."""
    seen = {"root"}
    stack = ["root"]
    while stack:
        for child in asf.children.get(stack.pop(), []):
            if child in seen:
                raise InputError(
                    f"bone {child!r} appears twice in the hierarchy", file=path, line=asf.bones[child].line
                )
            seen.add(child)
            stack.append(child)
    missing = [b for b in asf.bones if b not in seen]
    if missing:
        raise InputError(
            f"bones not reachable from root in the hierarchy: {', '.join(missing)}",
            file=path,
            line=asf.bones[missing[0]].line,
        )


def parse_asf(text: str, path: str = "<asf>") -> AsfSkeleton:
    """Parse ASF text; problems are :class:`InputError` with file and line."""
    reader = _AsfReader(path)
    last_line = 1
    for line, toks in _tokens(text):
        last_line = line
        reader.line(line, toks)
    return reader.finish(last_line)


def _finish_bone(asf: AsfSkeleton, bone: dict, path: str, line: int) -> None:
    for key in ("name", "direction", "length"):
        if key not in bone:
            raise InputError(f"bone block has no {key!r}", file=path, line=bone["line"])
    name = bone["name"]
    if name in asf.bones or name == "root":
        raise InputError(f"bone name {name!r} used twice", file=path, line=bone["line"])
    d = np.asarray(bone["direction"], dtype=float)
    norm = float(np.linalg.norm(d))
    length = float(bone["length"])
    if length < 0:
        raise InputError(f"expected a non-negative bone length, got {length}", file=path, line=bone["line"])
    direction = d / norm if norm > 1e-12 else np.zeros(3)
    asf.bones[name] = AsfBone(
        name,
        direction,
        length,
        bone.get("axis", (0.0, 0.0, 0.0)),
        bone.get("axis_order", "XYZ"),
        tuple(bone["dofs"]),
        bone["line"],
    )


def read_asf(path: str | Path) -> AsfSkeleton:
    return parse_asf(read_clip_text(path, "ASF"), str(path))


# -- skeleton -----------------------------------------------------------------------------
def _node_tree(asf: AsfSkeleton) -> tuple[list[str], list[int], np.ndarray, dict[str, int], set[int]]:
    """Nodes parents-first: root, a node per bone (at its start), ``<leaf>_end``."""
    names, parents, offsets = ["root"], [-1], [np.zeros(3)]
    points: dict[str, int] = {"root": 0}
    ends: set[int] = set()

    def visit(bone: str, parent_node: int, offset: np.ndarray) -> None:
        node = len(names)
        names.append(bone)
        parents.append(parent_node)
        offsets.append(offset)
        b = asf.bones[bone]
        tip = b.direction * b.length
        kids = asf.children.get(bone, [])
        for k, child in enumerate(kids):
            if k == 0:
                points[bone] = len(names)
            visit(child, node, tip)
        if not kids:
            points[bone] = len(names)
            ends.add(len(names))
            names.append(f"{bone}_end")
            parents.append(node)
            offsets.append(tip)

    for child in asf.children.get("root", []):
        visit(child, 0, np.zeros(3))
    return names, parents, np.asarray(offsets), points, ends


def _rest_rotations(asf: AsfSkeleton, names: list[str]) -> list[Rotation | None]:
    conv = np.radians if asf.degrees else (lambda x: np.asarray(x, dtype=float))
    out: list[Rotation | None] = []
    for n in names:
        if n == "root":
            out.append(
                Rotation.from_euler(asf.root_axis.lower(), conv(asf.root_orientation[: len(asf.root_axis)]))
            )
        elif n in asf.bones:
            b = asf.bones[n]
            out.append(Rotation.from_euler(b.axis_order.lower(), conv(b.axis[: len(b.axis_order)])))
        else:
            out.append(None)
    return out


def to_motion(
    asf: AsfSkeleton,
    root_values: np.ndarray,
    dof_values: dict[str, np.ndarray],
    degrees: bool,
    fps: float,
    source: str,
) -> Motion:
    """Build a :class:`Motion` from raw AMC values (file units, angle unit ``degrees``).

    ``root_values`` (T, len(root_order)); ``dof_values[bone]`` (T, len(dofs)).
    """
    names, parents, offsets, points, ends = _node_tree(asf)
    conv = np.radians if degrees else (lambda x: x)
    root_pos, rot = _local_pose(asf, names, root_values, dof_values, conv)
    off_w, root_w, rot_w = to_world_frame(offsets, root_pos, rot, asf.scale)
    skeleton = Skeleton(
        names=tuple(names),
        parents=np.asarray(parents),
        offsets=off_w,
        points=points,
        canonical_points=dict(points),
        bone_nodes={"root": 0, **{n: j for j, n in enumerate(names) if n in asf.bones}},
        end_sites=frozenset(ends),
    )
    motion = Motion(skeleton, fps, root_w, rot_w, source=source)
    return replace(motion, notes=_asf_notes(asf, motion))


def _root_channels(
    asf: AsfSkeleton, root_values: np.ndarray, conv: Callable[[np.ndarray], np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """The root's translation (T, 3; x, y, z) and its angles in the ``:root`` axis order,
    picked out of the AMC root channels (in ``:root`` order; a missing channel stays 0)."""
    order = list(asf.root_order)
    t = root_values.shape[0]
    root_pos = np.zeros((t, 3))
    for k, ch in enumerate("XYZ"):
        if f"T{ch}" in order:
            root_pos[:, k] = root_values[:, order.index(f"T{ch}")]
    angles = np.zeros((t, len(asf.root_axis)))
    for k, ch in enumerate(asf.root_axis):
        if f"R{ch}" in order:
            angles[:, k] = conv(root_values[:, order.index(f"R{ch}")])
    return root_pos, angles


def _local_pose(
    asf: AsfSkeleton,
    names: list[str],
    root_values: np.ndarray,
    dof_values: dict[str, np.ndarray],
    conv: Callable[[np.ndarray], np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Root translation (T, 3) and every node's local rotation (T, J, 4 quaternions, file
    axes): each AMC rotation taken into the bone's rest frame (``C M C^-1``)."""
    rest = _rest_rotations(asf, names)
    root_pos, angles = _root_channels(asf, root_values, conv)
    rot = np.zeros((root_values.shape[0], len(names), 4))
    rot[..., 3] = 1.0
    c = cast(Rotation, rest[0])  # the root always has its rest rotation
    rot[:, 0] = (c * Rotation.from_euler(asf.root_axis.lower(), angles) * c.inv()).as_quat()
    for j, n in enumerate(names):
        if n not in asf.bones or not asf.bones[n].dofs:
            continue
        b = asf.bones[n]
        seq = "".join(d[1] for d in b.dofs)
        m = Rotation.from_euler(seq, conv(dof_values[n]))
        c = cast(Rotation, rest[j])  # a bone of the ASF (checked above)
        rot[:, j] = (c * m * c.inv()).as_quat()
    return root_pos, rot


def _asf_notes(asf: AsfSkeleton, motion: Motion) -> ReadNotes:
    """How an ASF/AMC clip was read: nothing is guessed (the ASF states unit, axes and rest)."""
    p0 = motion.clip_frames(0, 1).forward_kinematics()[0][0]
    return ReadNotes(
        naming="cmu",
        unit=f"ASF length {asf.length_unit:g}",
        scale_m=asf.scale,
        unit_reason=f"the ASF says ':units length {asf.length_unit:g}' (inches x {asf.length_unit:g})",
        up="y",
        forward="+z",
        axes_reason="Acclaim/CMU convention: y up, the subject faces +z",
        rest="file",
        rest_reason="the ASF rest pose (every AMC value 0)",
        first_frame="kept (AMC files have no rest frame)",
        height_m=float(np.ptp(p0[:, 2])),
    )


def rest_motion(asf: AsfSkeleton, fps: float = CMU_FPS) -> Motion:
    """The ASF rest pose as a one-frame motion (every AMC value 0)."""
    dofs = {n: np.zeros((1, len(b.dofs))) for n, b in asf.bones.items()}
    return to_motion(asf, np.zeros((1, len(asf.root_order))), dofs, asf.degrees, fps, asf.path)


# -- AMC ----------------------------------------------------------------------------------
class _AmcReader:
    """Line-by-line state of :func:`parse_amc`: the frame being read and every bone's
    records (text, with their lines) until they are turned into arrays."""

    def __init__(self, asf: AsfSkeleton, path: str) -> None:
        self.asf, self.path = asf, path
        self.degrees = asf.degrees
        self.expect = {"root": len(asf.root_order)}
        self.expect.update({n: len(b.dofs) for n, b in asf.bones.items() if b.dofs})
        self.store: dict[str, list[list[str]]] = {n: [] for n in self.expect}
        self.store_lines: dict[str, list[int]] = {n: [] for n in self.expect}
        self.frame_no: int | None = None
        self.frame_line = 0
        self.seen: set[str] = set()
        self.n_frames = 0

    def error(self, message: str, line: int) -> InputError:
        return InputError(message, file=self.path, line=line)

    def line(self, line: str, at: int) -> None:
        """One non-blank, non-comment line (``at``: its 1-based number)."""
        if line[0] == ":":
            self.keyword(line, at)
            return
        parts = line.split()
        if len(parts) == 1 and parts[0].isdigit():
            self.frame_number(parts[0], at)
        elif self.frame_no is None:
            raise self.error(f"expected a frame number before the data, got {line[:40]!r}", at)
        else:
            self.record(parts, at)

    def keyword(self, line: str, at: int) -> None:
        """A header line (``:FULLY-SPECIFIED``, ``:DEGREES``, ``:RADIANS``): only before the frames."""
        if self.frame_no is not None:
            raise self.error(f"header keyword {line.split()[0]!r} inside the frame data", at)
        word = line.split()[0].upper()
        if word == ":DEGREES":
            self.degrees = True
        elif word == ":RADIANS":
            self.degrees = False

    def close_frame(self, at: int) -> None:
        """The frame being read has a record for every bone with dofs."""
        needed = len(self.expect)
        if self.frame_no is not None and len(self.seen) != needed:
            missing = [n for n in self.expect if n not in self.seen]
            raise self.error(
                f"frame {self.frame_no} (line {self.frame_line}) lacks {len(missing)} of "
                f"{needed} records, e.g. {', '.join(missing[:4])} (truncated or garbled?)",
                at,
            )

    def frame_number(self, token: str, at: int) -> None:
        self.close_frame(at)
        number = int(token)
        if self.frame_no is not None and number != self.frame_no + 1:
            raise self.error(f"expected frame number {self.frame_no + 1}, got {number}", at)
        self.frame_no, self.frame_line = number, at
        self.seen = set()
        self.n_frames += 1

    def record(self, parts: list[str], at: int) -> None:
        """``<bone> <value>...``: a bone with dofs, once per frame, one value per dof."""
        name = parts[0]
        if name not in self.expect:
            what = "is not a bone of the ASF" if name not in self.asf.bones else "has no dofs in the ASF"
            raise self.error(f"bone {name!r} {what} ({self.asf.path})", at)
        if name in self.seen:
            raise self.error(f"bone {name!r} appears twice in frame {self.frame_no}", at)
        if len(parts) - 1 != self.expect[name]:
            raise self.error(
                f"bone {name!r} has {len(parts) - 1} values; the ASF declares {self.expect[name]} dofs", at
            )
        self.seen.add(name)
        self.store[name].append(parts[1:])
        self.store_lines[name].append(at)

    def arrays(self) -> dict[str, np.ndarray]:
        """Each bone's records as a finite (T, dofs) array."""
        out: dict[str, np.ndarray] = {}
        for name, rows in self.store.items():
            try:
                arr = np.asarray(rows, dtype=float).reshape(self.n_frames, self.expect[name])
            except ValueError:
                self.raise_not_a_number(name)
                raise
            bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
            if bad.size:
                raise self.error(
                    f"expected finite numbers for bone {name!r} (NaN or infinity found)",
                    self.store_lines[name][int(bad[0])],
                )
            out[name] = arr
        return out

    def raise_not_a_number(self, name: str) -> None:
        """The first value of ``name``'s records that is not a number, as an InputError."""
        for r, row in enumerate(self.store[name]):
            for tok in row:
                try:
                    float(tok)
                except ValueError:
                    raise self.error(
                        f"expected a number for bone {name!r}, got {tok!r}", self.store_lines[name][r]
                    ) from None


def parse_amc(
    text: str, asf: AsfSkeleton, path: str = "<amc>"
) -> tuple[np.ndarray, dict[str, np.ndarray], bool]:
    """AMC text -> root values (T, len(root_order)), dof values per bone, degrees flag."""
    reader = _AmcReader(asf, path)
    last = 0
    for i, raw in enumerate(text.splitlines()):
        line = raw.strip()
        if not line or line[0] == "#":
            continue
        last = i + 1
        reader.line(line, last)
    reader.close_frame(last or 1)
    if reader.n_frames == 0:
        raise InputError(
            "expected at least one frame (a frame number followed by bone records)", file=path, line=last or 1
        )
    arrays = reader.arrays()
    root = arrays.pop("root")
    return root, arrays, reader.degrees


def read_amc(path: str | Path, asf: AsfSkeleton | str | Path, *, fps: float = CMU_FPS) -> Motion:
    """Read an AMC with its ASF into a :class:`Motion` (meters, z up, facing +x)."""
    if not isinstance(asf, AsfSkeleton):
        asf = read_asf(asf)
    p = str(path)
    root, dofs, degrees = parse_amc(read_clip_text(path, "AMC"), asf, p)
    return to_motion(asf, root, dofs, degrees, fps, p)
