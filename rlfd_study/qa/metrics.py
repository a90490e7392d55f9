"""Behaviour QA of one stimulus: what the robot in the video does, as figures (pure, no I/O).

A stimulus is judged from the same computation that drove its video (a
:class:`StimulusRun`: the motion at the render rate and the ``RobotTrajectory``). The QA
table is the list :data:`METRICS` of per-stimulus metric functions; each takes a
:class:`StimulusRun` and returns ``{column: value}`` (floats, or ``nan`` where a figure does
not apply, e.g. attention figures of an I stimulus). Other layers add columns by appending
their own functions (:func:`register`), e.g. seam jump or root drift, without touching
this module; the report writes the union of the columns in the order they first appear.

Array-level helpers (:func:`fixations`, :func:`head_speed_dps`, :func:`at_velocity_limit`,
:func:`measured_lag`, ...) are exported so benchmarks and tests use the same definitions.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from rlfd_study.robot.model import Robot, world_to_base
from rlfd_study.robot.registry import load_robot

AT_LIMIT = 0.98  # a frame-to-frame step of at least 98 % of the joint's velocity limit is "at the limit"
JOINT_LIMIT_RAD = 1e-3  # within this of a range end is "at the joint limit"
MAX_LAG_S = 3.0  # the cross-correlation looks for the imitation lag up to this far


@dataclass
class StimulusRun:
    """One stimulus as it was computed for its video: ``row`` (its stimuli.csv row as
    strings, may be empty), ``motion`` (at the render rate), ``trajectory`` (a
    ``RobotTrajectory``), ``fps``, ``robot`` (whose joints the trajectory's columns are; its
    ``groups`` are the QA's joint groups), and ``extra`` for what other metric layers need."""

    row: dict[str, str]
    motion: Any
    trajectory: Any
    fps: float
    imitation_style: str = "anatomical"
    extra: dict[str, Any] = field(default_factory=dict)
    distance_m: float = 2.0  # where the robot stands (render.distance_m), for the gaze miss
    robot: Robot = field(default_factory=load_robot)

    @property
    def has_attention(self) -> bool:
        return self.trajectory.switches is not None

    @cached_property
    def human(self):
        from rlfd_study.engagement.imitation import HumanPose

        return HumanPose.of(self.motion, self.imitation_style)


Metric = Callable[[StimulusRun], dict[str, float]]


def fixations(joint) -> np.ndarray:
    """Lengths (frames) of the runs of one attended joint (T,)."""
    j = np.asarray(joint)
    if len(j) == 0:
        return np.zeros(0, dtype=int)
    change = np.flatnonzero(j[1:] != j[:-1]) + 1
    return np.diff(np.concatenate([[0], change, [len(j)]]))


def switches_per_s(joint, fps: float) -> float:
    j = np.asarray(joint)
    return float(np.count_nonzero(j[1:] != j[:-1]) / (len(j) / fps)) if len(j) else float("nan")


def head_speed_dps(head: np.ndarray, fps: float, start: np.ndarray | None = None) -> np.ndarray:
    """Angular speed of the head (T,) deg/s: hypot of the HeadYaw and HeadPitch rates;
    the first frame moves from ``start`` (default: itself)."""
    h = np.asarray(head, dtype=float)
    prev = np.vstack([h[:1] if start is None else np.asarray(start, dtype=float)[None], h[:-1]])
    d = h - prev
    return np.degrees(np.hypot(d[:, 0], d[:, 1])) * fps


def at_velocity_limit(
    robot: Robot, angles: np.ndarray, fps: float, cols: list[int], start: np.ndarray | None = None
) -> np.ndarray:
    """(T,) True where any joint of ``cols`` moves at >= 98 % of ``robot``'s velocity limit."""
    a = np.asarray(angles, dtype=float)[:, cols]
    prev = np.vstack([a[:1] if start is None else np.asarray(start, dtype=float)[cols][None], a[:-1]])
    return np.any(np.abs(a - prev) >= AT_LIMIT * robot.velocity[cols] / fps, axis=1)


def at_joint_limit(robot: Robot, angles: np.ndarray, cols: list[int]) -> np.ndarray:
    """(T,) True where any joint of ``cols`` is within 1 mrad of an end of ``robot``'s range."""
    a = np.asarray(angles, dtype=float)[:, cols]
    lower, upper = robot.lower[cols], robot.upper[cols]
    return np.any((a <= lower + JOINT_LIMIT_RAD) | (a >= upper - JOINT_LIMIT_RAD), axis=1)


def measured_lag(human: np.ndarray, robot: np.ndarray, max_lag: int) -> tuple[float, float]:
    """The lag (frames) at which ``robot`` (T, K) best follows ``human`` (T, K), and the
    correlation there (Pearson over all K columns together).

    The cross-correlation of the mean-removed signals is taken at whole lags 0..max_lag, robot
    frame ``t`` against instructor frame ``t - lag`` (the robot's first ``lag`` frames, the
    rest pose while the delay buffer fills, are outside the window); the lag is its peak
    refined to a tenth of a frame by the parabola through the peak and its two neighbours,
    so a robot that trails the delay by part of a frame (its velocity limits on fast
    movements) reads e.g. 30.8 and not 31. A signal delayed by exactly N frames gives N.0;
    the correlation is that of the whole-frame peak."""
    h = np.asarray(human, dtype=float)
    r = np.asarray(robot, dtype=float)
    n_lags = min(max_lag, len(h) - 2) + 1
    corr = np.full(n_lags, -np.inf)
    for lag in range(n_lags):
        a, b = h[: len(h) - lag], r[lag:]
        a = a - a.mean(axis=0)
        b = b - b.mean(axis=0)
        den = np.sqrt(np.sum(a * a) * np.sum(b * b))
        corr[lag] = float(np.sum(a * b) / den) if den > 0 else -np.inf
    best = int(np.argmax(corr))
    if not np.isfinite(corr[best]):
        return 0.0, float("nan")
    inside = 0 < best < n_lags - 1  # a peak at an end of the lags is not refined
    return round(best + (_peak_offset(h, r, best) if inside else 0.0), 1), float(corr[best])


def _peak_offset(h: np.ndarray, r: np.ndarray, lag: int) -> float:
    """The offset from ``lag`` (within half a frame) of the maximum of the parabola through
    the correlations at ``lag - 1``, ``lag``, ``lag + 1``, all three over the same robot frames
    (``lag + 1`` on), so that a window's edge does not tilt the parabola."""
    c = []
    for k in (lag - 1, lag, lag + 1):
        a, b = h[lag + 1 - k : len(h) - k], r[lag + 1 :]
        a = a - a.mean(axis=0)
        b = b - b.mean(axis=0)
        den = np.sqrt(np.sum(a * a) * np.sum(b * b))
        if not den > 0:
            return 0.0
        c.append(float(np.sum(a * b) / den))
    lo, mid, hi = c
    curve = lo - 2 * mid + hi
    return float(np.clip(0.5 * (lo - hi) / curve, -0.5, 0.5)) if curve < 0 else 0.0


def arm_directions(run: StimulusRun) -> tuple[np.ndarray, np.ndarray]:
    """Instructor's and the robot's upper-arm and forearm unit directions, both sides, each in
    its own torso frame: two (T, 12) arrays (L upper, L fore, R upper, R fore; x y z each)."""
    from rlfd_study.engagement.imitation import human_arm_directions, robot_arm_directions

    robot = robot_arm_directions(run.robot, run.trajectory.angles)
    hum, rob = [], []
    for side in ("L", "R"):
        u, f = human_arm_directions(run.human, side)
        hum += [u, f]
        rob += [robot[f"{side}_upper_arm"], robot[f"{side}_forearm"]]
    return np.hstack(hum), np.hstack(rob)


NAN = float("nan")


def attention_metrics(run: StimulusRun) -> dict[str, float]:
    """Switches/s and fixation lengths of the attended joint (after the gaze controller),
    and the filter's own switches/s."""
    keys = ("attention_switches_per_s", "fixation_median_s", "fixation_p10_s", "filter_switches_per_s")
    if not run.has_attention:
        return dict.fromkeys(keys, NAN)
    tr = run.trajectory
    fix = fixations(tr.attention_joint) / run.fps
    filt = tr.filter_joint if tr.filter_joint is not None else tr.attention_joint
    return dict(
        zip(
            keys,
            (
                switches_per_s(tr.attention_joint, run.fps),
                float(np.median(fix)),
                float(np.percentile(fix, 10)),
                switches_per_s(filt, run.fps),
            ),
        )
    )


def gaze_miss_deg(robot: Robot, angles: np.ndarray, points: np.ndarray, distance_m: float) -> np.ndarray:
    """(T,) angle between the robot's gaze ray (numpy FK of ``angles``) and the ray from its
    eyes to the world ``points`` (T, 3): how far the head is from what it attends."""
    pose = robot.base_pose(distance_m)
    fk = robot.kinematics.fk(np.asarray(angles, dtype=float))
    to = world_to_base(np.asarray(points, dtype=float), pose.pos, pose.yaw) - fk.gaze
    to /= np.linalg.norm(to, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(fk.gaze_dir * to, axis=1), -1.0, 1.0)))


def gaze_metrics(run: StimulusRun) -> dict[str, float]:
    """How far the gaze ray is from the attended joint (degrees: median, p90): the head's
    lag in pursuit and shifts, and where the joint is out of the head's range."""
    keys = ("gaze_miss_median_deg", "gaze_miss_p90_deg")
    if not run.has_attention:
        return dict.fromkeys(keys, NAN)
    miss = gaze_miss_deg(run.robot, run.trajectory.angles, run.trajectory.attention_point, run.distance_m)
    return dict(zip(keys, (float(np.median(miss)), float(np.percentile(miss, 90)))))


def head_metrics(run: StimulusRun) -> dict[str, float]:
    """Head speed, deg/s: mean and 95th percentile."""
    head = run.robot.head
    speed = head_speed_dps(run.trajectory.angles[:, head], run.fps, run.robot.rest_pose[head])
    return {
        "head_speed_mean_dps": float(np.mean(speed)),
        "head_speed_p95_dps": float(np.percentile(speed, 95)),
    }


def limit_metrics(run: StimulusRun) -> dict[str, float]:
    """Share of frames at a velocity limit and at a joint-range limit, per joint group of
    the robot (``robot.groups``: Pepper's head, larm, rarm, trunk)."""
    robot, a = run.robot, run.trajectory.angles
    out = {}
    for g, cols in robot.groups.items():
        out[f"{g}_at_velocity_limit"] = float(
            np.mean(at_velocity_limit(robot, a, run.fps, cols, robot.rest_pose))
        )
        out[f"{g}_at_joint_limit"] = float(np.mean(at_joint_limit(robot, a, cols)))
    return out


def imitation_metrics(run: StimulusRun) -> dict[str, float]:
    """Imitation lag measured by cross-correlating the arm directions (frames, to a tenth:
    the configured ``delay_frames`` plus what the robot's limits add, up to about a frame
    where its arms move at their velocity limits or rest at a range end) and fidelity: the
    correlation of the robot's arm directions with the instructor's at that lag."""
    tr = run.trajectory
    keys = ("imitation_lag_frames", "imitation_delay_frames", "imitation_fidelity_r")
    if tr.fidelity is None:
        return dict.fromkeys(keys, NAN)
    hum, rob = arm_directions(run)
    lag, r = measured_lag(hum, rob, int(round(MAX_LAG_S * run.fps)) + tr.delay_frames)
    return dict(zip(keys, (lag, float(tr.delay_frames), r)))


def moving_share(
    positions: np.ndarray, joint: np.ndarray, fps: float, window_s: float = 0.3, fraction: float = 0.5
) -> float:
    """Share of frames whose attended joint moves at least ``fraction`` as fast as the
    fastest tracked joint (speeds averaged over ``window_s``): attention on the moving limbs."""
    from rlfd_study.engagement.gaze_controller import ema

    p = np.asarray(positions, dtype=float)
    speed = np.zeros(p.shape[:2])
    speed[1:] = np.linalg.norm(np.diff(p, axis=0), axis=-1) * fps
    speed = ema(speed, window_s, fps)
    j = np.asarray(joint)
    mine = speed[np.arange(len(j)), j]
    return float(np.mean(mine >= fraction * speed.max(axis=1)))


def share_metrics(run: StimulusRun) -> dict[str, float]:
    """Share of frames each tracked joint holds the attention (``share_<joint>``), and the
    share on a moving limb (:func:`moving_share`)."""
    tr = run.trajectory
    if not run.has_attention:
        return {"attention_on_moving": NAN}
    names = np.asarray(tr.attention_joint)
    out = {f"share_{j}": float(np.mean(names == j)) for j in tr.tracked}
    idx = [run.motion.skeleton.point_index(j) for j in tr.tracked]
    joint = np.array([tr.tracked.index(j) for j in tr.attention_joint])
    out["attention_on_moving"] = moving_share(run.human.positions[:, idx], joint, run.fps)
    return out


#: the QA table's columns, in order: append with :func:`register`
METRICS: list[Metric] = [
    attention_metrics,
    gaze_metrics,
    head_metrics,
    limit_metrics,
    imitation_metrics,
    share_metrics,
]


def register(metric: Metric) -> Metric:
    """Add a per-stimulus metric function to the QA table (usable as a decorator)."""
    if metric not in METRICS:
        METRICS.append(metric)
    return metric


def evaluate(run: StimulusRun, metrics: list[Metric] | None = None) -> dict[str, float]:
    """One QA row: every metric function's columns, in order."""
    out: dict[str, float] = {}
    for metric in METRICS if metrics is None else metrics:
        out.update(metric(run))
    return out


__all__ = [
    "StimulusRun",
    "METRICS",
    "register",
    "evaluate",
    "fixations",
    "switches_per_s",
    "head_speed_dps",
    "at_velocity_limit",
    "at_joint_limit",
    "measured_lag",
    "moving_share",
]
