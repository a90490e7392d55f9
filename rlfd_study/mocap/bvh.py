"""BVH reader: any channel order per joint, position channels on any joint, End Sites.

Semantics (Biovision; HUMAN_SKELETON_NOTES.md section 4): a joint's rotation channels
are degrees composed **in the listed order** (``Zrotation Xrotation Yrotation`` ->
``Rz @ Rx @ Ry``, scipy intrinsic ``from_euler("ZXY", ...)``); position channels
**replace** the joint's OFFSET for that frame (for the root they are its position).
An ``End Site`` becomes the node ``<Joint>_end``.

Units: BVH has none. ``scale`` (meters per file unit, or a unit name from
:data:`UNITS`) is inferred when not given, from the rest-pose height: 0.5-3 -> meters,
10-60 -> CMU ASF units (the cgspeed CMU conversions, x 0.056444), 60-300 -> cm,
300-3000 -> mm; anything else asks for ``scale``. Axes: Y up (``y_up=False`` for Z-up
files). The MotionBuilder-friendly CMU release starts with a T-pose frame:
``drop_tpose=None`` drops it for files with that naming, True/False forces it.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.errors import InputError
from rlfd_study.mocap.tokens import parse_number
from rlfd_study.mocap import names as namelib
from rlfd_study.mocap.motion import CMU_UNIT_M, Y_UP_TO_Z_UP, Motion, Skeleton, to_world_frame

#: Unit names accepted for ``scale`` (meters per file unit).
UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "cmu": CMU_UNIT_M}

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


def parse_bvh(text: str, path: str = "<bvh>") -> BvhData:
    """Parse BVH text; any problem is an :class:`InputError` with the file and line."""
    lines = text.splitlines()
    motion_line = next((i for i, ln in enumerate(lines) if ln.strip().upper() == "MOTION"), None)
    if motion_line is None:
        raise InputError("expected a MOTION section after the HIERARCHY", file=path, line=len(lines) or 1)
    toks = [(m.group(0), i + 1) for i in range(motion_line) for m in _TOKEN.finditer(lines[i])]
    pos = 0

    def take(expect: str | None = None) -> tuple[str, int]:
        nonlocal pos
        if pos >= len(toks):
            want = f"{expect!r}" if expect else "more of the hierarchy"
            raise InputError(f"hierarchy ends early: expected {want} before MOTION", file=path, line=motion_line + 1)
        tok, ln = toks[pos]
        pos += 1
        if expect is not None and tok != expect:
            raise InputError(f"expected {expect!r}, got {tok!r}", file=path, line=ln)
        return tok, ln

    names: list[str] = []
    parents: list[int] = []
    offsets: list[list[float]] = []
    channels: list[list[str]] = []
    end_sites: set[int] = set()

    def read_offset() -> list[float]:
        take("OFFSET")
        return [parse_number(take()[0], path, toks[pos - 1][1], "an OFFSET coordinate") for _ in range(3)]

    def read_node(name: str, parent: int, line: int) -> None:
        if name in names:
            raise InputError(f"joint name {name!r} used twice (expected unique joint names)", file=path, line=line)
        index = len(names)
        names.append(name)
        parents.append(parent)
        take("{")
        offsets.append(read_offset())
        tok, ln = take("CHANNELS")
        count_tok, ln = take()
        try:
            count = int(count_tok)
        except ValueError:
            raise InputError(f"expected a channel count after CHANNELS, got {count_tok!r}", file=path, line=ln) from None
        if not 0 <= count <= 6:
            raise InputError(f"expected 0 to 6 channels, got {count}", file=path, line=ln)
        chans = []
        for _ in range(count):
            ch, ln = take()
            if ch not in _CHANNELS:
                raise InputError(f"expected a channel such as Zrotation or Xposition, got {ch!r}", file=path, line=ln)
            if ch in chans:
                raise InputError(f"channel {ch} listed twice for joint {name!r}", file=path, line=ln)
            chans.append(ch)
        channels.append(chans)
        while True:
            tok, ln = take()
            if tok == "}":
                return
            if tok == "JOINT":
                child, cln = take()
                read_node(child, index, cln)
            elif tok == "End":
                take("Site")
                site = f"{name}_end"
                if site in names:
                    raise InputError(f"joint {name!r} has two End Sites (expected at most one)", file=path, line=ln)
                end_sites.add(len(names))
                names.append(site)
                parents.append(index)
                channels.append([])
                take("{")
                offsets.append(read_offset())
                take("}")
            else:
                raise InputError(f"expected JOINT, End Site or '}}', got {tok!r}", file=path, line=ln)

    take("HIERARCHY")
    take("ROOT")
    root, ln = take()
    read_node(root, -1, ln)
    if pos < len(toks):
        tok, ln = toks[pos]
        raise InputError(f"expected MOTION after the root joint's closing '}}', got {tok!r} (one ROOT per file)", file=path, line=ln)

    def header(offset: int, label: str) -> tuple[str, int]:
        i = motion_line + offset
        if i >= len(lines):
            raise InputError(f"expected a '{label}' line", file=path, line=i + 1)
        head, sep, rest = lines[i].partition(":")
        if not sep or head.strip().lower() != label.lower():
            raise InputError(f"expected '{label}: ...', got {lines[i].strip()!r}", file=path, line=i + 1)
        return rest.strip(), i + 1

    frames_text, ln = header(1, "Frames")
    try:
        n_frames = int(frames_text)
    except ValueError:
        raise InputError(f"expected a whole number of frames, got {frames_text!r}", file=path, line=ln) from None
    if n_frames < 1:
        raise InputError(f"expected at least one frame, got Frames: {n_frames}", file=path, line=ln)
    time_text, ln = header(2, "Frame Time")
    frame_time = parse_number(time_text, path, ln, "the frame time")
    if frame_time <= 0 or not np.isfinite(1.0 / frame_time):  # 1e-320 s would be an infinite rate
        raise InputError(f"expected a positive frame time in seconds, got {time_text}", file=path, line=ln)

    n_ch = sum(len(c) for c in channels)
    first = motion_line + 3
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
                file=path, line=i + 1,
            )
        rows.append(parts)
        row_lines.append(i + 1)
    if len(rows) < n_frames:
        raise InputError(
            f"file ends after {len(rows)} frames; 'Frames: {n_frames}' declares {n_frames} (truncated?)",
            file=path, line=len(lines),
        )
    values = np.empty((n_frames, n_ch))
    for r, parts in enumerate(rows):
        try:
            values[r] = np.asarray(parts, dtype=float)
        except ValueError:
            bad = next(p for p in parts if not _isparse_number(p))
            raise InputError(f"expected numbers in frame {r + 1}, got {bad!r}", file=path, line=row_lines[r]) from None
    bad_rows = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad_rows.size:
        r = int(bad_rows[0])
        raise InputError(f"expected finite numbers in frame {r + 1} (NaN or infinity found)", file=path, line=row_lines[r])
    return BvhData(names, parents, np.asarray(offsets, dtype=float).reshape(-1, 3), channels, end_sites, frame_time, values)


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
    if np.allclose(trans, trans[:1], atol=1e-9):
        return rot, root, trans[0]  # constant: fold into the rest offsets
    return rot, root, trans


def _rest_height(offsets: np.ndarray, parents: list[int], y_up: bool) -> float:
    pos = np.zeros_like(offsets)
    for j, p in enumerate(parents):
        if p >= 0:
            pos[j] = pos[p] + offsets[j]
    up = pos[:, 1 if y_up else 2]
    return float(up.max() - up.min())


def infer_scale(data: BvhData, path: str, y_up: bool = True) -> float:
    """Meters per file unit, from the rest-pose height (see the module docstring)."""
    h = _rest_height(data.offsets, data.parents, y_up)
    for lo, hi, scale in ((0.5, 3.0, 1.0), (10.0, 60.0, CMU_UNIT_M), (60.0, 300.0, 0.01), (300.0, 3000.0, 0.001)):
        if lo <= h < hi:
            return scale
    raise InputError(
        f"cannot tell the length unit from the rest-pose height {h:.4g}; pass scale= (meters per "
        f"file unit, or one of {', '.join(UNITS)})", file=path, line=1,
    )


def resolve_scale(scale: float | str | None, data: BvhData, path: str, y_up: bool = True) -> float:
    if scale is None:
        return infer_scale(data, path, y_up)
    if isinstance(scale, str):
        if scale not in UNITS:
            raise InputError(f"unknown unit {scale!r}; expected a number or one of {', '.join(UNITS)}", field="scale")
        return UNITS[scale]
    if not np.isfinite(scale) or scale <= 0:
        raise InputError(f"scale must be a positive number of meters per file unit, got {scale}", field="scale")
    return float(scale)


def bvh_name_maps(names: list[str], parents: list[int], end_sites: set[int]) -> tuple[dict[str, int], dict[str, int]]:
    """``canonical_points`` and ``bone_nodes`` of a BVH tree (see motion.py).

    A joint's position is the end point of the bone its parent carries, so its canonical
    point name is the parent's CMU bone (the root: ``root``); an End Site is the end of
    its own joint's bone. The first node to claim a name keeps it.
    """
    joints = [n for j, n in enumerate(names) if j not in end_sites]
    alias = namelib.aliases(joints)
    bone_nodes = {alias[n]: j for j, n in enumerate(names) if j not in end_sites and n in alias}
    canonical: dict[str, int] = {"root": 0}
    for j in range(1, len(names)):
        bone = alias.get(names[parents[j]])
        if bone is not None and bone not in canonical:
            canonical[bone] = j
    bone_nodes.setdefault("root", 0)
    return canonical, bone_nodes


def bvh_to_motion(
    data: BvhData,
    path: str = "<bvh>",
    *,
    scale: float | str | None = None,
    y_up: bool = True,
    drop_tpose: bool | None = None,
) -> Motion:
    """Convert parsed BVH to a :class:`Motion` in meters, z up, root at the origin facing +x."""
    joints = [n for j, n in enumerate(data.names) if j not in data.end_sites]
    if drop_tpose is None:
        drop_tpose = namelib.convention(joints) == "motionbuilder"
    values = data.values
    if drop_tpose:
        if values.shape[0] < 2:
            raise InputError("cannot drop the T-pose frame of a one-frame file", file=path, line=1)
        data = replace(data, values=values[1:])
    s = resolve_scale(scale, data, path, y_up)
    rot, root, trans = _local_transforms(data, path)
    offsets = data.offsets if trans is None or trans.ndim == 3 else trans
    off_w, root_w, rot_w = to_world_frame(offsets, root, rot, s, y_up=y_up)
    trans_w = None
    if trans is not None and trans.ndim == 3:
        axes = Y_UP_TO_Z_UP if y_up else np.eye(3)
        trans_w = trans @ axes.T * s
    canonical, bone_nodes = bvh_name_maps(data.names, data.parents, data.end_sites)
    skeleton = Skeleton(
        names=tuple(data.names),
        parents=np.asarray(data.parents),
        offsets=off_w,
        points={n: j for j, n in enumerate(data.names)},
        canonical_points=canonical,
        bone_nodes=bone_nodes,
        end_sites=frozenset(data.end_sites),
    )
    return Motion(skeleton, frame_rate(data.frame_time), root_w, rot_w, source=path, translations=trans_w)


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
            out.extend([f"{tab}End Site", f"{tab}{{", f"{tab}\tOFFSET " + " ".join(num(v) for v in data.offsets[j]), f"{tab}}}"])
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
    y_up: bool = True,
    drop_tpose: bool | None = None,
) -> Motion:
    """Read a BVH file into a :class:`Motion` (see the module docstring for units/T-pose)."""
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise InputError("BVH file not found", file=p) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the BVH file as UTF-8 text: {exc}", file=p) from None
    return bvh_to_motion(parse_bvh(text, p), p, scale=scale, y_up=y_up, drop_tpose=drop_tpose)
