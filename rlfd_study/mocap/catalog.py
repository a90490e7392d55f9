"""The clip catalog (bundled: ``rlfd_study/data/mocap/catalog.yaml``) and its lock file of
recorded checksums.

Usage from the study layer::

    cat = load_catalog(rlfd_study.data.CATALOG)   # or a study's own catalog file
    clip = cat.clips["13_17"]              # or cat.for_skill("boxing")
    motion = clip.load(cfg.mocap_dir())    # first present candidate, frame range applied
    clip.stand_in_for                      # "frisbee" for a stand-in, else None
    clip.label                             # "124_01 Baseball Pitch (...) [stand-in for frisbee]"

:class:`Clip` fields: ``trial_id``, ``skill``, ``description``, ``stand_in_for``,
``primary``, ``note``, ``motion`` (file name), ``skeleton`` (ASF file name or None), ``frames``
(1-based inclusive range or None = whole trial), ``fps``, ``alternatives`` (other
(motion, skeleton) pairs tried in order) and ``files`` (:class:`FileEntry`: ``name``,
``sha256`` or None, ``server_path`` under ``base_url`` or None). A missing clip is one
:class:`InputError` naming the file and ``rlfd-study mocap fetch``.

Checksums not known when the catalog was written are null; the first download records
them in ``catalog.lock.yaml`` beside the catalog, or where ``load_catalog(lock=...)`` says
(``mocap fetch`` keeps the bundled catalog's lock beside the downloaded clips, since an
installed package is no place to write) (:meth:`Catalog.record`), and
:meth:`Catalog.expected_sha256` returns the catalog's value or else the recorded one.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, ValidationError, ValidationInfo, field_validator, model_validator

from rlfd_study.errors import InputError
from rlfd_study.mocap.asf_amc import CMU_FPS
from rlfd_study.mocap.motion import Motion
from rlfd_study.yamlload import LineMap, dotted, load_with_lines, pydantic_message

if TYPE_CHECKING:
    from pydantic_core import ErrorDetails

LOCK_NAME = "catalog.lock.yaml"
_SHA = re.compile(r"^[0-9a-f]{64}$")


@dataclass(frozen=True)
class FileEntry:
    name: str
    sha256: str | None
    server_path: str | None


@dataclass(frozen=True)
class Candidate:
    motion: str
    skeleton: str | None = None


@dataclass(frozen=True)
class Clip:
    trial_id: str
    skill: str
    description: str
    motion: str
    skeleton: str | None
    frames: tuple[int, int] | None
    fps: float
    stand_in_for: str | None = None
    primary: bool = False
    alternatives: tuple[Candidate, ...] = ()
    files: tuple[FileEntry, ...] = ()
    note: str = ""

    @property
    def candidates(self) -> tuple[Candidate, ...]:
        return (Candidate(self.motion, self.skeleton),) + self.alternatives

    @property
    def label(self) -> str:
        tag = f" [stand-in for {self.stand_in_for}]" if self.stand_in_for else ""
        return f"{self.trial_id} {self.description}{tag}"

    @property
    def frame_slice(self) -> tuple[int, int] | None:
        """The frame range as 0-based ``(start, stop)`` for :meth:`Motion.clip_frames`."""
        return None if self.frames is None else (self.frames[0] - 1, self.frames[1])

    def resolve(self, mocap_dir: str | os.PathLike[str]) -> tuple[Path, Path | None]:
        """Paths of the first candidate whose files are all in ``mocap_dir``."""
        from rlfd_study.mocap.load import FETCH_HINT

        d = Path(mocap_dir)
        for cand in self.candidates:
            motion = d / cand.motion
            skel = None if cand.skeleton is None else d / cand.skeleton
            if motion.is_file() and (skel is None or skel.is_file()):
                return motion, skel
        first = self.candidates[0]
        missing = [n for n in (first.motion, first.skeleton) if n and not (d / n).is_file()]
        raise InputError(
            f"clip {self.label}: {', '.join(missing)} not found in {d}; {FETCH_HINT}",
            file=str(d / missing[0]),
        )

    def load(self, mocap_dir: str | os.PathLike[str], **kwargs: Any) -> Motion:
        """The clip's motion (first present candidate) cut to its frame range."""
        from rlfd_study.mocap.load import load_motion

        motion_path, skel = self.resolve(mocap_dir)
        motion = load_motion(
            motion_path, skel, fps=self.fps if motion_path.suffix.lower() == ".amc" else None, **kwargs
        )
        if self.frame_slice is not None:
            start, stop = self.frame_slice
            motion = motion.clip_frames(start, min(stop, motion.n_frames))
        return motion


@dataclass
class Catalog:
    path: Path
    attribution: str
    base_url: str
    files: dict[str, FileEntry]
    clips: dict[str, Clip]
    lock: dict[str, str] = field(default_factory=dict)
    lock_file: Path | None = None  # None: catalog.lock.yaml beside the catalog

    @property
    def lock_path(self) -> Path:
        return self.lock_file if self.lock_file is not None else self.path.with_name(LOCK_NAME)

    def expected_sha256(self, name: str) -> str | None:
        entry = self.files.get(name)
        return (entry.sha256 if entry else None) or self.lock.get(name)

    def for_skill(self, skill: str, stand_in: bool = False) -> Clip:
        """The primary clip of a paper skill, or (``stand_in=True``) its stand-in."""
        for clip in self.clips.values():
            if (
                clip.skill == skill
                and (clip.stand_in_for is not None) == stand_in
                and (stand_in or clip.primary)
            ):
                return clip
        kind = "stand-in" if stand_in else "primary clip"
        raise InputError(f"the catalog has no {kind} for skill {skill!r}", file=str(self.path), field="clips")

    def record(self, name: str, sha256: str) -> None:
        """Remember a downloaded file's checksum in the lock file (atomic rewrite)."""
        import yaml

        self.lock[name] = sha256
        text = (
            "# Checksums recorded by `rlfd-study mocap fetch` on first download of files whose\n"
            "# sha256 is null in catalog.yaml; later downloads are verified against them.\n"
            + yaml.safe_dump(
                {"files": {k: {"sha256": v} for k, v in sorted(self.lock.items())}}, sort_keys=True
            )
        )
        from rlfd_study.fileio import atomic_write_text

        atomic_write_text(self.lock_path, text)


# -- the file's schema (pydantic), one model per kind of entry ----------------------------
_CLIP_SHAPE = "expected motion/skeleton names and frames [first, last] (1-based, first <= last)"


def _as_str(v: Any) -> str:
    return str(v)


def _as_name(v: Any) -> str | None:
    return None if v is None else str(v)


class _FileSpec(BaseModel):
    """One entry of ``files:``: ``{sha256: <64 hex digits> | null, url: <path under base_url>}``."""

    model_config = ConfigDict(extra="ignore")
    sha256: str | None = None
    url: str | None = None

    @field_validator("sha256", mode="before")
    @classmethod
    def _hex(cls, v: Any) -> Any:
        if v is not None and not (isinstance(v, str) and _SHA.match(v)):
            raise ValueError(f"expected 64 lower-case hex digits or null, got {v!r}")
        return v

    _url = field_validator("url", mode="before")(classmethod(lambda cls, v: _as_name(v)))


class _CandidateSpec(BaseModel):
    """A motion file and the skeleton (ASF) it needs, if any."""

    model_config = ConfigDict(extra="ignore")
    motion: str
    skeleton: str | None = None

    _motion = field_validator("motion", mode="before")(classmethod(lambda cls, v: _as_str(v)))
    _skeleton = field_validator("skeleton", mode="before")(classmethod(lambda cls, v: _as_name(v)))


class _ClipSpec(_CandidateSpec):
    """One entry of ``clips:`` (the fields of :class:`Clip`); checked in this field order,
    the first problem reported. Context ``files``: the names listed under ``files:``."""

    alternatives: list[_CandidateSpec] = []
    frames: tuple[int, int] | None = None
    skill: str
    description: str = ""
    fps: float = CMU_FPS
    stand_in_for: Any = None
    primary: bool = False
    note: str = ""

    @field_validator("alternatives", mode="before")
    @classmethod
    def _none_is_empty(cls, v: Any) -> Any:
        return v or []

    @field_validator("frames", mode="before")
    @classmethod
    def _frame_range(cls, v: Any) -> tuple[int, int] | None:
        if v is None:
            return None
        try:
            a, b = (int(x) for x in v)
        except TypeError:
            raise ValueError(_CLIP_SHAPE) from None
        if not 1 <= a <= b:
            raise ValueError(_CLIP_SHAPE)
        return a, b

    @field_validator("fps", mode="before")
    @classmethod
    def _rate(cls, v: Any) -> float:
        try:
            return float(v)
        except TypeError:
            raise ValueError(_CLIP_SHAPE) from None

    _skill = field_validator("skill", "description", mode="before")(classmethod(lambda cls, v: _as_str(v)))
    _primary = field_validator("primary", mode="before")(classmethod(lambda cls, v: bool(v)))
    _note = field_validator("note", mode="before")(classmethod(lambda cls, v: str(v or "")))

    @property
    def candidates(self) -> list[_CandidateSpec]:
        return [_CandidateSpec(motion=self.motion, skeleton=self.skeleton), *self.alternatives]

    @model_validator(mode="after")
    def _files_listed(self, info: ValidationInfo) -> _ClipSpec:
        names = [n for cand in self.candidates for n in (cand.motion, cand.skeleton) if n]
        unknown = [n for n in names if n not in (info.context or {}).get("files", ())]
        if unknown:
            raise ValueError(f"clip names files not listed under 'files': {', '.join(unknown)}")
        return self


def _spec(
    model: type[BaseModel],
    value: Any,
    message: Callable[[ErrorDetails], tuple[str, tuple]],
    where: tuple,
    lines: LineMap,
    file: str,
    **context: Any,
) -> Any:
    """``value`` validated as ``model``; its first problem an InputError at the line of
    ``where``'s key, the field ``where`` and the part of the entry ``message`` names."""
    try:
        return model.model_validate(value, context=context)
    except ValidationError as exc:
        text, part = message(exc.errors()[0])
        raise InputError(text, file=file, line=lines.line(where), field=dotted(where + part)) from None


def _file_message(err: ErrorDetails) -> tuple[str, tuple]:
    if err["type"] == "model_type":
        return "expected {sha256: ..., url: ...}", ()
    return pydantic_message(err), tuple(err["loc"])


def _clip_message(err: ErrorDetails) -> tuple[str, tuple]:
    if err["type"] == "model_type" and not err["loc"]:
        return "expected a mapping of clip fields", ()
    if err["type"] == "missing":
        return f"clip lacks the field {err['loc'][-1]!r}", ()
    return (pydantic_message(err) if not err["loc"] else _CLIP_SHAPE), ()


def _read_yaml(path: Path) -> tuple[Any, LineMap]:
    if not path.exists():
        raise InputError("catalog file not found", file=str(path))
    return load_with_lines(path, "catalog")


#: the fields of a catalog entry that its :class:`Clip` takes as they are
_AS_GIVEN = ("skill", "description", "motion", "skeleton", "frames", "fps", "stand_in_for", "primary", "note")


def _clip(tid: str, spec: _ClipSpec, files: dict[str, FileEntry]) -> Clip:
    cands = [Candidate(c.motion, c.skeleton) for c in spec.candidates]
    names = [n for cand in cands for n in (cand.motion, cand.skeleton) if n]
    return Clip(
        trial_id=tid,
        alternatives=tuple(cands[1:]),
        files=tuple(files[n] for n in dict.fromkeys(names)),
        **{name: getattr(spec, name) for name in _AS_GIVEN},
    )


def load_catalog(path: str | os.PathLike[str], lock: str | os.PathLike[str] | None = None) -> Catalog:
    """Read and check a catalog (and its lock file, if present: ``lock``, else beside the catalog)."""
    path = Path(path)
    data, lines = _read_yaml(path)
    f = str(path)
    sections = (
        isinstance(data, dict) and isinstance(data.get("clips"), dict) and isinstance(data.get("files"), dict)
    )
    if not sections:
        raise InputError("expected a mapping with 'files' and 'clips'", file=f, line=1)
    files: dict[str, FileEntry] = {}
    for name, entry in data["files"].items():
        name = str(name)
        spec = _spec(_FileSpec, entry, _file_message, ("files", name), lines, f)
        files[name] = FileEntry(name, spec.sha256, spec.url)
    clips: dict[str, Clip] = {}
    for tid, c in data["clips"].items():
        tid = str(tid)
        spec = _spec(_ClipSpec, c, _clip_message, ("clips", tid), lines, f, files=files)
        clips[tid] = _clip(tid, spec, files)
    catalog = Catalog(
        path,
        str(data.get("attribution", "")).strip(),
        str(data.get("base_url", "")),
        files,
        clips,
        lock_file=None if lock is None else Path(lock),
    )
    if catalog.lock_path.is_file():
        catalog.lock.update(_read_lock(catalog.lock_path))
    return catalog


def _read_lock(path: Path) -> dict[str, str]:
    """The checksums a lock file records: ``files: {name: {sha256: ...}}``."""
    data, lines = _read_yaml(path)
    entries = (data or {}).get("files", {}) if isinstance(data, dict) else None
    if not isinstance(entries, dict):
        raise InputError("expected 'files: {name: {sha256: ...}}'", file=str(path), line=1)
    out: dict[str, str] = {}
    for name, entry in entries.items():
        sha = entry.get("sha256") if isinstance(entry, dict) else None
        if not (isinstance(sha, str) and _SHA.match(sha)):
            raise InputError(
                f"expected a sha256 for {name}", file=str(path), line=lines.line(("files", str(name)))
            )
        out[str(name)] = sha
    return out
