"""Seamless loops and in-place staging of a clip (pure numpy/scipy on :class:`Motion`).

A repeated clip must not snap at its seams, and an instructor who demonstrates *to the
robot* must stay in front of it, facing it. Three steps, each a pure function:

* :func:`close_loop` takes out a clip's own drift: the root's heading (yaw about z) and
  horizontal position are ramped linearly over the clip so that its loop frame (where the
  next repeat starts) stands where frame 0 stands. A repeat then continues from where the
  previous one ended without any jump of the root (the brief's "remove the accumulated
  drift per repeat").
* :func:`loop_motion` plays a clip ``times`` times (or to ``n_frames``), optionally cutting
  it at the frames where the pose and velocity of its end best match those of its start
  (:func:`loop_points`), re-anchors each repeat (heading and position) to where the previous
  one ended, and cross-fades ``blend`` frames at each seam (root by lerp/slerp, joints by
  slerp, smoothstep weights). The blend window is widened until no point of the body moves
  more in one frame at a seam than the clip's own 99th-percentile per-frame motion
  (:func:`seam_jump`), so a seam is never faster than the performer.
* :func:`stage_in_place` keeps a skill performed in place within ``radius_m`` of the start
  and its heading within ``max_heading_deg`` of +x (facing the robot): the slow part of the
  root's path and heading (smoothed over ``smooth_s``) is softly compressed into that area,
  the quick part (a punch's twist, a sway) is kept.

Heading follows :func:`rlfd_study.mocap.motion.heading_yaw` (a body lying down is headed
by where its head points), unwrapped over time.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation

from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion, heading_yaw

#: default seam cross-fade (seconds) and how far into each end the loop points may move
BLEND_S = 0.5
SEARCH_S = 0.5
#: default in-place area and heading tolerance (facing the robot, +x)
RADIUS_M = 0.5
MAX_HEADING_DEG = 30.0
SMOOTH_S = 1.0


@dataclass(frozen=True)
class LoopStyle:
    """How :func:`loop_motion` joins the repeats: the seam cross-fade and how far the loop
    points may move (seconds); ``in_place``: every repeat is brought back within
    ``radius_m`` of the start, heading within ``max_heading_deg`` of +x (else it travels on)."""

    blend_s: float = BLEND_S
    search_s: float = SEARCH_S
    in_place: bool = True
    radius_m: float = RADIUS_M
    max_heading_deg: float = MAX_HEADING_DEG


@dataclass(frozen=True)
class Loop:
    """A looped motion and where its seams are.

    ``seams``: output frame index of each seam's centre; ``blend``: frames cross-faded at
    each seam; ``cut``: the source frames ``[first, stop)`` each repeat plays;
    ``seam_ratio``: :func:`seam_jump` of the result (<= 1 means no seam frame is faster
    than the clip's 99th percentile); ``notes``: what was guessed or could not be met."""

    motion: Motion
    seams: tuple[int, ...]
    blend: int
    cut: tuple[int, int]
    seam_ratio: float
    notes: tuple[str, ...] = ()


# -- root heading and rigid turns about z ------------------------------------------------


def root_heading(motion: Motion) -> np.ndarray:
    """Unwrapped heading yaw (T,) radians of the root, frame by frame."""
    return np.unwrap(np.array([heading_yaw(q) for q in motion.rotations[:, 0]]))


def turn(
    motion: Motion, yaw: np.ndarray | float, pivot: np.ndarray, shift: np.ndarray | None = None
) -> Motion:
    """Rotate every frame ``t`` of the motion by ``yaw[t]`` about the vertical line through
    ``pivot[t]`` (or one pivot (3,)), then move it horizontally by ``shift[t]``."""
    t = motion.n_frames
    yaw = np.broadcast_to(np.asarray(yaw, float), (t,))
    pivot = np.broadcast_to(np.asarray(pivot, float), (t, 3))
    rz = Rotation.from_euler("z", np.asarray(yaw)[:, None])
    rel = motion.root_positions - pivot
    pos = pivot + rz.apply(rel)
    if shift is not None:
        s = np.broadcast_to(np.asarray(shift, float), (t, 3)).copy()
        s[:, 2] = 0.0
        pos = pos + s
    rot = motion.rotations.copy()
    rot[:, 0] = (rz * Rotation.from_quat(motion.rotations[:, 0])).as_quat()
    return replace(motion, root_positions=pos, rotations=rot)


# -- measures ------------------------------------------------------------------------------


def frame_motion(motion: Motion) -> np.ndarray:
    """Per-frame displacement (T-1, J) of every node, meters."""
    pos, _ = motion.forward_kinematics()
    return np.linalg.norm(np.diff(pos, axis=0), axis=-1)


def seam_jump(
    motion: Motion, seams: tuple[int, ...] | list[int], reference: Motion | None = None, half_window: int = 2
) -> float:
    """How fast the body moves at the seams, relative to how fast it moves anyway: the
    largest, over nodes, of a node's fastest per-frame displacement at the seams divided by
    that node's 99th-percentile per-frame displacement in ``reference`` (default: ``motion``
    itself; floor 5 mm so that a still node is not held to zero). A seam at output frame
    ``s`` covers the steps between frames ``s - half_window - 1`` and ``s + half_window``.
    <= 1: no node moves faster at a seam than the clip's own 99th percentile; 0.0 without seams."""
    if not len(seams):
        return 0.0
    d = frame_motion(motion)
    p99 = np.maximum(
        np.percentile(frame_motion(reference) if reference is not None else d, 99, axis=0), 0.005
    )
    worst = 0.0
    for s in seams:
        lo, hi = max(0, s - half_window - 1), min(len(d), s + half_window + 1)
        if hi > lo:
            worst = max(worst, float(np.max(d[lo:hi].max(axis=0) / p99)))
    return worst


def root_drift(motion: Motion) -> tuple[float, float]:
    """(furthest horizontal distance of the root from its frame-0 position, meters;
    largest deviation of the smoothed heading from +x, degrees): how far an in-place
    instructor wanders and turns away from the robot."""
    r = motion.root_positions
    dist = float(np.max(np.hypot(r[:, 0] - r[0, 0], r[:, 1] - r[0, 1])))
    sigma = max(1e-6, SMOOTH_S * motion.fps / 2)
    yaw = gaussian_filter1d(root_heading(motion), sigma, mode="nearest")
    wrapped = (yaw + np.pi) % (2 * np.pi) - np.pi
    return dist, float(np.degrees(np.max(np.abs(wrapped))))


# -- loop points and seams -----------------------------------------------------------------


def _local_pose(motion: Motion) -> np.ndarray:
    """Node positions relative to the root, in the root's heading frame (T, J, 3)."""
    pos, _ = motion.forward_kinematics()
    rel = pos - motion.root_positions[:, None, :]
    rel[..., 2] += motion.root_positions[:, None, 2]  # keep the root's height in the pose
    yaw = root_heading(motion)
    return np.einsum("tij,tkj->tki", Rotation.from_euler("z", -yaw[:, None]).as_matrix(), rel)


def loop_points(motion: Motion, search: int) -> tuple[int, int]:
    """Frames ``(first, stop)``: play ``[first, stop)`` and jump from ``stop - 1`` to
    ``first``, chosen within ``search`` frames of each end where the pose (heading-free,
    relative to the root) and the velocity of frame ``stop`` best match those of ``first``
    (the jump then continues the motion as if ``stop`` were ``first``)."""
    n = motion.n_frames
    search = int(min(search, max(0, (n - 4) // 4)))
    if search <= 0:
        return 0, n
    pose = _local_pose(motion)
    vel = np.diff(pose, axis=0, append=pose[-1:])
    fps = motion.fps
    best, out = np.inf, (0, n)
    for a in range(0, search + 1):
        for b in range(n - search - 1, n):  # b = stop: the frame the jump lands "as"
            # b == n - 1 compares the last frame itself (the loop then plays [a, n - 1))
            cost = np.mean(np.sum((pose[b] - pose[a]) ** 2, -1)) + np.mean(
                np.sum(((vel[b] - vel[a]) * fps / 10) ** 2, -1)
            )
            if cost < best:
                best, out = cost, (a, b)
    return out


def _smoothstep(n: int) -> np.ndarray:
    x = (np.arange(n) + 0.5) / n
    return x * x * (3 - 2 * x)


def _crossfade(a: Motion, b: Motion, w: int) -> Motion:
    """``a`` then ``b``, the last ``w`` frames of ``a`` blended into the first ``w`` of ``b``."""
    if w <= 0:
        rot = np.concatenate([a.rotations, b.rotations])
        return replace(a, root_positions=np.concatenate([a.root_positions, b.root_positions]), rotations=rot)
    s = _smoothstep(w)
    ta, tb = a.rotations[-w:], b.rotations[:w]
    # shortest-arc slerp per frame and node: q(s) = slerp(qa, qb, s)
    dot = np.sum(ta * tb, axis=-1, keepdims=True)
    tb = np.where(dot < 0, -tb, tb)
    dot = np.abs(dot).clip(0, 1)
    omega = np.arccos(dot)
    sin = np.sin(omega)
    ss = s[:, None, None]
    small = sin < 1e-6
    ka = np.where(small, 1 - ss, np.sin((1 - ss) * omega) / np.where(small, 1, sin))
    kb = np.where(small, ss, np.sin(ss * omega) / np.where(small, 1, sin))
    mid = ka * ta + kb * tb
    mid /= np.linalg.norm(mid, axis=-1, keepdims=True)
    root_mid = (1 - s[:, None]) * a.root_positions[-w:] + s[:, None] * b.root_positions[:w]
    rot = np.concatenate([a.rotations[:-w], mid, b.rotations[w:]])
    root = np.concatenate([a.root_positions[:-w], root_mid, b.root_positions[w:]])
    return replace(a, root_positions=root, rotations=rot)


def _anchor(seg: Motion, at_pos: np.ndarray, at_yaw: float) -> Motion:
    """``seg`` turned and moved so that its frame 0 root has heading ``at_yaw`` and
    horizontal position ``at_pos`` (its height untouched)."""
    yaw0 = heading_yaw(seg.rotations[0, 0])
    start = seg.root_positions[0]
    shift = np.array([at_pos[0] - start[0], at_pos[1] - start[1], 0.0])
    return turn(seg, at_yaw - yaw0, start, shift)


def close_loop(motion: Motion, loop_frame: int | None = None) -> Motion:
    """Ramp out the clip's drift so that frame ``loop_frame`` (default: the last) has the
    heading and horizontal position of frame 0; frames after it keep the full correction."""
    n = motion.n_frames
    k = n - 1 if loop_frame is None else int(loop_frame)
    if k <= 0:
        return motion
    yaw = root_heading(motion)
    ramp = np.clip(np.arange(n) / k, 0.0, 1.0)
    turned = turn(motion, -(yaw[k] - yaw[0]) * ramp, motion.root_positions)  # about the root itself
    r = turned.root_positions
    drift = r[k] - r[0]
    drift[2] = 0.0
    return replace(turned, root_positions=r - ramp[:, None] * drift)


def loop_motion(
    motion: Motion, *, times: int | None = None, n_frames: int | None = None, style: LoopStyle = LoopStyle()
) -> Loop:
    """Play ``motion`` ``times`` times, or as often as needed for ``n_frames`` frames (then
    cut to exactly that), with seamless seams (see the module docstring).

    ``style.in_place``: each repeat's drift is ramped out first (:func:`close_loop`) and the
    closed repeat is kept within ``radius_m`` and ``max_heading_deg`` of +x
    (:func:`stage_in_place`, periodic), so the instructor comes back to the start between
    repeats, facing the robot; otherwise each repeat carries on
    from where the previous one ended (a travelling skill). One play (``times=1``, or
    ``n_frames`` within the clip) is returned as it is.
    """
    _check_request(times, n_frames)
    n = motion.n_frames
    if (times == 1) or (n_frames is not None and n_frames <= n):
        out = motion if n_frames is None else motion.clip_frames(0, n_frames)
        return Loop(out, (), 0, (0, n), 0.0)
    first, stop = loop_points(motion, int(round(style.search_s * motion.fps)))
    seg = motion.clip_frames(first, stop)
    if seg.n_frames < 2:  # each repeat adds the segment less its cross-fade: one frame adds none
        raise InputError(
            f"a loop needs a segment of at least 2 frames, got {seg.n_frames} of the clip's {n}",
            file=motion.source or None,
            field="frames",
        )
    if style.in_place:
        seg = stage_in_place(
            close_loop(seg), radius_m=style.radius_m, max_heading_deg=style.max_heading_deg, periodic=True
        )
    plan = _Repeats(motion, seg, (first, stop), times, n_frames, style.in_place)
    m = seg.n_frames
    base = max(1, int(round(style.blend_s * motion.fps)))
    widths = sorted({max(1, min(w, m // 2)) for w in (base, 2 * base, 3 * base, 4 * base)})
    best: Loop | None = None
    for w in widths:
        best = plan.with_blend(w)
        if best.seam_ratio <= 1.0:
            break
    assert best is not None
    return replace(best, notes=_loop_notes(best, motion))


def _check_request(times: int | None, n_frames: int | None) -> None:
    if (times is None) == (n_frames is None):
        raise ValueError("give exactly one of times and n_frames")
    if times is not None and times < 1:
        raise InputError(f"repeat count must be at least 1, got {times}", field="repeat")
    if n_frames is not None and n_frames < 1:
        raise InputError(f"a looped motion needs at least one frame, got {n_frames}", field="seconds")


@dataclass(frozen=True)
class _Repeats:
    """What :func:`loop_motion` repeats: the source clip, the (closed, staged) segment of
    it each repeat plays, its source frames, and how often or how long."""

    motion: Motion
    seg: Motion
    cut: tuple[int, int]
    times: int | None
    n_frames: int | None
    in_place: bool

    def with_blend(self, w: int) -> Loop:
        """The repeats joined by ``w``-frame cross-fades, cut to ``n_frames`` when given."""
        seg = self.seg
        step = seg.n_frames - w  # frames each extra repeat adds
        if self.times is not None:
            reps = self.times
        else:
            assert self.n_frames is not None  # a repeat count or a length is given
            reps = 1 + int(np.ceil((self.n_frames - seg.n_frames) / step))
        out = seg
        seams = []
        for _ in range(reps - 1):
            at = out.n_frames - w
            if self.in_place:  # the closed clip comes back to its start: every repeat stands there
                nxt = seg
            else:  # the next repeat starts where this one's cross-fade starts, heading and place
                nxt = _anchor(seg, out.root_positions[at], heading_yaw(out.rotations[at, 0]))
            seams.append(at + w // 2)
            out = _crossfade(out, nxt, w)
        if self.n_frames is not None:
            out = out.clip_frames(0, self.n_frames)
            seams = [s for s in seams if s < self.n_frames]
        return Loop(out, tuple(seams), w, self.cut, seam_jump(out, seams, reference=self.motion))


def _loop_notes(best: Loop, motion: Motion) -> tuple[str, ...]:
    """What :func:`loop_motion` could not meet, and the source frames it chose."""
    notes: list[str] = []
    if best.seam_ratio > 1.0:
        notes.append(
            f"seams move {best.seam_ratio:.2f}x faster than the clip's 99th percentile even "
            f"with a {best.blend / motion.fps:.2f} s cross-fade"
        )
    first, stop = best.cut
    if (first, stop) != (0, motion.n_frames):
        notes.append(
            f"loops source frames {first}-{stop - 1} of {motion.n_frames} (best matching pose and velocity)"
        )
    return tuple(notes)


# -- staying in place, facing the robot ----------------------------------------------------


def _soft_limit(x: np.ndarray, limit: float, knee: float = 0.6) -> np.ndarray:
    """``|x|`` kept as is up to ``knee * limit``, then compressed smoothly (C1) so that it
    never exceeds ``limit``; the sign is kept."""
    a = np.abs(x)
    k = knee * limit
    over = np.maximum(a - k, 0.0)
    out = np.where(a <= k, a, k + (limit - k) * np.tanh(over / (limit - k)))
    return np.sign(x) * out


def stage_in_place(
    motion: Motion,
    *,
    radius_m: float = RADIUS_M,
    max_heading_deg: float = MAX_HEADING_DEG,
    smooth_s: float = SMOOTH_S,
    periodic: bool = False,
) -> Motion:
    """Keep an in-place performer within ``radius_m`` of the frame-0 position and facing
    +x within ``max_heading_deg``: the root's slow path and heading (Gaussian-smoothed
    over ``smooth_s`` seconds) are compressed into those limits by a smooth, per-frame
    turn about the root and a horizontal shift; quicker moves stay as captured.
    ``periodic``: the motion is one repeat of a closed loop (:func:`close_loop`); the
    smoothing wraps around, so the corrections at its end and start agree."""
    sigma = max(1e-6, smooth_s * motion.fps / 2)
    mode = "wrap" if periodic else "nearest"
    out = _limit_heading(motion, np.radians(max_heading_deg), sigma, mode)
    return _limit_distance(out, radius_m, sigma, mode)


def _limit_heading(motion: Motion, limit: float, sigma: float, mode: str) -> Motion:
    """The root's slow heading (Gaussian, ``sigma`` frames) softly kept within ``limit``
    radians of +x by a per-frame turn about the root."""
    out = motion
    for _ in range(4):  # smoothing the corrected heading blunts a peaked correction: repeat
        slow = gaussian_filter1d(root_heading(out), sigma, mode=mode)
        wrapped = (slow + np.pi) % (2 * np.pi) - np.pi
        target = _soft_limit(wrapped, limit)
        if np.max(np.abs(target - wrapped)) < 1e-3:
            break
        out = turn(out, target - wrapped, out.root_positions)
    return out


def _limit_distance(motion: Motion, radius_m: float, sigma: float, mode: str) -> Motion:
    """The root's slow horizontal path softly kept within ``radius_m`` of frame 0 (its
    quick part on top, as captured)."""
    r = motion.root_positions
    start = r[0, :2]
    slow_xy = gaussian_filter1d(r[:, :2], sigma, axis=0, mode=mode) - start
    dist = np.hypot(slow_xy[:, 0], slow_xy[:, 1])
    # the quick part of the path may add a little on top: aim the slow part lower
    quick = float(np.max(np.hypot(*(r[:, :2] - start - slow_xy).T), initial=0.0))
    limit = max(radius_m - quick, 0.5 * radius_m)
    scale = np.where(dist > 1e-9, _soft_limit(dist, limit) / np.maximum(dist, 1e-9), 1.0)
    shift = np.zeros_like(r)
    shift[:, :2] = slow_xy * (scale - 1.0)[:, None]
    return replace(motion, root_positions=r + shift)
