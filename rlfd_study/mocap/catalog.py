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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion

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
        raise InputError(f"clip {self.label}: {', '.join(missing)} not found in {d}; {FETCH_HINT}", file=str(d / missing[0]))

    def load(self, mocap_dir: str | os.PathLike[str], **kwargs: Any) -> Motion:
        """The clip's motion (first present candidate) cut to its frame range."""
        from rlfd_study.mocap.load import load_motion

        motion_path, skel = self.resolve(mocap_dir)
        motion = load_motion(motion_path, skel, fps=self.fps if motion_path.suffix.lower() == ".amc" else None, **kwargs)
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
            if clip.skill == skill and (clip.stand_in_for is not None) == stand_in and (stand_in or clip.primary):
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
            + yaml.safe_dump({"files": {k: {"sha256": v} for k, v in sorted(self.lock.items())}}, sort_keys=True)
        )
        from rlfd_study.fileio import atomic_write_text

        atomic_write_text(self.lock_path, text)


def _line_of(text: str, key: str) -> int | None:
    pat = re.compile(rf"^\s*['\"]?{re.escape(key)}['\"]?\s*:", re.M)
    m = pat.search(text)
    return None if m is None else text.count("\n", 0, m.start()) + 1


def _read_yaml(path: Path) -> tuple[str, Any]:
    from rlfd_study.yamlload import load_yaml, read_text  # libyaml, alias/depth caps, UTF-8 offsets (#15)

    if not path.exists():
        raise InputError("catalog file not found", file=str(path))
    text = read_text(path, "catalog")
    return text, load_yaml(path, "catalog", text=text)[0]


def load_catalog(path: str | os.PathLike[str], lock: str | os.PathLike[str] | None = None) -> Catalog:
    """Read and check a catalog (and its lock file, if present: ``lock``, else beside the catalog)."""
    path = Path(path)
    text, data = _read_yaml(path)
    f = str(path)

    def bad(msg: str, key: str, fld: str) -> InputError:
        return InputError(msg, file=f, line=_line_of(text, key), field=fld)

    if not isinstance(data, dict) or not isinstance(data.get("clips"), dict) or not isinstance(data.get("files"), dict):
        raise InputError("expected a mapping with 'files' and 'clips'", file=f, line=1)
    files: dict[str, FileEntry] = {}
    for name, entry in data["files"].items():
        name = str(name)
        if not isinstance(entry, dict):
            raise bad("expected {sha256: ..., url: ...}", name, f"files.{name}")
        sha = entry.get("sha256")
        if sha is not None and not (isinstance(sha, str) and _SHA.match(sha)):
            raise bad(f"expected 64 lower-case hex digits or null, got {sha!r}", name, f"files.{name}.sha256")
        url = entry.get("url")
        files[name] = FileEntry(name, sha, None if url is None else str(url))
    clips: dict[str, Clip] = {}
    for tid, c in data["clips"].items():
        tid = str(tid)
        if not isinstance(c, dict):
            raise bad("expected a mapping of clip fields", tid, f"clips.{tid}")
        try:
            cands = [Candidate(str(c["motion"]), None if c.get("skeleton") is None else str(c["skeleton"]))]
            cands += [Candidate(str(a["motion"]), None if a.get("skeleton") is None else str(a["skeleton"]))
                      for a in c.get("alternatives") or []]
            frames = c.get("frames")
            if frames is not None:
                a, b = (int(v) for v in frames)
                if not 1 <= a <= b:
                    raise ValueError
                frames = (a, b)
            clip = Clip(
                trial_id=tid, skill=str(c["skill"]), description=str(c.get("description", "")),
                motion=cands[0].motion, skeleton=cands[0].skeleton, frames=frames,
                fps=float(c.get("fps", 120)), stand_in_for=c.get("stand_in_for"), primary=bool(c.get("primary", False)),
                alternatives=tuple(cands[1:]), note=str(c.get("note") or ""),
            )
        except KeyError as exc:
            raise bad(f"clip lacks the field {exc.args[0]!r}", tid, f"clips.{tid}") from None
        except (TypeError, ValueError):
            raise bad("expected motion/skeleton names and frames [first, last] (1-based, first <= last)", tid, f"clips.{tid}") from None
        names = [n for cand in cands for n in (cand.motion, cand.skeleton) if n]
        unknown = [n for n in names if n not in files]
        if unknown:
            raise bad(f"clip names files not listed under 'files': {', '.join(unknown)}", tid, f"clips.{tid}")
        clips[tid] = Clip(**{**clip.__dict__, "files": tuple(files[n] for n in dict.fromkeys(names))})
    catalog = Catalog(path, str(data.get("attribution", "")).strip(), str(data.get("base_url", "")), files, clips,
                      lock_file=None if lock is None else Path(lock))
    if catalog.lock_path.is_file():
        lock_text, lock = _read_yaml(catalog.lock_path)
        entries = (lock or {}).get("files", {}) if isinstance(lock, dict) else None
        if not isinstance(entries, dict):
            raise InputError("expected 'files: {name: {sha256: ...}}'", file=str(catalog.lock_path), line=1)
        for name, entry in entries.items():
            sha = entry.get("sha256") if isinstance(entry, dict) else None
            if not (isinstance(sha, str) and _SHA.match(sha)):
                raise InputError(f"expected a sha256 for {name}", file=str(catalog.lock_path), line=_line_of(lock_text, str(name)))
            catalog.lock[str(name)] = sha
    return catalog
