"""Which stimuli a study needs, their blinded ids and the hash of their inputs.

pilot: ``pilot.mode`` at each ``pilot.delays`` for each ``pilot.skills``;
main: each ``main.modes`` x ``main.skills`` at ``main.delay``.

Two hashes per stimulus (both over canonical JSON, keys sorted):

* ``stimulus_id`` = first 12 hex digits of sha256 of the study seed and the stimulus's
  *config* inputs (phase, skill name and section, mode, delay, render and engagement
  sections). Workers see it in the video URL, so it reveals nothing; it needs no clip and
  no video (``counterbalance`` runs before ``render``), and a changed config section
  gives a new id, so a hosted URL never silently changes content.
* ``inputs_sha256`` = sha256 of those inputs plus the sha256 of every clip file and of the
  correspondence file in effect (bundled or configured), and the package version: what
  ``render`` compares to skip a finished stimulus.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

from rlfd_study.study.config import PHASES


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

    @property
    def file(self) -> str:
        """The blinded file name, relative to the output directory.

        Videos go into ``videos/`` (the folder to host at ``stimuli_base_url``), apart from
        ``stimuli.csv`` and ``assignments.csv``, which reveal the conditions."""
        return f"videos/{self.stimulus_id}.mp4"

    @property
    def key(self) -> str:
        """``phase:skill:mode:delay`` (for ``--only`` and messages; never shown to workers)."""
        return f"{self.phase}:{self.skill}:{self.mode}:{self.delay_s:g}"


def conditions(cfg) -> list[tuple[str, str, str, float]]:
    """``(phase, skill, mode, delay_s)`` of every stimulus, in plan order."""
    out: list[tuple[str, str, str, float]] = []
    if cfg.pilot is not None:
        out += [("pilot", s, cfg.pilot.mode, float(d)) for s in cfg.pilot.skills for d in cfg.pilot.delays]
    if cfg.main is not None:
        out += [("main", s, m, float(cfg.main.delay)) for m in cfg.main.modes for s in cfg.main.skills]
    return out


def config_inputs(cfg, phase: str, skill: str, mode: str, delay_s: float) -> dict:
    """The config sections a stimulus depends on (canonical, JSON-ready)."""
    assert phase in PHASES
    return {
        "phase": phase,
        "skill": skill,
        "skill_config": cfg.skills[skill].model_dump(mode="json"),
        "mode": mode,
        "delay_s": round(float(delay_s), 9),
        "render": cfg.render.model_dump(mode="json"),
        "engagement": cfg.engagement.model_dump(mode="json"),
        "seed": int(cfg.seed),
    }


def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def stimulus_id(cfg, phase: str, skill: str, mode: str, delay_s: float) -> str:
    """The blinded id: 12 hex digits of sha256(study seed + config inputs)."""
    return _digest({"study_seed": int(cfg.seed), "inputs": config_inputs(cfg, phase, skill, mode, delay_s)})[:12]


def _file_hashes(cfg, skill: str) -> dict:
    from rlfd_study.engagement.imitation import DEFAULT_CORRESPONDENCE
    from rlfd_study.study.skills import file_sha256, resolve_skill

    src = resolve_skill(cfg, skill)
    hashes = {p.name: file_sha256(p) for p in src.files}
    corr = cfg.engagement.correspondence  # the file in effect: an edit of the bundled one re-renders too
    path = cfg.resolve(corr) if corr else DEFAULT_CORRESPONDENCE
    if path.is_file():
        hashes["correspondence:" + path.name] = file_sha256(path)
    return hashes


def plan_study(cfg, *, hash_inputs: bool = True) -> list[Stimulus]:
    """Every stimulus of the study. ``hash_inputs=False`` plans without reading the clip
    files (ids and conditions only: what counterbalancing needs)."""
    from rlfd_study import __version__
    from rlfd_study.study.skills import resolve_skill

    files: dict[str, dict] = {}
    out = []
    for phase, skill, mode, delay in conditions(cfg):
        src = resolve_skill(cfg, skill, check_files=hash_inputs)
        inputs_sha = None
        if hash_inputs:
            if skill not in files:
                files[skill] = _file_hashes(cfg, skill)
            inputs_sha = _digest({"inputs": config_inputs(cfg, phase, skill, mode, delay),
                                  "files": files[skill], "version": __version__})
        out.append(Stimulus(phase, skill, mode, delay, int(cfg.seed),
                            stimulus_id(cfg, phase, skill, mode, delay), inputs_sha, src.label, src.stand_in))
    return out


def stimulus_index(plan: list[Stimulus]) -> dict[tuple[str, str, str, float], Stimulus]:
    """``(phase, skill, mode, delay_s)`` -> stimulus."""
    return {(s.phase, s.skill, s.mode, round(s.delay_s, 9)): s for s in plan}
