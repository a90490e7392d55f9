"""``rlfd-study trace``: what the robot does, frame by frame, as a CSV researchers can report.

The first line is a comment naming the engagement preset the trace ran with
(``# rlfd-study trace: engagement.preset=natural``; read with ``comment="#"`` in pandas),
then one row per output frame: ``frame,time_s,mode,attention_joint,attention_x,attention_y,
attention_z,filter_joint,sigma_<joint>...,<the robot's joints>`` (radians, metres, world
frame; attention and sigma columns are empty in modes without attention).
``attention_joint`` and ``attention_x/y/z`` are what the robot attends (after the gaze
controller: the joint its gaze is on); ``filter_joint`` is Algorithm 1's own per-frame
choice (the largest cloud). With ``engagement.gaze.controller: paper`` (and so with
``engagement.preset: paper``, or ``--preset paper``) the two are the same. The file is written to
a temporary name beside the target and renamed.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional, cast

import typer

from rlfd_study.choices import CUE_LETTER, EngagementPreset, GazeController, Mode
from rlfd_study.cliutil import OUTPUT_METAVAR, App, AsfOption, OutAlias, example, output_file
from rlfd_study.errors import InputError, unknown_name

if TYPE_CHECKING:
    from rlfd_study.engagement.modes import TrajectorySettings
    from rlfd_study.engagement.settings import EngagementSettings
    from rlfd_study.mocap.motion import Motion

app = App(help="Engagement cues: trace what Pepper does for a clip.")


def _parse_tracked(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise InputError(
            "expected a comma-separated list of joints, e.g. lwrist,rwrist,head", field="--tracked"
        )
    return names


def _fmt(x: float) -> str:
    return "" if x != x else f"{x:.6g}"  # NaN -> empty


def write_trace(path: Path, traj, fps: float, joint_names, preset: str) -> None:
    """Write a :class:`RobotTrajectory` as the trace CSV (atomic); ``joint_names``: the
    robot's, in the order of the trajectory's angle columns; the ``preset`` it ran with on
    the first (comment) line."""
    from rlfd_study.fileio import atomic_path

    header = [
        "frame",
        "time_s",
        "mode",
        "attention_joint",
        *(f"attention_{c}" for c in "xyz"),
        "filter_joint",
    ]
    header += [f"sigma_{j}" for j in traj.tracked] + list(joint_names)

    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        fh.write(f"# rlfd-study trace: engagement.preset={preset}\n")
        w = csv.writer(fh)
        w.writerow(header)
        for t in range(traj.angles.shape[0]):
            joint = traj.attention_joint[t]
            row = [str(t), f"{t / fps:.6f}", traj.mode, joint or ""]
            row += [_fmt(v) for v in traj.attention_point[t]]
            row.append((traj.filter_joint[t] or "") if traj.filter_joint is not None else "")
            row += [_fmt(v) for v in traj.sigma[t]]
            row += [f"{v:.6f}" for v in traj.angles[t]]
            w.writerow(row)


# the trace options (help as `rlfd-study trace -h` shows it)
_Study = Annotated[Optional[Path], typer.Argument(metavar="STUDY", help="study YAML (with --skill)")]
_Skill = Annotated[Optional[str], typer.Option("--skill", help="skill of the study to trace")]
_Mocap = Annotated[
    Optional[Path], typer.Option("--mocap", help="a motion file (AMC, BVH) instead of a study")
]
_Tracked = Annotated[
    Optional[str],
    typer.Option(
        "--tracked", help="comma-separated joints for attention (default: the skill's, else every joint)"
    ),
]
_Mode = Annotated[Mode, typer.Option("--mode", help="engagement cues to trace")]
_Delay = Annotated[
    Optional[float],
    typer.Option("--delay", help="imitation delay in seconds (default: the study's main.delay, else 1.0)"),
]
_Fps = Annotated[
    Optional[float],
    typer.Option("--fps", help="output frame rate (default: the study's render.fps, else 30)"),
]
_Seed = Annotated[
    Optional[int], typer.Option("--seed", help="attention seed (default: the study's seed, else 0)")
]
_Start = Annotated[
    Optional[float], typer.Option("--start", help="first second (of the skill's motion or of the file)")
]
_End = Annotated[Optional[float], typer.Option("--end", help="last second of the clip (exclusive)")]
_Output = Annotated[
    Optional[Path],
    typer.Option("--output", "-o", metavar=OUTPUT_METAVAR, help="trace CSV to write (required)"),
]
_Preset = Annotated[
    Optional[EngagementPreset],
    typer.Option(
        "--preset",
        help="override engagement.preset (paper = every deviation from the paper literal at once)",
    ),
]
_Gaze = Annotated[
    Optional[GazeController],
    typer.Option(
        "--gaze",
        help="override engagement.gaze.controller "
        "(paper = the filter's argmax straight to the head, for comparison)",
    ),
]


@app.command(
    epilog=example(
        "rlfd-study trace configs/smoke.yaml --skill wave --mode AI --output /tmp/trace/wave_AI.csv",
        "rlfd-study trace --mocap my_clip.bvh --tracked lwrist,rwrist,head --mode A --output trace.csv",
    )
)
def trace(
    study: _Study = None,
    skill: _Skill = None,
    mocap: _Mocap = None,
    asf: AsfOption = None,
    tracked: _Tracked = None,
    mode: _Mode = ...,  # type: ignore[assignment]  # required (typer reads ... as no default)
    delay: _Delay = None,
    fps: _Fps = None,
    seed: _Seed = None,
    start: _Start = None,
    end: _End = None,
    output: _Output = None,
    out: OutAlias = None,
    preset: _Preset = None,
    gaze: _Gaze = None,
) -> None:
    """Write the per-frame trace of the robot's attention and joint targets for one clip and mode."""
    from rlfd_study.engagement.modes import robot_trajectory

    out = output_file(output, out, example="trace.csv")
    src = _source(study, skill, mocap, asf, _Given(tracked, delay, fps, seed, preset))
    if src.motion.rescale_note:
        typer.echo(src.motion.rescale_note, err=True)
    settings = _with_gaze(src.settings, gaze)
    fps = cast(float, settings.fps)  # _source gives the frame rate (and the engagement settings)
    traj = robot_trajectory(_clipped(src.motion, start, end, fps), mode, settings)
    from rlfd_study.engagement.settings import DEFAULT_ENGAGEMENT

    preset = (settings.engagement or DEFAULT_ENGAGEMENT).preset
    write_trace(out, traj, fps, settings.robot.joint_names, preset)
    _echo_summary(out, traj, settings)


@dataclass(frozen=True)
class _Given:
    """The trace options that default from the study (None: not given on the command line)."""

    tracked: str | None  # comma-separated, parsed after the motion loads (errors in that order)
    delay: float | None
    fps: float | None
    seed: int | None
    preset: EngagementPreset | None


@dataclass(frozen=True)
class _Source:
    """The motion to trace and the trajectory settings resolved from the study or the defaults."""

    motion: Motion
    settings: TrajectorySettings


def _source(
    study: Path | None, skill: str | None, mocap: Path | None, asf: Path | None, given: _Given
) -> _Source:
    """The study's skill or the motion file, whichever was given (exactly one must be)."""
    if (study is None) == (mocap is None):
        raise InputError("give either STUDY.yaml with --skill, or --mocap FILE", field="--mocap")
    if given.fps is not None and not 0 < given.fps < float("inf"):
        raise InputError(f"frame rate must be positive, got {given.fps}", field="--fps")
    return (
        _from_study(study, skill, given)
        if study is not None
        else _from_file(cast(Path, mocap), asf, skill, given)
    )


def _from_study(study: Path, skill: str | None, given: _Given) -> _Source:
    """The skill's motion, with the study's fps, tracked joints, seed, main.delay and engagement."""
    from rlfd_study.study.config import DEFAULT_MAIN_DELAY_S, load_study
    from rlfd_study.study.skills import skill_motion
    from rlfd_study.study.stimulus import condition_delay, condition_seed
    from rlfd_study.study.trajectory import trajectory_settings

    cfg = load_study(study)
    if skill is None:
        raise InputError(
            f"--skill must name a skill of the study ({', '.join(cfg.skills)})",
            file=study,
            field="--skill",
        )
    if skill not in cfg.skills:
        raise unknown_name("skill", skill, cfg.skills, file=study, field="--skill")
    if given.fps is not None and given.fps != cfg.render.fps:
        cfg = cfg.model_copy(update={"render": cfg.render.model_copy(update={"fps": given.fps})})
    if given.preset is not None:
        cfg = cfg.model_copy(update={"engagement": cfg.engagement.with_preset(given.preset)})
    motion = skill_motion(cfg, skill)
    tracked = _parse_tracked(given.tracked)
    delay = condition_delay(cfg, given.delay, without_main=DEFAULT_MAIN_DELAY_S)
    settings = trajectory_settings(cfg, skill, delay_s=delay, seed=condition_seed(cfg, given.seed))
    return _Source(motion, replace(settings, tracked=tracked) if tracked else settings)


def _from_file(mocap: Path, asf: Path | None, skill: str | None, given: _Given) -> _Source:
    """A motion file with the command-line settings, else 30 fps, every joint, seed 0, 1 s delay,
    the engagement defaults under ``--preset`` (natural)."""
    from rlfd_study.engagement.modes import TrajectorySettings
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.study.config import DEFAULT_FPS, DEFAULT_MAIN_DELAY_S, DEFAULT_SEED, EngagementConfig
    from rlfd_study.study.trajectory import engagement_settings

    if skill is not None:
        raise InputError("--skill needs a study YAML", field="--skill")
    motion = load_motion(mocap, asf)
    settings = TrajectorySettings(
        delay_s=DEFAULT_MAIN_DELAY_S if given.delay is None else given.delay,
        fps=DEFAULT_FPS if given.fps is None else given.fps,
        engagement=engagement_settings(EngagementConfig().with_preset(given.preset or "natural")),
        tracked=_parse_tracked(given.tracked) or [],
        seed=DEFAULT_SEED if given.seed is None else given.seed,
    )
    return _Source(motion, settings)


def _with_gaze(settings: TrajectorySettings, gaze: GazeController | None) -> TrajectorySettings:
    """``settings`` with ``--gaze`` as engagement.gaze.controller, when given."""
    if gaze is None:
        return settings
    eng = cast("EngagementSettings", settings.engagement)
    return replace(settings, engagement=replace(eng, gaze=replace(eng.gaze, controller=gaze)))


def _clipped(motion: Motion, start: float | None, end: float | None, fps: float) -> Motion:
    """The clip from ``--start`` to ``--end`` at the trace's frame rate."""
    if start is not None or end is not None:
        motion = motion.clip_seconds(start, end)
    return motion.resample(fps)


def _echo_summary(out: Path, traj, settings: TrajectorySettings) -> None:
    """What was written, how attention moved and how closely the robot imitated."""
    from collections import Counter

    mode, fps, engagement = traj.mode, settings.fps, cast("EngagementSettings", settings.engagement)
    delay_note = f", imitation delay {traj.delay_frames} frames" if CUE_LETTER["imitation"] in mode else ""
    typer.echo(f"wrote {out}: {traj.angles.shape[0]} frames at {fps:g} fps, mode {mode}{delay_note}")
    if traj.switches is not None:
        top = Counter(traj.attention_joint).most_common(3)
        share = ", ".join(f"{j} {c / len(traj.attention_joint):.0%}" for j, c in top)
        typer.echo(
            f"attention: {traj.switches} switches over {len(traj.tracked)} tracked joints "
            f"(the filter's own choice: {traj.filter_switches}); most attended: {share}"
        )
    if traj.fidelity is not None:
        f = traj.fidelity
        typer.echo(
            f"imitation fidelity ({engagement.imitation.method}, {engagement.imitation.style}): "
            f"upper arm {f['upper_arm']:.1f} deg, forearm {f['forearm']:.1f} deg, mean {f['mean']:.1f} deg"
        )
