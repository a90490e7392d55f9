"""A study skill to the motion the renderer plays: clip lookup, range, repeat, rate, length.

:func:`resolve_skill` finds a skill's files (a catalog trial, or an explicit ``file`` with
its ``asf``) in the mocap directory (``$RLFD_MOCAP_DIR`` or ``mocap.dir``) and says whether
the clip is a stand-in; :func:`skill_motion` loads it and applies, in this order: the
source frame range (``frames``, else the catalog's), ``start_s``/``end_s`` (seconds into
that range), resampling to ``render.fps``, ``repeat``, and the cut to ``render.seconds``.
A stand-in is always labelled (:attr:`SkillSource.stand_in`): the catalog marks its own
stand-ins, a clip used for another skill than its own is one, and ``stand_in:`` in the
study labels any other.
"""

from __future__ import annotations

import functools
import hashlib
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rlfd_study.errors import InputError, unknown_name

if TYPE_CHECKING:
    from rlfd_study.mocap.motion import Motion
    from rlfd_study.render.support import Prop
    from rlfd_study.study.config import StudyConfig

FETCH = "`rlfd-study mocap fetch`"


@dataclass(frozen=True)
class SkillSource:
    """Where a skill's motion comes from, and how to label it."""

    skill: str
    motion_path: Path
    skeleton_path: Path | None
    frames: tuple[int, int] | None  # 1-based inclusive source frames, or None (whole file)
    fps: float | None  # source rate of an AMC file (BVH files carry their own)
    trial: str | None  # catalog trial id
    label: str  # e.g. "13_17 boxing", "124_01 Baseball Pitch [stand-in for frisbee]"
    stand_in: str | None  # the stand-in label, None for the real skill

    @property
    def files(self) -> tuple[Path, ...]:
        return (self.motion_path,) + (() if self.skeleton_path is None else (self.skeleton_path,))


@functools.lru_cache(maxsize=8)
def _catalog(path: str, mtime: float):
    from rlfd_study.mocap.catalog import load_catalog

    return load_catalog(path)


def catalog_path(cfg: StudyConfig) -> Path:
    """``mocap.catalog`` made absolute against the YAML file, else the bundled catalog."""
    from rlfd_study.data import CATALOG

    return cfg.resolve(cfg.mocap.catalog) if cfg.mocap.catalog else CATALOG


def catalog_for(cfg: StudyConfig):
    """The study's clip catalog (``mocap.catalog``, relative to the YAML file; default: bundled)."""
    path = catalog_path(cfg)
    if not path.is_file():
        raise InputError(f"clip catalog not found: {path}", **cfg.where("mocap", "catalog"))
    return _catalog(str(path), path.stat().st_mtime)


def _missing(cfg: StudyConfig, skill: str, key: str, path: Path, what: str) -> InputError:
    """A skill's file is not there: fetch it when the catalog lists it (always for ``clip:``),
    else the nearest names in the searched folders (:func:`rlfd_study.mocap.lookup.typo_hint`)."""
    from rlfd_study.mocap.lookup import typo_hint

    hint = None
    if key != "clip":
        try:
            catalog_files = catalog_for(cfg).files
        except InputError:  # an unreadable catalog is reported by itself; it lists nothing here
            catalog_files = {}
        hint = typo_hint(path.name, cfg.mocap_dirs(), catalog_files)
    if hint is None:
        hint = f"download it with {FETCH} (or set RLFD_MOCAP_DIR to a folder holding it)"
    return InputError(
        f"{what} {path.name} not found in {path.parent}; {hint}", **cfg.where("skills", skill, key)
    )


def _resolves(clip, mocap_dir: Path) -> bool:
    try:
        clip.resolve(mocap_dir)
    except InputError:
        return False
    return True


def resolve_skill(cfg: StudyConfig, skill: str, *, check_files: bool = True) -> SkillSource:
    """The files and label of ``skill``; a missing clip is one InputError naming the file
    and the fetch command (with the study file's line)."""
    if skill not in cfg.skills:
        raise unknown_name("skill", skill, cfg.skills, field="skill")
    sk = cfg.skills[skill]
    clip = _catalog_clip(cfg, skill, sk) if sk.clip else None
    if sk.file:
        key = "file"
        motion, skel = _file_paths(cfg, sk)
        frames, fps = sk.frames, None
    else:
        assert clip is not None
        key = "clip"
        motion, skel = _clip_paths(cfg, skill, clip, check_files)
        frames = sk.frames if sk.frames is not None else clip.frames
        fps = clip.fps
    if check_files:
        if not motion.is_file():
            raise _missing(cfg, skill, key, motion, "motion clip")
        if skel is not None and not skel.is_file():
            raise _missing(cfg, skill, "asf" if sk.asf else key, skel, "ASF skeleton")
    label, stand_in = _label(skill, sk, clip)
    return SkillSource(
        skill,
        motion,
        skel,
        frames,
        fps if motion.suffix.lower() == ".amc" else None,
        None if clip is None else clip.trial_id,
        label,
        stand_in,
    )


def _catalog_clip(cfg: StudyConfig, skill: str, sk):
    """The catalog entry the skill's ``clip:`` names (an InputError when the catalog lacks it)."""
    catalog = catalog_for(cfg)
    clip = catalog.clips.get(str(sk.clip))
    if clip is None:
        raise InputError(
            f"clip {sk.clip!r} is not in the catalog {catalog.path} (it lists {', '.join(catalog.clips)}); "
            f"add it there, or give the motion with file: (and asf:)",
            **cfg.where("skills", skill, "clip"),
        )
    return clip


def _file_paths(cfg: StudyConfig, sk) -> tuple[Path, Path | None]:
    """A ``file:`` skill's motion and skeleton, in the first MoCap directory that has the file
    (an AMC without ``asf:`` uses its subject's ASF)."""
    dirs = cfg.mocap_dirs()
    mdir = next((d for d in dirs if (d / sk.file).is_file()), dirs[0])
    motion = mdir / sk.file
    skel = None if sk.asf is None else mdir / sk.asf
    if motion.suffix.lower() == ".amc" and skel is None:
        from rlfd_study.mocap.load import subject_asf

        skel = subject_asf(motion)
    return motion, skel


def _clip_paths(cfg: StudyConfig, skill: str, clip, check_files: bool) -> tuple[Path, Path | None]:
    """A catalog clip's motion and skeleton; with ``check_files``, the candidate present in a
    MoCap directory, or an InputError naming the first missing file and how to fetch it."""
    dirs = cfg.mocap_dirs()
    mdir = dirs[0]
    if not check_files:
        return mdir / clip.motion, None if clip.skeleton is None else mdir / clip.skeleton
    try:
        mdir = next((d for d in dirs if _resolves(clip, d)), mdir)
        return clip.resolve(mdir)
    except InputError:
        first = clip.candidates[0]
        for name, what in ((first.motion, "motion clip"), (first.skeleton, "ASF skeleton")):
            if name and not (mdir / name).is_file():
                raise _missing(cfg, skill, "clip", mdir / name, f"{what} of {clip.label}:") from None
        raise


def _label(skill: str, sk, clip) -> tuple[str, str | None]:
    """How manifests name the skill's clip, and its stand-in note (catalog clips of another
    skill are stand-ins unless the study says otherwise)."""
    stand_in = sk.stand_in
    if clip is not None:
        label = clip.label
        if stand_in is None and (clip.stand_in_for or clip.skill != skill):
            stand_in = f"STAND-IN for {skill}: {clip.trial_id} {clip.description}".rstrip()
    else:
        label = Path(sk.file).name
    if stand_in and "stand-in" not in label.lower():
        label = f"{label} [{stand_in}]"
    return label, stand_in


def skill_label(cfg: StudyConfig, skill: str) -> str:
    """How manifests and previews name a skill's clip (stand-ins say so)."""
    return resolve_skill(cfg, skill, check_files=False).label


@dataclass(frozen=True)
class SkillStaging:
    """A skill's motion as the renderer plays it, and how it got there.

    ``clip``: one play of the source range at the render rate (the reference for the seam
    measure); ``motion``: after repeat/loop, in-place staging, settling on its support and
    the cut; ``seams``: frames where a repeat starts (cross-faded over ``blend`` frames);
    ``support``: the prop under a lying or seated performer (None: the floor);
    ``notes``: what was guessed (the loop points, the auto support)."""

    skill: str
    clip: Motion
    motion: Motion
    seams: tuple[int, ...]
    blend: int
    support: Prop | None
    notes: tuple[str, ...]
    played_s: float  # after repeat / loop, before the cut

    @property
    def clip_s(self) -> float:
        return float(self.clip.duration)

    @property
    def duration_s(self) -> float:
        return float(self.motion.duration)


def _clip_motion(cfg: StudyConfig, skill: str):
    """One play of the skill's source range (frames, start_s/end_s) at ``render.fps``."""
    from rlfd_study.mocap.load import load_motion

    src = resolve_skill(cfg, skill)
    sk = cfg.skills[skill]
    kwargs: dict[str, Any] = {} if src.fps is None else {"fps": src.fps}
    kwargs.update({k: v for k, v in (("up", sk.up), ("scale", sk.scale)) if v is not None})  # BVH overrides
    motion = load_motion(src.motion_path, src.skeleton_path, **kwargs)
    if src.frames is not None:
        first, last = src.frames
        if first > motion.n_frames:
            raise InputError(
                f"frame range starts at {first} but {src.motion_path.name} has {motion.n_frames} frames",
                **cfg.where("skills", skill, "frames" if sk.frames else "clip"),
            )
        motion = motion.clip_frames(first - 1, min(last, motion.n_frames))
    if sk.start_s > 0 or sk.end_s is not None:
        _check_seconds_range(cfg, skill, motion)
        motion = motion.clip_seconds(sk.start_s, sk.end_s)
    return motion.resample(cfg.render.fps)


def _check_seconds_range(cfg: StudyConfig, skill: str, motion) -> None:
    """``start_s``/``end_s`` must keep at least one frame of the range (the frame times
    ``clip_seconds`` keeps), else an InputError at the study's field, not the clip's."""
    sk = cfg.skills[skill]
    first = motion.frame_at(sk.start_s)
    stop = motion.n_frames if sk.end_s is None else min(motion.frame_at(sk.end_s), motion.n_frames)
    last_s = (motion.n_frames - 1) / motion.fps
    if first >= motion.n_frames:
        raise InputError(
            f"start_s {sk.start_s:g} s is past the clip's last frame (at {last_s:.3f} s of a "
            f"{motion.duration:.2f} s range)",
            **cfg.where("skills", skill, "start_s"),
        )
    if stop <= first:
        raise InputError(
            f"end_s {sk.end_s:g} s keeps no frame after start_s {sk.start_s:g} s (frames are "
            f"1/{motion.fps:g} s apart)",
            **cfg.where("skills", skill, "end_s"),
        )


def _range_field(sk) -> str:
    """The setting that shaped a skill's source range (for a message about its length)."""
    if sk.end_s is not None:
        return "end_s"
    if sk.start_s > 0:
        return "start_s"
    return "frames" if sk.frames else ("clip" if sk.clip else "file")


def skill_support(cfg: StudyConfig, skill: str, motion):
    """The prop under the skill's performer: the study's box, the automatic one, or None."""
    from rlfd_study.render.support import Prop, auto_support

    spec = cfg.skills[skill].support
    if spec == "none":
        return None
    if spec == "auto":
        return auto_support(motion)
    return Prop(spec.pos, spec.size, why="from the study YAML")


def skill_staging(cfg: StudyConfig, skill: str, *, seconds: float | None = None) -> SkillStaging:
    """Load, range, resample, repeat or loop (seamless, :mod:`rlfd_study.mocap.loop`), stage
    in place, settle on the support (:mod:`rlfd_study.render.support`), cut.

    ``render.equal_length`` loops a clip shorter than ``seconds`` (default
    ``render.seconds``) to exactly that length; ``seconds`` cuts to that length, and without
    ``equal_length`` a value longer than the played motion leaves it whole."""
    from rlfd_study.mocap.loop import LoopStyle, loop_motion, stage_in_place
    from rlfd_study.render.support import settle

    sk = cfg.skills[skill]
    clip = _clip_motion(cfg, skill)
    fps = float(cfg.render.fps)
    rescaled = clip.notes.rescaled if clip.notes is not None else None
    notes: list[str] = [] if rescaled is None else [rescaled.reason]  # a figure scaled to a stature
    style = LoopStyle(
        blend_s=sk.blend_s, in_place=sk.in_place, radius_m=sk.area_m, max_heading_deg=sk.max_heading_deg
    )
    target = None
    length = cfg.render.seconds if seconds is None else seconds
    if length is not None and not length * fps >= 1:
        where = cfg.where("render", "seconds") if seconds is None else {"field": "--seconds"}
        raise InputError(f"{length:g} s is less than one frame at {fps:g} fps", **where)
    if (
        cfg.render.equal_length and length is not None
    ):  # an override (render-one --seconds) loops that far too
        target = int(round(length * fps))
    if (sk.repeat > 1 or (target is not None and target > clip.n_frames)) and clip.n_frames < 2:
        why = "repeat" if sk.repeat > 1 else "render.equal_length"
        raise InputError(
            f"the range is {clip.n_frames} frame at {fps:g} fps; {why} loops it, and a loop needs at least 2 frames",
            **cfg.where("skills", skill, _range_field(sk)),
        )
    loop = None
    if sk.repeat > 1:  # `repeat` plays long: the cross-faded seams do not shorten it
        loop = loop_motion(clip, n_frames=sk.repeat * clip.n_frames, style=style)
    if target is not None and target > (clip.n_frames if loop is None else loop.motion.n_frames):
        loop = loop_motion(clip, n_frames=target, style=style)
    if loop is not None:
        motion, seams, blend = loop.motion, loop.seams, loop.blend
        notes.extend(loop.notes)
    else:
        motion, seams, blend = clip, (), 0
    played_s = motion.duration
    if sk.in_place:
        motion = stage_in_place(motion, radius_m=sk.area_m, max_heading_deg=sk.max_heading_deg)
    support = skill_support(cfg, skill, motion)
    if support is not None and support.why:
        notes.append(f"support {support.why}")
    motion = settle(motion, [] if support is None else [support])
    seconds = cfg.render.seconds if seconds is None else seconds
    if seconds is not None and seconds < motion.duration:
        motion = motion.clip_seconds(0.0, seconds)
        seams = tuple(s for s in seams if s < motion.n_frames)
    return SkillStaging(skill, clip, motion, tuple(seams), blend, support, tuple(notes), played_s)


def skill_motion(cfg: StudyConfig, skill: str, *, seconds: float | None = None):
    """The skill's :class:`~rlfd_study.mocap.motion.Motion` at ``cfg.render.fps``, as
    :func:`skill_staging` stages it."""
    return skill_staging(cfg, skill, seconds=seconds).motion


def skill_camera(cfg: StudyConfig, skill: str):
    """The camera preset (or custom camera) of ``skill``: its own ``camera`` or ``render.camera``."""
    sk = cfg.skills[skill]
    return cfg.render.camera if sk.camera is None else sk.camera


def duration_lines(cfg: StudyConfig) -> list[str]:
    """One line per skill: the clip's length after its range, repeat/loop and the cut,
    what was looped or guessed (for ``rlfd-study validate``)."""
    out: list[str] = []
    lengths: set[float] = set()
    for name in cfg.skills:
        st = skill_staging(cfg, name)
        sk = cfg.skills[name]
        how = []
        if sk.repeat > 1:
            how.append(f"repeat {sk.repeat} = {sk.repeat * st.clip_s:.1f} s")
        if st.seams:
            how.append(
                f"looped, {len(st.seams)} seam{'s' * (len(st.seams) > 1)} cross-faded {st.blend / st.clip.fps:.2f} s"
            )
        if st.played_s > st.duration_s + 1e-9:
            how.append(f"cut from {st.played_s:.1f} s")
        line = (
            f"  {name}: {st.duration_s:.1f} s (clip {st.clip_s:.1f} s{'; ' + ', '.join(how) if how else ''})"
        )
        if st.notes:
            line += "; " + "; ".join(st.notes)
        out.append(line)
        lengths.add(round(st.duration_s, 2))
    if len(lengths) > 1:
        out.append(
            f"  NOTE: the skills' stimuli differ in length ({', '.join(f'{v:g}' for v in sorted(lengths))} s); "
            "render.equal_length: true (with render.seconds) loops the shorter ones to one length"
        )
    return out


def rescale_notes(cfg: StudyConfig, skills: Iterable[str] | None = None) -> list[str]:
    """The note of each clip of ``skills`` (default: every skill of the study) whose figure the
    reader scaled to a stature (:attr:`~rlfd_study.mocap.motion.Motion.rescale_note`, the one
    wording), each once: what ``render`` and ``qa`` print on stderr, as ``trace`` and
    ``mocap positions`` do (``validate`` gives the reason in its line of the skill)."""
    notes: list[str] = []
    for skill in cfg.skills if skills is None else skills:
        note = _clip_motion(cfg, skill).rescale_note
        if note and note not in notes:
            notes.append(note)
    return notes


@functools.lru_cache(maxsize=64)
def _sha256_cached(path: str, mtime_ns: int, size: int) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def file_sha256(path: str | os.PathLike[str]) -> str:
    """sha256 of a file (cached by path, modification time and size)."""
    st = os.stat(path)
    return _sha256_cached(str(path), st.st_mtime_ns, st.st_size)
