"""Keep the imitated arms out of the robot's own body (pure numpy).

Algorithm 2 maps each human joint rotation to the robot's joints without looking at the
robot's shape: a boxer's guard, arms folded in front of the chest, puts Pepper's forearms
through its chest tablet. :func:`clear_of_body` rolls such an arm outward at the shoulder by
the smallest extra roll that takes it out of the body (:func:`needed_move`: every frame at
once, coarse steps then bisection), spreads that roll over the neighbouring frames so it rises
and falls smoothly (ramps of at most :data:`SPEED_FRACTION` of the joint's velocity limit,
corners rounded over :data:`ROUND_S`: :func:`smooth_cover`), then clamps and rate-limits like
the rest of the imitation. Of the single-joint moves that clear an arm (shoulder roll outward,
shoulder pitch, the elbow opened, or per run of frames whichever turns the arm least) the
roll keeps the imitation fidelity highest on the study clips, so it is the one used. The
geometry is the robot's own MJCF (:mod:`rlfd_study.robot.body_geoms`, the geoms QA's
``arm_in_body`` counts). A departure from the paper (docs/DEVIATIONS.md):
``engagement.imitation_body_clearance``.
"""

from __future__ import annotations

import numpy as np

from rlfd_study.robot.body_geoms import DEPTH_M, arm_body_geoms, arm_depth
from rlfd_study.robot.model import Robot

#: how far an arm may sink into the body and count as clear (m): half of what QA counts
ALLOWED_DEPTH_M = DEPTH_M / 2
#: the coarse and the fine step of the search along one joint (rad)
COARSE_STEP, FINE_STEP = np.radians(8.0), np.radians(1.0)
#: a move rises and falls at most this fraction of the joint's velocity limit
SPEED_FRACTION = 0.25
#: the corners of a move's ramps are rounded over this long (s)
ROUND_S = 0.2
#: passes of search and rate limit (a pass leaves an arm inside only where the rate limit lagged)
PASSES = 3


def outward_sign(robot: Robot, side: str) -> float:
    """+1 or -1: the sign of a shoulder-roll change that takes ``side``'s elbow away from the
    body's midline (read from the robot's FK at its rest pose)."""
    roll = robot.arms[side][1]
    pose = np.tile(robot.rest_pose, (2, 1))
    pose[1, roll] += 1e-3
    rot, pos = robot.kinematics.torso_transform(pose)
    elbow = getattr(robot.kinematics.fk(pose), f"{side.lower()}_elbow")
    lateral = np.abs(np.einsum("nji,nj->ni", rot, elbow - pos)[:, 1])
    return 1.0 if lateral[1] > lateral[0] else -1.0


def needed_move(robot: Robot, side: str, angles: np.ndarray, joint: int, sign: float) -> np.ndarray:
    """(T,) the smallest change (rad, >= 0) of ``joint`` in direction ``sign`` that takes
    ``side``'s arm out of the body at each frame of ``angles`` (T, n_joints), to
    :data:`FINE_STEP`: 0 where it is clear, NaN where nothing within the joint's range clears.

    Coarse steps first, each measuring only the frames still inside, then bisection between
    the last change inside and the first clear one."""
    geoms = arm_body_geoms(robot)
    span = robot.upper[joint] - angles[:, joint] if sign > 0 else angles[:, joint] - robot.lower[joint]
    room = np.clip(span, 0.0, None)

    def clear(frames: np.ndarray, change: np.ndarray) -> np.ndarray:
        poses = angles[frames].copy()
        poses[:, joint] += sign * change
        return arm_depth(geoms, side, poses) <= ALLOWED_DEPTH_M

    lo = np.zeros(len(angles))
    hi = np.where(arm_depth(geoms, side, angles) > ALLOWED_DEPTH_M, np.nan, 0.0)
    todo = np.flatnonzero(np.isnan(hi))
    while len(todo):
        change = np.minimum(lo[todo] + COARSE_STEP, room[todo])
        done = clear(todo, change)
        hi[todo[done]] = change[done]
        lo[todo[~done]] = change[~done]
        todo = todo[~done & (change < room[todo])]
    todo = np.flatnonzero(hi - lo > FINE_STEP)  # NaN (never clear) compares False
    while len(todo):
        mid = 0.5 * (lo[todo] + hi[todo])
        done = clear(todo, mid)
        hi[todo[done]], lo[todo[~done]] = mid[done], mid[~done]
        todo = todo[hi[todo] - lo[todo] > FINE_STEP]
    return hi


def smooth_cover(need: np.ndarray, step: float, round_frames: int) -> np.ndarray:
    """(T,) a series at least ``need`` (T,) everywhere whose per-frame change is at most ``step``,
    its corners rounded by a moving mean over ``round_frames`` (odd; a max filter first keeps it above)."""
    from scipy.ndimage import maximum_filter1d, uniform_filter1d

    idx = step * np.arange(len(need))
    down = np.maximum.accumulate(need + idx) - idx  # ramps down after each need
    up = np.maximum.accumulate((need - idx)[::-1])[::-1] + idx  # and up before it
    cover = np.maximum(need, np.maximum(down, up))
    if round_frames > 1:
        cover = maximum_filter1d(cover, round_frames, mode="nearest")
        cover = np.maximum(need, uniform_filter1d(cover, round_frames, mode="nearest"))
    return np.where(cover > 1e-12, cover, 0.0)  # no round-off where nothing is needed


def clear_of_body(robot: Robot, angles: np.ndarray, fps: float, hold: int = 0) -> np.ndarray:
    """``angles`` (T, n_joints) with every arm that would be inside the robot's body rolled
    outward at the shoulder just enough to clear it, smoothly (:func:`smooth_cover`), within
    the joint ranges and velocity limits (the first frame as the start). Where no roll within
    the range clears a frame the arm is left as it is there; the first ``hold`` frames (the
    rest pose while an imitation's buffer fills) are left as they are."""
    out = np.array(angles, dtype=float)
    round_frames = 2 * int(round(ROUND_S * fps / 2)) + 1  # odd: a centred window
    for _ in range(PASSES):
        moved = False
        for side, chain in robot.arms.items():
            if not chain:
                continue
            roll, sign = chain[1], outward_sign(robot, side)
            need = np.nan_to_num(needed_move(robot, side, out, roll, sign))
            need[:hold] = 0.0
            if need.any():
                extra = smooth_cover(need, SPEED_FRACTION * robot.velocity[roll] / fps, round_frames)
                extra[:hold] = 0.0
                out[:, roll] += sign * extra
                moved = True
        if not moved:
            break
        out = robot.clamp(robot.rate_limit(robot.clamp(out), fps))
    return out
