"""Which stimuli a study needs, their blinded ids and the hash of their inputs.

pilot: ``pilot.mode`` at each ``pilot.delays`` for each ``pilot.skills``;
main: each ``main.modes`` x ``main.skills`` at ``main.delay`` (``from_pilot``: the pilot's best,
:mod:`rlfd_study.study.pilot_delay`; the main phase is left out until the pilot is analysed); and, with
``survey.instructor_first`` (default), one instructor-alone video per (phase, skill)
(``role="instructor"``, ``mode=""``: the same staging and length as that skill's robot
videos, without the robot), which each session plays before the robot video.

Two hashes per stimulus (both over canonical JSON, keys sorted):

* ``stimulus_id`` = first 12 hex digits of sha256 of the study's blinding secret (see
  :mod:`rlfd_study.study.blinding`; none when planned without one), the study seed and the stimulus's
  *config* inputs (phase, skill name and section, mode, delay, render and engagement
  sections, and the robot when it is not the default one). Workers see it in the video
  URL, so it reveals nothing; it needs no clip and no video (``counterbalance`` runs
  before ``render``), and a changed config section
  gives a new id, so a hosted URL never silently changes content.
* ``inputs_sha256`` = sha256 of those inputs plus the sha256 of every clip file and of the
  correspondence file in effect (the robot's own or configured), and the package version: what
  ``render`` compares to skip a finished stimulus.
* ``content_sha256`` = the same hash without the phase: what decides the video's frames. Two
  stimuli with one content hash (the pilot's boxing I at 1.0 s and the main study's, or a
  skill's instructor-alone clip in both phases) are the same video byte for byte, so ``render``
  renders it once and gives each its own blinded id (:mod:`rlfd_study.study.shared_videos`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING

from rlfd_study.choices import PHASES
from rlfd_study.study.assignments import Condition
from rlfd_study.study.pilot_delay import main_delay_s, pilot_pending

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig


@dataclass(frozen=True)
class Stimulus:
    """One video of the study."""

    phase: str
    skill: str
    mode: str
    delay_s: float
    seed: int
    stimulus_id: str
    inputs_sha256: str | None = None  # None when planned without the clip files
    label: str = ""  # clip label (stand-ins say so)
    stand_in: str | None = None
    role: str = "robot"  # "robot" or "instructor" (the instructor alone, no robot)
    clip: str = ""  # catalog trial id, or the motion file as the YAML names it
    content_sha256: str | None = None  # inputs_sha256 without the phase (None without the clip files)

    @property
    def file(self) -> str:
        """The blinded file name, relative to the output directory.

        Videos go into ``videos/`` (the folder to host at ``stimuli_base_url``), apart from
        ``stimuli.csv`` and ``assignments.csv``, which reveal the conditions."""
        return f"videos/{self.stimulus_id}.mp4"

    @property
    def key(self) -> str:
        """``phase:skill:mode:delay`` (``phase:skill:instructor`` for an instructor clip; for
        ``--only`` and messages; never shown to workers)."""
        if self.role == INSTRUCTOR:
            return f"{self.phase}:{self.skill}:{INSTRUCTOR}"
        return f"{self.phase}:{self.skill}:{self.mode}:{self.delay_s:g}"


#: the folder of a study's review files (contact sheets, scene MJCF): they show the condition, so
#: they stay out of ``videos/``, the folder that is uploaded
REVIEW_DIR = "review"

ROBOT, INSTRUCTOR = "robot", "instructor"
ROLES = (ROBOT, INSTRUCTOR)


@dataclass(frozen=True)
class Shown:
    """What one video shows, before it has an id: the condition and whether the robot is in it."""

    phase: str
    skill: str
    mode: str  # "" for an instructor clip
    delay_s: float
    role: str = ROBOT


def instructor_first(cfg: StudyConfig) -> bool:
    """Whether the study has instructor-alone clips (``survey.instructor_first``, default true)."""
    return bool(getattr(cfg.survey, "instructor_first", True))


def conditions(cfg: StudyConfig) -> list[tuple[str, str, str, float]]:
    """``(phase, skill, mode, delay_s)`` of every stimulus, in plan order."""
    out: list[tuple[str, str, str, float]] = []
    if cfg.pilot is not None:
        out += [("pilot", s, cfg.pilot.mode, float(d)) for s in cfg.pilot.skills for d in cfg.pilot.delays]
    if cfg.main is not None and pilot_pending(cfg) is None:  # from_pilot: none before the pilot's analysis
        delay = main_delay_s(cfg)
        out += [("main", s, m, delay) for m in cfg.main.modes for s in cfg.main.skills]
    return out


def config_inputs(cfg: StudyConfig, shown: Shown) -> dict:
    """The config sections a stimulus depends on (canonical, JSON-ready)."""
    assert shown.phase in PHASES and shown.role in ROLES
    from rlfd_study.robot.registry import DEFAULT_ROBOT

    extra = {} if shown.role == ROBOT else {"role": shown.role}  # robot ids stay what they were
    if cfg.robot != DEFAULT_ROBOT:  # ids of studies of the default robot stay what they were
        extra["robot"] = cfg.robot
    return {
        **extra,
        "phase": shown.phase,
        "skill": shown.skill,
        "skill_config": cfg.skills[shown.skill].model_dump(mode="json"),
        "mode": shown.mode,
        "delay_s": round(float(shown.delay_s), 9),
        "render": cfg.render.model_dump(mode="json"),
        # the instructor alone does not depend on how the robot attends or imitates
        # the effective settings: preset: paper and the same settings spelled out hash alike
        **({"engagement": _effective_engagement(cfg)} if shown.role == ROBOT else {}),
        "seed": int(cfg.seed),
    }


def _effective_engagement(cfg) -> dict:
    """The engagement section the robot runs (the preset expanded, its name left out)."""
    return cfg.engagement.effective().model_dump(mode="json", exclude={"preset"})


def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def stimulus_id(cfg: StudyConfig, shown: Shown, secret: str | None = None) -> str:
    """The blinded id: 12 hex digits of sha256(secret + study seed + config inputs).

    Without the study's ``secret`` anyone holding the YAML could recompute which id is
    which condition; ``secret=None`` (tests, pure planning) leaves the salt out."""
    salt = {} if secret is None else {"secret": str(secret)}
    return _digest({**salt, "study_seed": int(cfg.seed), "inputs": config_inputs(cfg, shown)})[:12]


def _file_hashes(cfg: StudyConfig, skill: str) -> dict:
    from rlfd_study.robot.registry import is_robot_folder, load_robot
    from rlfd_study.study.skills import file_sha256, resolve_skill

    src = resolve_skill(cfg, skill)
    hashes = {p.name: file_sha256(p) for p in src.files}
    robot = load_robot(cfg.robot_ref())
    if is_robot_folder(cfg.robot):  # a lab's robot folder: an edit of its files re-renders
        folder = robot.files[1].parent  # files: its MJCF or URDF, robot.yaml, then the URDF's meshes
        for f in robot.files:
            inside = f.is_relative_to(folder) and f.parent != folder  # a mesh in a subfolder
            hashes[f"robot:{f.relative_to(folder).as_posix() if inside else f.name}"] = file_sha256(f)
    corr = cfg.engagement.correspondence  # the file in effect: an edit of the bundled one re-renders too
    path = cfg.resolve(corr) if corr else robot.correspondence
    if path.is_file():
        # a robot's own file is keyed "<robot>_correspondence.yaml", the name Pepper's had before
        # each robot got its own folder: the inputs hashes (render's resume) of existing studies hold
        name = path.name if corr else f"{robot.name}_{path.name}"
        hashes["correspondence:" + name] = file_sha256(path)
    return hashes


def instructor_conditions(cfg: StudyConfig) -> list[tuple[str, str]]:
    """``(phase, skill)`` of every instructor-alone clip, in plan order (none when
    ``survey.instructor_first`` is false)."""
    if not instructor_first(cfg):
        return []
    out: list[tuple[str, str]] = []
    for phase in PHASES:
        sec = getattr(cfg, phase)
        if sec is not None and (phase != "main" or pilot_pending(cfg) is None):
            out += [(phase, s) for s in sec.skills]
    return out


def plan_study(cfg: StudyConfig, *, hash_inputs: bool = True, secret: str | None = None) -> list[Stimulus]:
    """Every stimulus of the study: robot videos, then instructor clips. ``hash_inputs=False``
    plans without reading the clip files (ids and conditions only: what counterbalancing
    needs); ``secret`` is the study's blinding secret (:func:`blinding.study_secret`)."""
    todo = [Shown(p, sk, m, d) for p, sk, m, d in conditions(cfg)]
    todo += [Shown(p, sk, "", 0.0, INSTRUCTOR) for p, sk in instructor_conditions(cfg)]
    files: dict[str, dict] = {}  # skill -> its file hashes, read once
    return [_stimulus(cfg, shown, hash_inputs, secret, files) for shown in todo]


def _stimulus(
    cfg: StudyConfig, shown: Shown, hash_inputs: bool, secret: str | None, files: dict[str, dict]
) -> Stimulus:
    """One planned video: its blinded id, the hash of its inputs (when ``hash_inputs``)
    and its clip as the study names it."""
    from rlfd_study import __version__
    from rlfd_study.study.skills import resolve_skill

    src = resolve_skill(cfg, shown.skill, check_files=hash_inputs)
    inputs_sha = content_sha = None
    if hash_inputs:
        if shown.skill not in files:
            files[shown.skill] = _file_hashes(cfg, shown.skill)
        inputs = config_inputs(cfg, shown)
        inputs_sha = _digest({"inputs": inputs, "files": files[shown.skill], "version": __version__})
        content = {k: v for k, v in inputs.items() if k != "phase"}  # the frames never depend on it
        content_sha = _digest({"content": content, "files": files[shown.skill], "version": __version__})
    sk = cfg.skills[shown.skill]
    clip = str(sk.clip) if sk.clip and not sk.file else str(sk.file or "")
    return Stimulus(
        shown.phase,
        shown.skill,
        shown.mode,
        shown.delay_s,
        int(cfg.seed),
        stimulus_id(cfg, shown, secret),
        inputs_sha,
        src.label,
        src.stand_in,
        shown.role,
        clip,
        content_sha,
    )


def stimulus_index(plan: list[Stimulus]) -> dict[Condition, Stimulus]:
    """:class:`~rlfd_study.study.assignments.Condition` -> robot stimulus (instructor clips
    are left out): the one condition lookup of the package."""
    return {Condition.of(s.phase, s.skill, s.mode, s.delay_s): s for s in plan if s.role == ROBOT}


def instructor_ids(plan: list[Stimulus]) -> dict[tuple[str, str], str]:
    """``(phase, skill)`` -> stimulus id of that skill's instructor-alone clip."""
    return {(s.phase, s.skill): s.stimulus_id for s in plan if s.role == INSTRUCTOR}
