"""The motion model every reader produces: a skeleton plus per-frame local rotations.

This is the paper's *transformation form* (Section 3.1): each node has a rest offset
(translation) in its parent's frame and a per-frame rotation relative to its parent;
forward kinematics gives the *position form* (world xyz of every joint).

Conventions (for every source format, after the reader has converted):

* Units: meters and radians. Rotations are quaternions in scipy's ``(x, y, z, w)`` order.
* World frame: right-handed, **z up**; on the first frame the instructor's root stands
  at the origin (x = y = 0, its height kept) facing **+x** (towards the robot; a body
  lying down has its head towards +x, see :func:`heading_yaw`).
* Tree: nodes are listed parents-first. A node's world position is
  ``p_j = p_parent + G_parent @ offset_j`` and its world rotation ``G_j = G_parent @ R_j``
  (the BVH convention; an ASF bone becomes a node at its *start* carrying the bone's
  rotation ``C M C^-1``, and a leaf bone gets an end-site node ``<bone>_end``).
* Point names (position form), two views that never mix: ``skeleton.points`` uses the
  file's own names exactly as written (ASF: the bone whose *end point* it is, plus
  ``root``; BVH: the joint); ``skeleton.canonical_points`` names points by CMU ASF bones,
  whatever the file (:mod:`rlfd_study.mocap.names`), so configs name joints one way. A
  canonical name never shadows a file joint of the same name: the file view
  (``positions(view="file")``, the CSV of ``mocap positions``) only reads ``points``. A
  config name is looked up canonically first, then among the file's names.
* BVH position channels on non-root joints that vary over time are kept in
  ``Motion.translations`` (per-frame local offsets); otherwise it is None.
* Rotation names: ``skeleton.bone_nodes`` maps a CMU ASF bone name to the node carrying
  that bone's rotation (what imitation reads).
* Rest frames: with every local rotation identity, every node frame is aligned with the
  world (x forward, y left, z up) and the figure faces +x. A reader whose file does not
  give such a rest pose re-expresses the frames with :func:`rebase_rest` (positions are
  unchanged). ``Motion.notes`` says how the reader decided unit, axes, rest pose, first
  frame and naming (``rlfd-study mocap info`` prints it).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from rlfd_study.errors import InputError, unknown_name

#: CMU's Y-up (x = subject's left, z = forward) to our z-up (x forward, y left):
#: x' = z, y' = x, z' = y  (docs/skeleton_formats.md, CMU axes).
Y_UP_TO_Z_UP = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

#: One inch in meters (ASF lengths are inches divided by ``:units length``).
INCH_M = 0.0254
#: CMU length unit (ASF ``length 0.45``: inches x 0.45) to meters.
CMU_UNIT_M = (1.0 / 0.45) * 2.54 / 100.0


@dataclass(frozen=True)
class StatureRescale:
    """A figure that no length unit makes an adult, scaled to a stated stature: what the
    reader took and why (BVH: :data:`rlfd_study.mocap.bvh.STATURE_M`)."""

    unit: str  # the unit that brings the stature nearest an adult's
    measure: str  # how the stature was measured, e.g. "head-to-ankle length along the bones"
    measured: float  # the stature in file units
    measured_m: float  # the stature in meters in that unit
    stature_m: float  # the stature the figure is scaled to
    scale: float  # the factor applied on top of the unit: stature_m / measured_m
    reason: str  # the sentence ``mocap info``, ``positions`` and a study print


@dataclass(frozen=True)
class ReadNotes:
    """How a reader decided what the file does not say (shown by ``mocap info``)."""

    naming: str = ""  # exporter family (names.NameMap.label)
    naming_detail: str = ""  # e.g. the namespace prefix stripped
    unmapped: tuple[str, ...] = ()  # CMU bones with no joint of their own
    unit: str = ""  # m, dm, cm, mm, in, cmu or "meters per unit" given
    scale_m: float = 1.0  # meters per file unit
    unit_reason: str = ""
    up: str = ""  # file up axis: "y" or "z"
    forward: str = ""  # file axis the figure faces, e.g. "+z"
    axes_reason: str = ""
    rest: str = ""  # "file" (the all-zero pose) or "first frame"
    rest_reason: str = ""
    first_frame: str = "kept"  # "kept" or "dropped: <why>"
    height_m: float = float("nan")  # first-frame height (highest minus lowest point)
    #: set only when no unit made the figure an adult and it was scaled to a stated stature
    rescaled: StatureRescale | None = None

    def as_dict(self) -> dict:
        """The ``reading`` object of ``mocap info --json`` (``rescaled`` only when set)."""
        from dataclasses import asdict

        d = asdict(self)
        d["unmapped"] = list(self.unmapped)
        d["height_m"] = round(self.height_m, 4) if np.isfinite(self.height_m) else None
        if self.rescaled is None:
            del d["rescaled"]
        return d


@dataclass(frozen=True)
class Skeleton:
    """Joint tree with rest offsets (meters, world axes at rest: z up, x forward)."""

    names: tuple[str, ...]
    parents: np.ndarray  # (J,) int, -1 for the root (index 0)
    offsets: np.ndarray  # (J, 3) rest offset from the parent node
    points: dict[str, int]  # position-form point name (file naming) -> node
    canonical_points: dict[str, int] = field(default_factory=dict)  # CMU bone-end name -> node
    bone_nodes: dict[str, int] = field(default_factory=dict)  # CMU bone -> node carrying its rotation
    end_sites: frozenset[int] = frozenset()

    def __post_init__(self) -> None:
        parents = np.asarray(self.parents)
        if parents[0] != -1 or np.any(parents[1:] >= np.arange(1, len(parents))):
            raise ValueError("skeleton nodes must be listed parents-first with the root at 0")

    @property
    def n_nodes(self) -> int:
        return len(self.names)

    def children(self, node: int) -> list[int]:
        return [int(j) for j in np.flatnonzero(self.parents == node)]

    def point_index(self, name: str, view: str = "any") -> int:
        """Node of a point. ``view="any"`` (configs): a CMU bone name first, then the
        file's name; ``"file"``: the file's names only; ``"canonical"``: CMU names only."""
        tables = {
            "any": (self.canonical_points, self.points),
            "file": (self.points,),
            "canonical": (self.canonical_points,),
        }[view]
        for table in tables:
            if name in table:
                return table[name]
        known = sorted(set().union(*tables))
        raise unknown_name("joint", name, known, where="known joints", field="joint")

    def collisions(self) -> list[str]:
        """File joint names that are also CMU names of a *different* point (the file
        view keeps the file's joint; configs, which name CMU bones, get the CMU point)."""
        return [
            n for n, j in self.points.items() if n in self.canonical_points and self.canonical_points[n] != j
        ]

    def bone_lengths(self) -> dict[str, float]:
        """Rest length of the segment ending at each named point (file naming)."""
        return {n: float(np.linalg.norm(self.offsets[j])) for n, j in self.points.items()}


@dataclass(frozen=True)
class Motion:
    """A clip: skeleton, frame rate, root trajectory and local rotations per frame."""

    skeleton: Skeleton
    fps: float
    root_positions: np.ndarray  # (T, 3) meters
    rotations: np.ndarray  # (T, J, 4) local quaternions, scipy (x, y, z, w)
    source: str = ""
    #: (T, J, 3) per-frame local offsets replacing ``skeleton.offsets`` (BVH position
    #: channels on non-root joints), or None when every offset is the rest offset.
    translations: np.ndarray | None = None
    notes: ReadNotes | None = None

    def __post_init__(self) -> None:
        t = self.root_positions.shape[0]
        if self.rotations.shape != (t, self.skeleton.n_nodes, 4):
            raise ValueError(f"rotations shape {self.rotations.shape} != ({t}, {self.skeleton.n_nodes}, 4)")
        if self.translations is not None and self.translations.shape != (t, self.skeleton.n_nodes, 3):
            raise ValueError(
                f"translations shape {self.translations.shape} != ({t}, {self.skeleton.n_nodes}, 3)"
            )
        if t == 0:
            raise InputError("the motion has no frames", file=self.source or None)

    def _frames(self, idx: np.ndarray | slice) -> Motion:
        tr = None if self.translations is None else self.translations[idx]
        return replace(
            self, root_positions=self.root_positions[idx], rotations=self.rotations[idx], translations=tr
        )

    @property
    def rescale_note(self) -> str | None:
        """What a command prints on stderr when the reader scaled the figure to a stated
        stature (:class:`StatureRescale`), else None: such a clip is never read silently."""
        rescaled = self.notes.rescaled if self.notes is not None else None
        return None if rescaled is None else f"note: {self.source}: {rescaled.reason}"

    # -- time ---------------------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        return int(self.root_positions.shape[0])

    @property
    def duration(self) -> float:
        """Seconds covered: one frame period per frame."""
        return self.n_frames / self.fps

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_frames) / self.fps

    def resample(self, fps: float) -> Motion:
        """Resample to ``fps`` (any rate): slerp for rotations, linear for the root.

        The duration is kept: the output has ``round(duration * fps)`` frames at times
        ``k / fps``; times past the last source frame hold the last pose.
        """
        if fps <= 0:
            raise InputError(f"frame rate must be positive, got {fps}", field="fps")
        if abs(fps - self.fps) < 1e-9:
            return self
        n_out = max(1, int(round(self.duration * fps)))
        t_out = np.minimum(np.arange(n_out) / fps, self.times[-1])
        t_src = self.times
        if self.n_frames == 1:
            return replace(self._frames(np.zeros(n_out, dtype=int)), fps=float(fps))

        def lerp(a: np.ndarray) -> np.ndarray:
            flat = a.reshape(len(t_src), -1)
            out = np.stack([np.interp(t_out, t_src, flat[:, k]) for k in range(flat.shape[1])], axis=1)
            return out.reshape((n_out,) + a.shape[1:])

        rot = np.empty((n_out, self.skeleton.n_nodes, 4))
        for j in range(self.skeleton.n_nodes):
            rot[:, j] = Slerp(t_src, Rotation.from_quat(self.rotations[:, j]))(t_out).as_quat()
        tr = None if self.translations is None else lerp(self.translations)
        return replace(
            self, fps=float(fps), root_positions=lerp(self.root_positions), rotations=rot, translations=tr
        )

    def clip_frames(self, start: int, stop: int) -> Motion:
        """Frames ``start`` (inclusive) to ``stop`` (exclusive)."""
        if not (0 <= start < stop <= self.n_frames):
            raise InputError(
                f"empty or out-of-range frame range [{start}, {stop}) for a clip of {self.n_frames} frames",
                file=self.source or None,
                field="frames",
            )
        return self._frames(slice(start, stop))

    def frame_at(self, seconds: float) -> int:
        """Index of the first frame whose time is at or after ``seconds`` (may be past the end)."""
        return int(np.ceil(seconds * self.fps - 1e-9))

    def clip_seconds(self, start: float | None = None, end: float | None = None) -> Motion:
        """The frames whose times lie in ``[start, end)`` seconds (see :meth:`frame_at`)."""
        a = 0 if start is None else self.frame_at(start)
        b = self.n_frames if end is None else self.frame_at(end)
        if start is not None and end is not None and end <= start:
            raise InputError(f"empty time range: end {end} s is not after start {start} s", field="end")
        return self.clip_frames(max(a, 0), min(b, self.n_frames))

    def repeat(self, times: int) -> Motion:
        """The clip played ``times`` times in a row; each repetition keeps the root path
        continuous by shifting it horizontally to where the previous one ended."""
        if times < 1:
            raise InputError(f"repeat count must be at least 1, got {times}", field="repeat")
        step = self.root_positions[-1] - self.root_positions[0]
        step[2] = 0.0
        shifts = np.repeat(np.arange(times)[:, None] * step, self.n_frames, axis=0)
        out = self._frames(np.tile(np.arange(self.n_frames), times))
        return replace(out, root_positions=out.root_positions + shifts)

    # -- kinematics -----------------------------------------------------------------------
    def forward_kinematics(self) -> tuple[np.ndarray, np.ndarray]:
        """World positions (T, J, 3) and world rotations (T, J, 4) of every node.

        Nodes at the same depth of the tree are done together (a handful of array steps per
        level instead of one scipy Rotation round trip per node): the products are those of
        scipy's composition and ``apply``, written out for (T, k) quaternion batches."""
        sk = self.skeleton
        t = self.n_frames
        n = sk.n_nodes
        parents = np.asarray(sk.parents)
        local = np.asarray(self.rotations, dtype=float)
        local = local / np.linalg.norm(local, axis=-1, keepdims=True)  # as Rotation.from_quat
        depth = np.zeros(n, dtype=int)
        for j in range(n):  # parents come before their children
            depth[j] = 0 if parents[j] < 0 else depth[parents[j]] + 1
        pos = np.empty((t, n, 3))
        quats = np.empty((t, n, 4))
        roots = np.flatnonzero(parents < 0)
        pos[:, roots] = self.root_positions[:, None, :]
        quats[:, roots] = local[:, roots]
        for level in range(1, int(depth.max(initial=0)) + 1):
            js = np.flatnonzero(depth == level)
            ps = parents[js]
            g = quats[:, ps]  # (T, k, 4) parents' world rotations, scalar last
            off = sk.offsets[js][None] if self.translations is None else self.translations[:, js]
            gv, gw = g[..., :3], g[..., 3:]
            c = 2.0 * np.cross(gv, np.broadcast_to(off, gv.shape))
            pos[:, js] = pos[:, ps] + off + gw * c + np.cross(gv, c)  # parent's rotation applied
            q = local[:, js]
            qv, qw = q[..., :3], q[..., 3:]
            quats[:, js, :3] = gw * qv + qw * gv + np.cross(gv, qv)  # Hamilton product g q
            quats[:, js, 3] = (gw * qw)[..., 0] - np.einsum("tki,tki->tk", gv, qv)
        return pos, quats

    def positions(self, names: list[str] | None = None, view: str = "any") -> tuple[list[str], np.ndarray]:
        """The position form: point names and their world positions (T, P, 3), meters.

        ``names`` are looked up in ``view`` (:meth:`Skeleton.point_index`: ``any`` = CMU
        bone name first, then file name); default: every point of ``skeleton.points`` in
        file naming and node order (the file view).
        """
        sk = self.skeleton
        if names is None:
            names = sorted(sk.points, key=lambda n: sk.points[n])
            view = "file"
        idx = [sk.point_index(n, view) for n in names]
        pos, _ = self.forward_kinematics()
        return list(names), pos[:, idx]

    def local_rotation(self, bone: str) -> Rotation:
        """Per-frame local rotation (T,) of the node carrying CMU bone ``bone``."""
        if bone not in self.skeleton.bone_nodes:
            known = ", ".join(sorted(self.skeleton.bone_nodes))
            raise InputError(f"unknown bone {bone!r}; known bones: {known}", field="bone")
        return Rotation.from_quat(self.rotations[:, self.skeleton.bone_nodes[bone]])


def heading_yaw(root_quat: np.ndarray) -> float:
    """Yaw (about z) of the way a root orientation faces, for the first-frame convention.

    The root's forward axis (+x at rest) projected on the floor; when the body lies down
    (forward axis within 60 degrees of vertical, e.g. the CMU 126 swimmers on a bench),
    the root's up axis (towards the head) is used instead, so the head points to +x.
    """
    r = Rotation.from_quat(root_quat)
    fwd = r.apply([1.0, 0.0, 0.0])
    if np.hypot(fwd[0], fwd[1]) < 0.5:
        fwd = r.apply([0.0, 0.0, 1.0])
    return float(np.arctan2(fwd[1], fwd[0])) if np.hypot(fwd[0], fwd[1]) > 1e-6 else 0.0


def to_world_frame(
    offsets: np.ndarray,
    root_positions: np.ndarray,
    rotations: np.ndarray,
    scale: float,
    y_up: bool = True,
    axes: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Convert a reader's raw arrays (file units, file axes) to meters, z up, and the
    first-frame convention (root at the horizontal origin facing +x, see
    :func:`heading_yaw`).

    ``rotations`` (T, J, 4) are local quaternions in file axes; they are conjugated by the
    axis change, and the root's rotation is premultiplied by the heading correction.
    ``axes`` (world = axes @ file; a rotation matrix) overrides ``y_up``.
    """
    if axes is None:
        axes = Y_UP_TO_Z_UP if y_up else np.eye(3)
    change = Rotation.from_matrix(axes)
    off = offsets @ axes.T * scale
    root = root_positions @ axes.T * scale
    t, j, _ = rotations.shape
    flat = Rotation.from_quat(rotations.reshape(-1, 4))
    rot = (change * flat * change.inv()).as_quat().reshape(t, j, 4)
    yaw = heading_yaw(rot[0, 0])
    heading = Rotation.from_euler("z", -yaw)
    rot[:, 0] = (heading * Rotation.from_quat(rot[:, 0])).as_quat()
    root = heading.apply(root)
    root[:, :2] -= root[0, :2]
    return off, root, rot


def face_plus_x(
    root_positions: np.ndarray, rotations: np.ndarray, yaw: float
) -> tuple[np.ndarray, np.ndarray]:
    """Turn a clip by ``-yaw`` about z (root rotation and path) and put the first-frame
    root at the horizontal origin again."""
    heading = Rotation.from_euler("z", -yaw)
    rot = rotations.copy()
    rot[:, 0] = (heading * Rotation.from_quat(rot[:, 0])).as_quat()
    root = heading.apply(root_positions)
    root[:, :2] -= root[0, :2]
    return root, rot


def rebase_rest(
    parents: np.ndarray,
    offsets: np.ndarray,
    rotations: np.ndarray,
    world_ref: np.ndarray,
    translations: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Re-express every node frame so it is world-aligned in a reference pose.

    ``world_ref`` (J, 4) are the nodes' world rotations in that pose (``C_j``). New local
    rotations ``C_parent R_j C_j^-1`` and offsets ``C_parent o_j``: world positions are
    unchanged, and the reference pose becomes the all-identity rest pose.
    """
    t, n, _ = rotations.shape
    c = Rotation.from_quat(world_ref)
    par = np.asarray(parents)
    c_par = Rotation.from_quat(
        np.where(par[:, None] >= 0, world_ref[np.maximum(par, 0)], [0.0, 0.0, 0.0, 1.0])
    )
    new_off = c_par.apply(offsets)
    new_rot = np.empty_like(rotations)
    for j in range(n):
        r = Rotation.from_quat(rotations[:, j])
        new_rot[:, j] = (c_par[j] * r * c[j].inv()).as_quat()
    new_tr = None
    if translations is not None:
        new_tr = np.stack([c_par[j].apply(translations[:, j]) for j in range(n)], axis=1)
    return new_off, new_rot, new_tr
