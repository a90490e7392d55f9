"""One study condition to one MP4: the study drives, :mod:`rlfd_study.render` draws.

A :class:`StimulusRequest` names what a clip shows (the skill, the mode, the delay and the
attention seed); :func:`render_stimulus` stages the skill's motion
(:func:`rlfd_study.study.skills.skill_staging`), computes Pepper's trajectory with the
study's settings (:func:`rlfd_study.study.trajectory.trajectory_settings`) and hands both
to :func:`rlfd_study.render.pipeline.render_clip` with the study's ``render`` section as
:class:`~rlfd_study.render.pipeline.RenderSettings`. :func:`render_instructor` is the same
clip without Pepper. The render modules are imported inside the functions (MuJoCo and
PyAV only when something is rendered).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from rlfd_study.choices import MODES
from rlfd_study.errors import InputError, unknown_name
from rlfd_study.study.config import StudyConfig

if TYPE_CHECKING:
    from rlfd_study.render.pipeline import RenderSettings, Staging, VideoInfo

Progress = Callable[[int, int], None]

#: the delay of a clip whose study has no main phase, as ``render-one`` renders it (``trace``
#: takes :data:`rlfd_study.study.config.DEFAULT_MAIN_DELAY_S` there instead)
NO_DELAY_S = 0.0


@dataclass(frozen=True)
class StimulusRequest:
    """What one robot clip of a study shows: ``skill`` in ``mode`` with the imitation delay
    ``delay_s`` and the attention ``seed`` (a planned stimulus carries the study seed)."""

    skill: str
    mode: str
    delay_s: float
    seed: int


def stimulus_request(
    cfg: StudyConfig,
    skill: str,
    mode: str,
    *,
    delay_s: float | None = None,
    seed: int | None = None,
    delay_without_main: float,
) -> StimulusRequest:
    """The request of a command's options (:func:`condition_delay`, :func:`condition_seed`)."""
    return StimulusRequest(
        skill,
        mode,
        condition_delay(cfg, delay_s, without_main=delay_without_main),
        condition_seed(cfg, seed),
    )


def condition_delay(cfg: StudyConfig, delay_s: float | None, *, without_main: float) -> float:
    """A command's ``--delay``, else the study's ``main.delay``, else ``without_main`` (a study
    without a main phase: :data:`NO_DELAY_S` for render-one, main's default for trace)."""
    if delay_s is None:
        from rlfd_study.study.pilot_delay import main_delay_s

        delay_s = main_delay_s(cfg) if cfg.main is not None else without_main
    return float(delay_s)


def condition_seed(cfg: StudyConfig, seed: int | None) -> int:
    """A command's ``--seed``, else the study seed (what every planned stimulus carries)."""
    return int(cfg.seed if seed is None else seed)


@dataclass(frozen=True)
class StimulusOverrides:
    """What a command may change of the study's ``render`` section for one clip: the
    ``camera``, the frame ``size`` (width, height) and the length in ``seconds``; for the
    robot clips also ``debug_overlay``."""

    camera: Any = None
    size: tuple[int, int] | None = None
    seconds: float | None = None
    debug_overlay: bool = False


def render_stimulus(
    cfg: StudyConfig,
    request: StimulusRequest,
    out: str | os.PathLike[str],
    *,
    overrides: StimulusOverrides = StimulusOverrides(),
    progress: Progress | None = None,
    review_dir: str | os.PathLike[str] | None = None,
) -> VideoInfo:
    """Render one study condition (``request``) to ``out`` (its scene and contact sheet into
    ``review_dir``, default beside it).

    ``overrides`` change ``cfg.render`` for this clip. The clip comes from
    :func:`rlfd_study.study.skills.skill_staging` and the robot's behaviour from
    :func:`rlfd_study.engagement.modes.robot_trajectory`.
    """
    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.render.pipeline import render_clip
    from rlfd_study.study.trajectory import trajectory_settings

    _check_condition(cfg, request)
    motion, settings, staging = _skill_clip(cfg, request.skill, overrides)
    keep = bool(overrides.debug_overlay or cfg.render.debug_overlay)
    trajectory = robot_trajectory(
        motion,
        request.mode,
        trajectory_settings(
            cfg, request.skill, delay_s=request.delay_s, seed=request.seed, keep_particles=keep
        ),
    )
    settings = replace(settings, debug_overlay=keep)
    return render_clip(motion, trajectory, out, settings, staging, progress=progress, review_dir=review_dir)


def render_instructor(
    cfg: StudyConfig,
    skill: str,
    out: str | os.PathLike[str],
    *,
    overrides: StimulusOverrides = StimulusOverrides(),
    progress: Progress | None = None,
    review_dir: str | os.PathLike[str] | None = None,
) -> VideoInfo:
    """The instructor-alone clip of ``skill``: the motion, stage, camera fit and length of the
    skill's robot videos (``overrides.camera``, ``size`` and ``seconds`` as for
    :func:`render_stimulus`), without Pepper."""
    from rlfd_study.render.pipeline import render_clip

    _check_skill(cfg, skill)
    motion, settings, staging = _skill_clip(cfg, skill, overrides)
    return render_clip(
        motion,
        None,
        out,
        settings,
        replace(staging, include_robot=False),
        progress=progress,
        review_dir=review_dir,
    )


def _check_skill(cfg: StudyConfig, skill: str) -> None:
    if skill not in cfg.skills:
        raise unknown_name("skill", skill, cfg.skills, field="skill")


def _check_condition(cfg: StudyConfig, request: StimulusRequest) -> None:
    """A skill of the study, a known mode and a delay of zero or more."""
    _check_skill(cfg, request.skill)
    if request.mode not in MODES:
        raise InputError(f"unknown mode {request.mode!r}; expected one of {', '.join(MODES)}", field="mode")
    if request.delay_s < 0:
        raise InputError(f"the delay must be zero or positive, got {request.delay_s}", field="delay")


def _checked_size(r: Any, size: tuple[int, int] | None, seconds: float | None) -> tuple[int, int]:
    """The frame size (``size`` or the config's), after checking it and ``seconds``."""
    width, height = size if size is not None else (r.width, r.height)
    if width <= 0 or height <= 0 or width % 2 or height % 2:
        raise InputError(
            f"width and height must be positive even numbers, got {width}x{height}", field="size"
        )
    if seconds is not None and seconds <= 0:
        raise InputError(f"seconds must be positive, got {seconds}", field="seconds")
    return width, height


def _config_settings(r: Any, width: int, height: int) -> RenderSettings:
    """The :class:`RenderSettings` of a study's ``render`` section at this frame size (no
    debug overlay: the robot clips switch it on where asked)."""
    from rlfd_study.render.pipeline import RenderSettings

    return RenderSettings(
        width=width,
        height=height,
        fps=float(r.fps),
        crf=r.crf,
        antialias=r.antialias,
        shadow_size=r.shadow_size,
    )


def _skill_clip(
    cfg: StudyConfig, skill: str, overrides: StimulusOverrides
) -> tuple[Any, RenderSettings, Staging]:
    """The staged motion of ``skill`` (loops, support), its render settings and its staging
    (the skill's camera, the study's distance and robot, the default actors with the support)."""
    from rlfd_study.render.pipeline import Staging, default_actors
    from rlfd_study.robot.registry import load_robot
    from rlfd_study.study.skills import skill_camera, skill_staging

    r = cfg.render
    width, height = _checked_size(r, overrides.size, overrides.seconds)
    seconds = overrides.seconds
    staged = skill_staging(cfg, skill, seconds=None if seconds is None else float(seconds))
    motion = staged.motion
    robot = load_robot(cfg.robot_ref())
    staging = Staging(
        camera=skill_camera(cfg, skill) if overrides.camera is None else overrides.camera,
        distance_m=float(r.distance_m),
        actors=default_actors(motion, float(r.distance_m), support=staged.support, robot=robot),
        robot=robot,
    )
    return motion, _config_settings(r, width, height), staging
