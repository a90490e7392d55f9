"""Gaze controller: from Algorithm 1's per-frame cloud sizes to a head that attends.

Algorithm 1 (:mod:`.attention`, Eq. 2-4) is left as it is; what is attended is its own
measure, the largest cloud (sigma, Eq. 4), taken from an estimate precise enough and
averaged over a short window to be stable. Taken literally (the argmax of sigma every
frame, the head sent straight there) the attention switches many times a second, fixations
last a frame or two and another seed attends another limb in many frames (the figures:
the README's gaze table, ``benchmarks/bench_gaze.py``). A social robot's gaze controller sits
between the attention model and the neck; this one adds, each step configurable
(``engagement.gaze`` in the study YAML):

1. **Smoothing of sigma** (:func:`smooth_log_sigma`): a causal exponential moving average
   of ``log sigma`` with time constant ``sigma_tau_s`` (0.5 s). The paper's claim that
   "the attention point is generated and shifted smoothly because the spatial size of the
   cloud evolves smoothly" holds for the expected cloud size, not for one Monte-Carlo draw
   of it (``engagement.draws`` averages independent filters for the same reason).
2. **Selection** (``selection``): ``largest_cloud`` (default) attends the joint with the
   largest smoothed cloud. ``tie_break_acceleration`` (the former default, kept as a named
   option) counts clouds within ``tie_ratio`` of the largest as tied and gives the tie to
   the joint with the largest squared second difference (:func:`surprise`), i.e. joint
   acceleration, which the paper says its measure "is not equivalent to" (with it the head
   was on the largest cloud in well under two thirds of the frames).
3. **Hysteresis** (``switch_ratio``): a rival takes the attention only when its smoothed
   cloud exceeds the attended joint's by this factor (with ``tie_break_acceleration`` also
   ``surprise_ratio`` among the tied).
4. **Minimum fixation** (``min_fixation_s``): no new gaze shift before the current fixation
   has lasted this long (human fixations while watching an action last about 200-600 ms),
   except back to the joint just left, after ``return_fixation_s``: when the clouds take a
   shift back at once, the head follows them rather than staying on the wrong joint.
5. **Head motion** (:func:`head_motion`): a gaze shift is a minimum-jerk (bell-shaped
   velocity) movement towards the newly attended joint whose duration follows a head
   main sequence, ``saccade_base_s + saccade_s_per_deg * amplitude``, lengthened where its
   peak speed would pass ``speed_fraction`` of the head's joint velocity limit, aimed at
   where the joint will be at its end (its current angular velocity extrapolated, as in
   human catch-up saccades); then smooth pursuit of the moving joint; when the robot's
   torso moves (AI), its motion is counter-rotated as it happens
   (:func:`compensated_head_motion`) (first-order lag ``pursuit_tau_s``, speed at most
   ``pursuit_speed_dps``), with a catch-up shift once the joint has run more than
   ``catchup_deg`` ahead. The result is finally clipped to the joint velocity limits
   (``Robot.velocity``) as every head trajectory is.

Everything here is deterministic given sigma (the only random input) and the clip.
No I/O; plain numpy and scipy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from rlfd_study.robot.model import Robot

_TINY = 1e-30  # log floor: a cloud of size exactly 0 is the smallest, not -inf


def ema(x: np.ndarray, tau_s: float, fps: float) -> np.ndarray:
    """Causal exponential moving average over frames (axis 0) with time constant ``tau_s``,
    started at the first frame's value; ``tau_s <= 0`` returns ``x`` unchanged."""
    x = np.asarray(x, dtype=float)
    if tau_s <= 0 or len(x) == 0:
        return x
    a = 1.0 - math.exp(-1.0 / (fps * tau_s))
    zi = x[:1] * (1.0 - a)
    return lfilter([a], [1.0, -(1.0 - a)], x, axis=0, zi=zi)[0]


def smooth_log_sigma(sigma: np.ndarray, tau_s: float, fps: float) -> np.ndarray:
    """EMA of ``log sigma`` (T, P): the smoothed cloud sizes on a log scale (sigma spans
    orders of magnitude; a ratio of clouds is a difference here)."""
    return ema(np.log(np.maximum(np.asarray(sigma, dtype=float), _TINY)), tau_s, fps)


def surprise(positions: np.ndarray, tau_s: float, fps: float, scale: float = 100.0) -> np.ndarray:
    """How far each joint departs from the constant-velocity prediction of Eq. 2 (T, P):
    ``|J_t - J_(t-1) - Delta_(t-1)|^2`` in the filter's length unit (``scale`` per metre),
    zero on the first two frames, smoothed like sigma."""
    p = np.asarray(positions, dtype=float) * scale
    out = np.zeros(p.shape[:2])
    if len(p) > 2:
        out[2:] = np.sum(np.square(p[2:] - 2.0 * p[1:-1] + p[:-2]), axis=-1)
    return ema(out, tau_s, fps)


@dataclass(frozen=True)
class Selection:
    """What the controller attends: ``joint`` (T,) index into the tracked joints, ``shifts``
    (T,) True on the frames where a new fixation starts (frame 0 included)."""

    joint: np.ndarray
    shifts: np.ndarray

    @property
    def switches(self) -> int:
        return int(np.count_nonzero(self.joint[1:] != self.joint[:-1]))


def select_attention(
    sigma: np.ndarray, positions: np.ndarray, fps: float, gaze, *, scale: float = 100.0
) -> Selection:
    """The attended joint per frame from Algorithm 1's cloud sizes ``sigma`` (T, P) and the
    tracked joints' positions (T, P, 3) metres (steps 1-4 of the module docstring).

    ``gaze``: the settings (a :class:`~rlfd_study.engagement.settings.GazeSettings`; any object
    with its attributes ``selection``, ``sigma_tau_s``, ``switch_ratio``, ``min_fixation_s``, and
    for ``tie_break_acceleration`` ``surprise_tau_s``, ``tie_ratio``, ``surprise_ratio``);
    ``scale``: filter length unit per metre (the acceleration's unit)."""
    log_s = smooth_log_sigma(sigma, gaze.sigma_tau_s, fps)
    if gaze.selection == "tie_break_acceleration":
        return _select_tie_break(log_s, positions, fps, gaze, scale)
    return _select_largest(
        log_s,
        math.log(max(gaze.switch_ratio, 1.0)),
        int(round(gaze.min_fixation_s * fps)),
        int(round(min(gaze.return_fixation_s, gaze.min_fixation_s) * fps)),
    )


def _select_largest(log_s: np.ndarray, margin: float, dwell: int, back: int) -> Selection:
    """The largest smoothed cloud; a rival takes over when it exceeds the attended joint's
    log cloud by ``margin`` and the fixation has lasted ``dwell`` frames, or ``back`` frames
    when the rival is the joint just left (a shift the clouds take back at once)."""
    n = log_s.shape[0]
    joint = np.empty(n, dtype=np.int64)
    shifts = np.zeros(n, dtype=bool)
    if n == 0:
        return Selection(joint, shifts)
    best = np.argmax(log_s, axis=1)
    lead = log_s[np.arange(n), best]
    cur, left, since = int(best[0]), -1, 0
    shifts[0] = True
    for t in range(n):
        held = since >= dwell or (since >= back and best[t] == left)
        if held and lead[t] > log_s[t, cur] + margin:
            left, cur, since = cur, int(best[t]), 0
            shifts[t] = True
        joint[t] = cur
        since += 1
    return Selection(joint, shifts)


def _select_tie_break(log_s: np.ndarray, positions: np.ndarray, fps: float, gaze, scale: float) -> Selection:
    """``selection: tie_break_acceleration``: ties (clouds within ``tie_ratio`` of the
    largest) go to the joint with the largest smoothed squared second difference; it keeps
    the attention while within ``switch_ratio`` of the largest cloud, or tied with no tied
    rival ``surprise_ratio`` times more surprising."""
    n = log_s.shape[0]
    top = log_s.max(axis=1, keepdims=True)
    near = log_s >= top - math.log(max(gaze.tie_ratio, 1.0))
    sur = surprise(positions, gaze.surprise_tau_s, fps, scale)
    choice = np.argmax(np.where(near, sur, -np.inf), axis=1)
    holds = log_s >= top - math.log(max(gaze.switch_ratio, 1.0))
    best_sur = sur[np.arange(n), choice]
    surprise_ratio = gaze.surprise_ratio
    dwell = int(round(gaze.min_fixation_s * fps))
    joint = np.empty(n, dtype=np.int64)
    shifts = np.zeros(n, dtype=bool)
    if n == 0:
        return Selection(joint, shifts)
    cur, since = int(choice[0]), 0
    shifts[0] = True
    for t in range(n):
        c = int(choice[t])
        keep = holds[t, cur] or (near[t, cur] and sur[t, cur] * surprise_ratio >= best_sur[t])
        if c != cur and since >= dwell and not keep:
            cur, since = c, 0
            shifts[t] = True
        joint[t] = cur
        since += 1
    return Selection(joint, shifts)


def _min_jerk(tau: float) -> float:
    """Position profile of a minimum-jerk movement, 0 -> 1 for tau in [0, 1]
    (velocity bell-shaped, peak 1.875 at tau = 0.5)."""
    return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))


def head_velocity(robot: Robot) -> np.ndarray:
    """The head's velocity limits (2,) rad/s: yaw, pitch."""
    return robot.velocity[robot.head]


def shift_duration(
    amplitude: np.ndarray, *, base_s: float, s_per_deg: float, speed_fraction: float, velocity: np.ndarray
) -> float:
    """Duration (s) of a gaze shift of per-axis ``amplitude`` (2,) radians: the head main
    sequence on the combined amplitude, at least long enough that the minimum-jerk peak
    speed (1.875 x amplitude / duration) stays within ``speed_fraction`` of each axis's
    limit ``velocity`` (2,) rad/s."""
    amp = np.abs(np.asarray(amplitude, dtype=float))
    main = base_s + s_per_deg * math.degrees(float(np.hypot(amp[0], amp[1])))
    needed = float(np.max(1.875 * amp / (speed_fraction * velocity)))
    return max(main, needed)


def head_motion(
    target: np.ndarray, shifts: np.ndarray, fps: float, gaze, *, start: np.ndarray, robot: Robot
) -> np.ndarray:
    """Head angles (T, 2) following per-frame gaze targets (T, 2) radians (the attended
    joint's HeadYaw/HeadPitch), with a minimum-jerk shift starting at every True of
    ``shifts`` (T,) and smooth pursuit in between (step 5 of the module docstring), from the
    head angles ``start`` (2,). ``gaze``: the settings (``GazeSettings``: ``saccade_base_s``,
    ``saccade_s_per_deg``, ``speed_fraction``, ``pursuit_tau_s``, ``pursuit_speed_dps``,
    ``catchup_deg``, ``predict_s``); ``robot``: whose head (its ranges and velocity limits).

    A shift from ``h0`` goes to a fixed ``aim``, where the joint will be at its end if it
    keeps its current angular velocity: ``h0 + s(tau) (aim - h0)``, a bell-shaped velocity
    whose peak stays within ``speed_fraction`` of the limits whatever the joint does
    meanwhile; pursuit (and, when the joint has run off by more than ``catchup_deg``, a
    catch-up shift) takes it from there.
    """
    target = np.asarray(target, dtype=float)
    n = target.shape[0]
    out = np.empty((n, 2))
    dt = 1.0 / fps
    gain = 1.0 - math.exp(-dt / gaze.pursuit_tau_s) if gaze.pursuit_tau_s > 0 else 1.0
    pursuit_step = math.radians(gaze.pursuit_speed_dps) * dt
    catchup = math.radians(gaze.catchup_deg)
    predict_s = gaze.predict_s
    velocity = head_velocity(robot)
    low, high = robot.lower[robot.head], robot.upper[robot.head]
    limit = velocity * dt
    head = np.asarray(start, dtype=float).copy()
    h0, aim = head.copy(), head.copy()
    t0, dur = 0, 0.0  # the current shift: start frame and duration (s); dur 0 = pursuing
    kw = dict(
        base_s=gaze.saccade_base_s,
        s_per_deg=gaze.saccade_s_per_deg,
        speed_fraction=gaze.speed_fraction,
        velocity=velocity,
    )
    for t in range(n):
        goal = target[t]
        err = goal - head
        if shifts[t] or (dur == 0.0 and math.hypot(err[0], err[1]) > catchup):
            # a catch-up shift aims where the joint will be (its current angular velocity
            # over the shift, at most predict_s ahead), as human catch-up saccades do; a shift to
            # a new joint has no velocity of that joint yet (the target jumps there)
            same = t >= 2 and not shifts[t] and not shifts[t - 1]
            vel = (goal - target[t - 2]) / (2 * dt) if same else np.zeros(2)
            h0, t0 = head.copy(), t
            dur = shift_duration(err, **kw)
            aim = np.clip(goal + vel * min(dur, predict_s), low, high)
            dur = shift_duration(aim - head, **kw)
        if dur > 0.0:
            tau = min((t - t0 + 1) * dt / dur, 1.0)
            nxt = h0 + _min_jerk(tau) * (aim - h0)
            if tau >= 1.0:
                dur = 0.0
        else:
            step = gain * err
            norm = math.hypot(step[0], step[1])
            if norm > pursuit_step:
                step *= pursuit_step / norm
            nxt = head + step
        head = head + np.clip(nxt - head, -limit, limit)  # the head's joint velocity limits
        out[t] = head
    return out


def compensated_head_motion(
    still: np.ndarray,
    moving: np.ndarray,
    shifts: np.ndarray,
    fps: float,
    gaze,
    *,
    start: np.ndarray,
    robot: Robot,
) -> np.ndarray:
    """Head angles (T, 2) for a robot whose torso moves (AI: the imitated hips and knee).

    ``still`` (T, 2): the angles (unclamped) that aim at the attended joint with the torso at
    rest, ``moving`` (T, 2): the same with the torso as it moves. Shifts and pursuit
    (:func:`head_motion`) follow the joint in the torso-at-rest frame, and the torso's own
    motion, ``moving - still``, is counter-rotated as it happens (as the vestibulo-ocular
    reflex keeps human gaze on a target while the body moves), at most
    ``gaze.counter_rotation_fraction`` of the head's velocity limits; then the joint ranges
    and velocity limits. Without it the head lags every sway of the imitated torso (median
    miss of the attended joint 13-16 deg in boxing and swimming AI, 3-4 deg with it)."""
    offset = np.asarray(moving, dtype=float) - np.asarray(still, dtype=float)
    # the counter-rotation itself within counter_rotation_fraction of the limits: near the
    # head's singular poses (a torso bent far forward, looking up) it would ask for 800 deg/s
    velocity = head_velocity(robot)
    cap = gaze.counter_rotation_fraction * velocity / fps
    for t in range(1, offset.shape[0]):
        offset[t] = offset[t - 1] + np.clip(offset[t] - offset[t - 1], -cap, cap)
    start = np.asarray(start, dtype=float)
    head = head_motion(still, shifts, fps, gaze, start=start - offset[0], robot=robot) + offset
    np.clip(head, robot.lower[robot.head], robot.upper[robot.head], out=head)
    limit = velocity / fps
    prev = start
    for t in range(head.shape[0]):
        prev = prev + np.clip(head[t] - prev, -limit, limit)
        head[t] = prev
    return head


__all__ = [
    "Selection",
    "compensated_head_motion",
    "ema",
    "smooth_log_sigma",
    "surprise",
    "select_attention",
    "shift_duration",
    "head_motion",
    "head_velocity",
]
