"""The one controller: Pepper's joint targets per frame for any study mode.

* ``N``  - no cue: the robot stands still (StandInit) and looks at the instructor's face.
* ``A``  - attention: gaze from Instant attention, body still.
* ``I``  - imitation: every joint of the correspondence (head included) from Approximate
  imitation, delayed.
* ``AI`` - both: gaze from attention; arms and torso from imitation (delayed).

In A and AI, Algorithm 1 chooses what is attended and the gaze controller
(:mod:`.gaze_controller`, ``engagement.gaze``) turns its per-frame choice into fixations,
gaze shifts and pursuit; ``engagement.gaze.controller: paper`` sends the filter's argmax
straight to the (rate-limited) head instead. ``attention_joint`` / ``attention_point`` are
what the robot attends (after the controller), ``filter_joint`` the filter's raw argmax.

The instructor's face is the middle of the head bone (between the end of ``upperneck`` and
the top of the head), about eye height. Pepper stands at ``(distance_m, 0, 0)`` facing -x.
A delay that is not a whole number of frames is an error (see
:func:`rlfd_study.engagement.imitation.delay_frames`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rlfd_study.engagement import imitation as imit
from rlfd_study.engagement.attention import UNIT_SCALE, AttentionTrace, instant_attention
from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion
from rlfd_study.robot.joints import JOINT_NAMES, STAND_INIT
from rlfd_study.robot.pepper import base_pose
from rlfd_study.study.config import CUE_LETTER, MODES, EngagementConfig


@dataclass(frozen=True)
class RobotTrajectory:
    """Pepper's joint targets (T, 15) in JOINT_NAMES order and what attention did."""

    angles: np.ndarray
    attention_joint: list[str | None]
    attention_point: np.ndarray  # (T, 3) world metres, NaN without attention
    sigma: np.ndarray  # (T, n_tracked), NaN without attention
    tracked: list[str]
    particles: np.ndarray | None = None  # (T, n_tracked, M, 3) float32 world metres, only with
    # keep_particles=True (debug overlay; about 220 MB for 40 s x 31 joints x 500 particles)
    mode: str = "N"
    delay_frames: int = 0
    switches: int | None = None  # of the attended joint (after the controller)
    fidelity: dict[str, float] | None = None
    filter_joint: list[str | None] | None = None  # Algorithm 1's argmax per frame (None: no attention)
    filter_switches: int | None = None
    gaze_target: np.ndarray | None = None  # (T, 2) HeadYaw/HeadPitch aimed at the attended joint


def default_tracked(motion: Motion) -> list[str]:
    """Every named point of the skeleton (CMU: the 30 bone ends and the root)."""
    sk = motion.skeleton
    names = sk.canonical_points or sk.points
    return sorted(names, key=lambda n: names[n])


def check_tracked(motion: Motion, tracked: list[str]) -> list[str]:
    """The tracked joint names, each known to the skeleton (InputError otherwise)."""
    if not tracked:
        return default_tracked(motion)
    for name in tracked:
        try:
            motion.skeleton.point_index(name)
        except InputError as exc:
            raise InputError(str(exc.problems[0].message), field="tracked") from None
    if len(set(tracked)) != len(tracked):
        raise InputError(f"a tracked joint is listed twice: {tracked}", field="tracked")
    return list(tracked)


def face_point(positions: np.ndarray, motion: Motion) -> np.ndarray:
    """The instructor's face (T, 3): midway along the head bone."""
    sk = motion.skeleton
    try:
        a, b = sk.point_index("upperneck"), sk.point_index("head")
    except InputError:
        raise InputError("the skeleton has no head/upperneck points to look at", field="mode") from None
    return 0.5 * (positions[:, a] + positions[:, b])


@dataclass(frozen=True)
class _Stage:
    """Where Pepper stands and the frame rate: what every gaze computation needs."""

    base_pos: np.ndarray
    base_yaw: float
    fps: float


def robot_trajectory(
    motion: Motion,
    mode: str,
    *,
    delay_s: float = 0.0,
    fps: float | None = None,
    engagement: EngagementConfig | None = None,
    tracked: list[str] | None = None,
    seed: int = 0,
    distance_m: float = 2.0,
    keep_particles: bool = False,
) -> RobotTrajectory:
    """Pepper's trajectory for ``motion`` (already at the render rate ``fps``) in ``mode``."""
    from rlfd_study.engagement.gaze import HEAD, gaze_trajectory

    if mode not in MODES:
        raise InputError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}", field="mode")
    eng = engagement or EngagementConfig()
    fps = float(motion.fps if fps is None else fps)
    if abs(fps - motion.fps) > 1e-6:
        motion = motion.resample(fps)
    delay = imit.delay_frames(delay_s, fps)
    tracked = check_tracked(motion, list(tracked or []))
    n = motion.n_frames
    human = imit.HumanPose.of(motion, eng.imitation_style)
    positions = human.positions  # world FK of every node (never mirrored)

    angles = np.tile(STAND_INIT, (n, 1))
    fid = None
    imitates = CUE_LETTER["imitation"] in mode
    if imitates:
        angles = _imitated(motion, human, delay_s, fps, eng)
        fid = imit.fidelity(angles, human, delay)
    if mode == "N":
        face = face_point(positions, motion)
        angles[:, HEAD] = gaze_trajectory(face, None, *base_pose(distance_m), fps, start=STAND_INIT[HEAD])
    nan_point, nan_sigma = np.full((n, 3), np.nan), np.full((n, len(tracked)), np.nan)
    no_attention = RobotTrajectory(
        angles, [None] * n, nan_point, nan_sigma, tracked, None, mode, delay, None, fid
    )
    if CUE_LETTER["attention"] not in mode:
        return no_attention
    tracked_pos = positions[:, [motion.skeleton.point_index(j) for j in tracked]]
    trace = _attention(tracked_pos, tracked, eng, seed=seed, keep_particles=keep_particles)
    body = angles if imitates else None
    stage = _Stage(*base_pose(distance_m), fps)
    joint, point, target, angles[:, HEAD] = _attended_gaze(trace, tracked_pos, body, stage, eng)
    return replace(
        no_attention,
        attention_joint=[tracked[j] for j in joint],
        attention_point=point,
        sigma=trace.sigma,
        particles=trace.particles,
        switches=int(np.count_nonzero(joint[1:] != joint[:-1])),
        filter_joint=trace.joint_names,
        filter_switches=trace.switches,
        gaze_target=target,
    )


def _attention(
    tracked_pos: np.ndarray, tracked: list[str], eng: EngagementConfig, *, seed: int, keep_particles: bool
) -> AttentionTrace:
    """Algorithm 1 (Instant attention) over the tracked joints' world positions (T, n_tracked, 3)."""
    return instant_attention(
        tracked_pos,
        tracked,
        particles=eng.particles,
        alpha=eng.alpha,
        sigma_init=eng.sigma_init,
        length_unit=eng.length_unit,
        seed=seed,
        noise=eng.noise,
        measure=eng.measure,
        keep_particles=keep_particles,
    )


def _imitated(
    motion: Motion, human: imit.HumanPose, delay_s: float, fps: float, eng: EngagementConfig
) -> np.ndarray:
    """Every joint of the correspondence from Approximate imitation, delayed (T, 15)."""
    return imit.imitate(
        motion,
        delay_s=delay_s,
        fps=fps,
        method=eng.imitation_method,
        style=eng.imitation_style,
        correspondence=eng.correspondence,
        human=human,
        torso_reference=eng.imitation_torso_reference,
        elbow_yaw_hold=eng.imitation_elbow_yaw_hold,
    )


def _attended_gaze(
    trace: AttentionTrace,
    tracked_pos: np.ndarray,
    body: np.ndarray | None,
    stage: _Stage,
    eng: EngagementConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What the robot attends (joint per frame, its point), the gaze target and the head (T, 2).

    ``body`` is the imitated trajectory in AI (its torso moves the neck), None in A.
    """
    from rlfd_study.engagement.gaze import HEAD, gaze_angles, gaze_trajectory
    from rlfd_study.engagement.gaze_controller import compensated_head_motion, head_motion, select_attention

    pos, yaw, fps, g, start = stage.base_pos, stage.base_yaw, stage.fps, eng.gaze, STAND_INIT[HEAD]
    if g.controller == "paper":
        joint, point = trace.joint, trace.point
        target = gaze_angles(point, body, pos, yaw)
        return joint, point, target, gaze_trajectory(point, body, pos, yaw, fps, start=start)
    sel = select_attention(trace.sigma, tracked_pos, fps, g, scale=UNIT_SCALE[eng.length_unit])
    point = tracked_pos[np.arange(len(tracked_pos)), sel.joint]
    target = gaze_angles(point, body, pos, yaw)
    if body is None:
        return sel.joint, point, target, head_motion(target, sel.shifts, fps, g, start=start)
    # the imitated torso moves the neck: pursue in the torso-at-rest frame, counter-rotate the rest
    still = gaze_angles(point, None, pos, yaw, clamp=False)
    moving = gaze_angles(point, body, pos, yaw, clamp=False)
    return sel.joint, point, target, compensated_head_motion(still, moving, sel.shifts, fps, g, start=start)


__all__ = ["RobotTrajectory", "robot_trajectory", "default_tracked", "JOINT_NAMES"]
