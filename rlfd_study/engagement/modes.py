"""The one controller: the robot's joint targets per frame for any study mode.

* ``N``  - no cue: the robot stands still (its rest pose) and looks at the instructor's face:
  ``engagement.n_mode_head: still`` (default) turns the head to the face of the first frame
  and holds it there, as the paper words N ("remains stationary without any body
  movements", gaze "not affected by the demonstrator's body movements"); ``face`` tracks it.
* ``A``  - attention: gaze from Instant attention, body still.
* ``I``  - imitation: every joint of the correspondence (head included) from Approximate
  imitation, delayed.
* ``AI`` - both: gaze from attention; arms and torso from imitation (delayed).

In A and AI the gaze controller (:mod:`.gaze_controller`, ``engagement.gaze``) attends the
joint whose smoothed cloud (Algorithm 1's sigma) is largest, with hysteresis and a minimum
fixation, and moves the head there with gaze shifts and pursuit;
``engagement.gaze.controller: paper`` (part of ``engagement.preset: paper``) sends the
filter's per-frame argmax straight to the (rate-limited) head instead. ``attention_joint`` / ``attention_point`` are
what the robot attends (after the controller), ``filter_joint`` the filter's raw argmax.

The instructor's face is the middle of the head bone (between the end of ``upperneck`` and
the top of the head), about eye height. The robot (``TrajectorySettings.robot``) stands at
``(distance_m, 0, 0)`` facing -x (``Robot.base_pose``).
A delay that is not a whole number of frames is an error (see
:func:`rlfd_study.engagement.imitation.delay_frames`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from rlfd_study.choices import CUE_LETTER, MODES
from rlfd_study.engagement import imitation as imit
from rlfd_study.engagement.attention import UNIT_SCALE, AttentionTrace, instant_attention
from rlfd_study.engagement.body_clearance import clear_of_body
from rlfd_study.engagement.settings import DEFAULT_ENGAGEMENT, EngagementSettings
from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion
from rlfd_study.robot.model import Robot
from rlfd_study.robot.registry import load_robot


@dataclass(frozen=True)
class RobotTrajectory:
    """The robot's joint targets (T, n_joints) in ``robot.joint_names`` order and what attention did."""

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
    filter_joint: Sequence[str | None] | None = None  # Algorithm 1's argmax per frame (None: no attention)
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
class TrajectorySettings:
    """What the robot's trajectory depends on besides the clip and the mode.

    ``fps`` None: the motion's own rate; ``engagement`` None: the defaults; ``tracked``
    empty: every named point of the skeleton (:func:`default_tracked`); ``keep_particles``
    keeps every cloud for the debug overlay (large: see :attr:`RobotTrajectory.particles`);
    ``robot``: who moves (default: the registry's default robot, what a study names
    without a ``robot:`` key). A study's settings for a skill:
    :func:`rlfd_study.study.trajectory.trajectory_settings`."""

    delay_s: float = 0.0
    fps: float | None = None
    engagement: EngagementSettings | None = None
    tracked: Sequence[str] = ()
    seed: int = 0
    distance_m: float = 2.0
    keep_particles: bool = False
    robot: Robot = field(default_factory=load_robot)


DEFAULT_TRAJECTORY = TrajectorySettings()


@dataclass(frozen=True)
class _Stage:
    """Who, where it stands and the frame rate: what every gaze computation needs."""

    robot: Robot
    base_pos: np.ndarray
    base_yaw: float
    fps: float


def robot_trajectory(
    motion: Motion, mode: str, settings: TrajectorySettings = DEFAULT_TRAJECTORY
) -> RobotTrajectory:
    """The robot's trajectory for ``motion`` (already at the render rate ``settings.fps``) in ``mode``."""
    if mode not in MODES:
        raise InputError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}", field="mode")
    eng = settings.engagement or DEFAULT_ENGAGEMENT
    fps = float(motion.fps if settings.fps is None else settings.fps)
    if abs(fps - motion.fps) > 1e-6:
        motion = motion.resample(fps)
    delay = imit.delay_frames(settings.delay_s, fps)
    tracked = check_tracked(motion, list(settings.tracked or []))
    human = imit.HumanPose.of(motion, eng.imitation.style)
    robot = settings.robot
    stage = _Stage(robot, *robot.base_pose(settings.distance_m), fps)
    angles, fid = _body(motion, mode, human, settings.delay_s, stage, eng)
    n = motion.n_frames
    nan_point, nan_sigma = np.full((n, 3), np.nan), np.full((n, len(tracked)), np.nan)
    no_attention = RobotTrajectory(
        angles, [None] * n, nan_point, nan_sigma, tracked, None, mode, delay, None, fid
    )
    if CUE_LETTER["attention"] not in mode:
        return no_attention
    return _with_attention(no_attention, motion, human.positions, settings, stage, eng)


def _body(
    motion: Motion, mode: str, human: imit.HumanPose, delay_s: float, stage: _Stage, eng: EngagementSettings
) -> tuple[np.ndarray, dict[str, float] | None]:
    """The joint targets before attention (T, n_joints) and the imitation fidelity (None without
    imitation): imitated in I and AI, the rest pose otherwise, the head on the face in N."""
    from rlfd_study.engagement.gaze import gaze_trajectory

    robot, n = stage.robot, motion.n_frames
    angles, fid = np.tile(robot.rest_pose, (n, 1)), None
    if CUE_LETTER["imitation"] in mode:
        angles = imit.imitate(robot, motion, eng.imitation, delay_s=delay_s, fps=stage.fps, human=human)
        fid = imit.fidelity(robot, angles, human, imit.delay_frames(delay_s, stage.fps))
    if mode == "N":
        face = face_point(human.positions, motion)  # world FK of every node (never mirrored)
        if eng.n_mode_head == "still":  # the face where it is when the demonstration starts
            face = np.repeat(face[:1], n, axis=0)
        head = robot.head
        angles[:, head] = gaze_trajectory(
            robot, face, None, stage.base_pos, stage.base_yaw, stage.fps, start=robot.rest_pose[head]
        )
    return angles, fid


def _with_attention(
    still: RobotTrajectory,
    motion: Motion,
    positions: np.ndarray,
    settings: TrajectorySettings,
    stage: _Stage,
    eng: EngagementSettings,
) -> RobotTrajectory:
    """``still`` (the trajectory without attention) with Algorithm 1 over its tracked joints
    and the head on what the robot attends; the body is the imitated one in AI."""
    tracked = still.tracked
    tracked_pos = positions[:, [motion.skeleton.point_index(j) for j in tracked]]
    trace = instant_attention(
        tracked_pos, tracked, eng.filters, seed=settings.seed, keep_particles=settings.keep_particles
    )
    angles = still.angles
    body = angles if CUE_LETTER["imitation"] in still.mode else None
    joint, point, target, angles[:, stage.robot.head] = _attended_gaze(trace, tracked_pos, body, stage, eng)
    if body is not None and eng.imitation.body_clearance:  # the attending head moved: keep the hands off it
        angles = clear_of_body(stage.robot, angles, stage.fps, hold=still.delay_frames)
    return replace(
        still,
        angles=angles,
        attention_joint=[tracked[j] for j in joint],
        attention_point=point,
        sigma=trace.sigma,
        particles=trace.particles,
        switches=int(np.count_nonzero(joint[1:] != joint[:-1])),
        filter_joint=trace.joint_names,
        filter_switches=trace.switches,
        gaze_target=target,
    )


def _attended_gaze(
    trace: AttentionTrace,
    tracked_pos: np.ndarray,
    body: np.ndarray | None,
    stage: _Stage,
    eng: EngagementSettings,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What the robot attends (joint per frame, its point), the gaze target and the head (T, 2).

    ``body`` is the imitated trajectory in AI (its torso moves the neck), None in A.
    """
    from rlfd_study.engagement.gaze import gaze_angles, gaze_trajectory
    from rlfd_study.engagement.gaze_controller import compensated_head_motion, head_motion, select_attention

    robot, pos, yaw, fps, g = stage.robot, stage.base_pos, stage.base_yaw, stage.fps, eng.gaze
    start = robot.rest_pose[robot.head]
    if g.controller == "paper":
        joint, point = trace.joint, trace.point
        target = gaze_angles(robot, point, body, pos, yaw)
        return joint, point, target, gaze_trajectory(robot, point, body, pos, yaw, fps, start=start)
    sel = select_attention(trace.sigma, tracked_pos, fps, g, scale=UNIT_SCALE[eng.filters.length_unit])
    point = tracked_pos[np.arange(len(tracked_pos)), sel.joint]
    target = gaze_angles(robot, point, body, pos, yaw)
    if body is None:
        return sel.joint, point, target, head_motion(target, sel.shifts, fps, g, start=start, robot=robot)
    # the imitated torso moves the neck: pursue in the torso-at-rest frame, counter-rotate the rest
    still = gaze_angles(robot, point, None, pos, yaw, clamp=False)
    moving = gaze_angles(robot, point, body, pos, yaw, clamp=False)
    head = compensated_head_motion(still, moving, sel.shifts, fps, g, start=start, robot=robot)
    return sel.joint, point, target, head


__all__ = ["RobotTrajectory", "TrajectorySettings", "robot_trajectory", "default_tracked"]
