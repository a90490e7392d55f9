"""The checks of a study that look outside its YAML: the clips exist in the mocap directory
(and their ranges fit), the correspondence file exists, and the participant counts can be
counterbalanced. :func:`validate_study` runs them after :func:`~rlfd_study.study.config.load_study`
(the schema and the cross-field checks that need no file), every problem at once."""

from __future__ import annotations

import os
from pathlib import Path

from rlfd_study.choices import PHASES
from rlfd_study.errors import InputError, Problem
from rlfd_study.study.config import StudyConfig, load_study


def _inside(path: Path, dirs: list[Path]) -> bool:
    real = path.resolve()
    return any(real == d.resolve() or d.resolve() in real.parents for d in dirs)


def input_problems(cfg: StudyConfig) -> list[Problem]:
    """Problems with the files a study reads: every skill's clip must be in the mocap dir
    (a ``file:``/``asf:`` outside it only with ``mocap.allow_outside_dir``), and a configured
    correspondence file must exist."""
    from rlfd_study.study.skills import resolve_skill

    problems: list[Problem] = []
    dirs = cfg.mocap_dirs()
    for name, sk in cfg.skills.items():
        outside = [
            key
            for key in ("file", "asf")
            if getattr(sk, key)
            and not _inside(dirs[0] / getattr(sk, key), dirs)
            and not any(_inside(d / getattr(sk, key), [d]) for d in dirs)
        ]
        if outside and not cfg.mocap.allow_outside_dir:
            for key in outside:
                problems.append(
                    cfg.problem(
                        f"{getattr(sk, key)!r} is outside the MoCap folder {dirs[0]}; move the file there, or set "
                        "mocap.allow_outside_dir: true to allow it",
                        "skills",
                        name,
                        key,
                    )
                )
            continue
        try:
            resolve_skill(cfg, name, check_files=True)
        except InputError as exc:
            problems.extend(exc.problems)
        except OSError as exc:  # a path the file system refuses (too long with the folder before it)
            problems.append(_unreadable(cfg, name, exc))
    from rlfd_study.robot.folder import folder_problems
    from rlfd_study.robot.registry import is_robot_folder

    if is_robot_folder(cfg.robot):
        problems.extend(folder_problems(Path(cfg.robot_ref())))
    corr = cfg.engagement.correspondence
    if corr and not cfg.resolve(corr).is_file():
        problems.append(
            cfg.problem(
                f"correspondence file not found: {cfg.resolve(corr)} (paths are relative to the "
                "study file; leave it out for the robot's own correspondence.yaml)",
                "engagement",
                "correspondence",
            )
        )
    return problems


def _unreadable(cfg: StudyConfig, skill: str, exc: OSError) -> Problem:
    """The problem of a skill's clip path the operating system refuses."""
    sk = cfg.skills[skill]
    key = "file" if sk.file else "clip"
    return cfg.problem(f"cannot read the clip: {exc.strerror or exc}", "skills", skill, key)


def range_problems(cfg: StudyConfig) -> list[Problem]:
    """Problems of each skill's range against its clip (reads the clips): ``frames`` past
    the clip's last frame, ``start_s``/``end_s`` past the end of the range, and anything
    else building the skill's motion refuses. Run after :func:`input_problems` is clean."""
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.study.skills import resolve_skill, skill_motion

    problems: list[Problem] = []
    for name, sk in cfg.skills.items():
        try:
            src = resolve_skill(cfg, name, check_files=True)
            motion = load_motion(src.motion_path, src.skeleton_path, fps=src.fps)  # None: the file's rate
            n = motion.n_frames
            if src.frames is not None:
                first, last = src.frames
                if last > n:
                    problems.append(
                        cfg.problem(
                            f"frame range [{first}, {last}] runs past the clip's last frame "
                            f"({src.motion_path.name} has {n} frames)",
                            "skills",
                            name,
                            "frames" if sk.frames else "clip",
                        )
                    )
                n = max(0, min(last, n) - first + 1)
            length = n / motion.fps
            if sk.end_s is not None and sk.end_s > length + 1e-9:
                problems.append(
                    cfg.problem(
                        f"end_s {sk.end_s:g} s is past the end of the clip's range ({length:.2f} s)",
                        "skills",
                        name,
                        "end_s",
                    )
                )
            skill_motion(cfg, name)
        except InputError as exc:
            problems.extend(exc.problems)
        except OSError as exc:
            problems.append(_unreadable(cfg, name, exc))
    return problems


def design_problems(cfg: StudyConfig) -> list[Problem]:
    """Problems with the counterbalanced design: structure and participant counts."""
    from rlfd_study.study.counterbalance import design_for_phase

    problems: list[Problem] = []
    for phase in PHASES:
        if getattr(cfg, phase) is None:
            continue
        try:
            design_for_phase(cfg, phase)
        except InputError as exc:
            problems.extend(exc.problems)
    return problems


def validate_study(path: str | os.PathLike[str]) -> list[Problem]:
    """Every problem of a study file, at once: schema, cross-field, clips, design."""
    try:
        cfg = load_study(path)
    except InputError as exc:
        return list(exc.problems)
    files = input_problems(cfg)
    return files + (range_problems(cfg) if not files else []) + design_problems(cfg)


def assumed_lines(cfg: StudyConfig) -> list[str]:
    """One line per phase the YAML leaves out, saying which of the paper's phases was assumed
    and how to leave it out instead (a study of other skills that has one named boxing
    would otherwise get the paper's pilot without a word)."""
    lines = []
    for phase in cfg.defaulted_phases():
        sec = getattr(cfg, phase)
        if sec is None:
            continue
        if phase == "pilot":
            what = (
                f"{sec.mode}-mode, {', '.join(sec.skills)}, delays "
                f"{', '.join(f'{d:g}' for d in sec.delays)} s, {sec.participants} participants"
            )
        else:
            what = f"modes {', '.join(sec.modes)}, {', '.join(sec.skills)}, {sec.participants} participants"
        lines.append(
            f"{phase}: not in the YAML, so the paper's {phase} is assumed ({what}); "
            f"write `{phase}: null` to leave it out"
        )
    return lines
