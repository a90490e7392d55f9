"""What is in a study output folder besides what the plan needs, and what to upload.

* orphans: videos (with their poster, and their sheet and scene in ``review/``) in ``videos/``
  whose id the plan or manifest no longer has, e.g. after a config change: ``videos/`` is the
  folder a user uploads, so they are listed (and removed with ``render --prune``);
* review files in ``videos/``: the contact sheets and scene MJCF of a folder rendered before
  they got ``review/`` of their own; they show the condition, so ``render`` moves them there
  (:func:`move_review_files`) and ``manifest check`` says so;
* leftovers: the hidden temporary files (``.<id>.<pid>.part.mp4``, ``.<name>.*.tmp``) of a
  run that was killed before it could clean up;
* stale batches: the platform's per-participant files (MTurk's ``mturk_batch_*.csv``)
  older than the study file, or naming videos the manifest does not have (re-run
  ``counterbalance``).

What to upload is :mod:`rlfd_study.study.upload`'s (it reads the manifest; this module does not).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from rlfd_study.study.participant_files import ParticipantFiles
from rlfd_study.study.plan import REVIEW_DIR

#: the review files of one stimulus (in review/; in videos/ in an older folder), by suffix after the id
REVIEW_SUFFIXES = (".sheet.png", ".scene.xml")
#: the files of one stimulus in videos/ or review/, by suffix after the id
SUFFIXES = (".mp4", ".poster.png", *REVIEW_SUFFIXES)


def _id_of(name: str) -> str | None:
    for suf in SUFFIXES:
        if name.endswith(suf) and not name.startswith("."):
            return name[: -len(suf)]
    return None


def orphans(out: str | os.PathLike[str], keep_ids: set[str]) -> dict[str, list[Path]]:
    """Stimulus id -> its files in ``videos/`` for every id not in ``keep_ids``."""
    found: dict[str, list[Path]] = {}
    videos = Path(out) / "videos"
    if videos.is_dir():
        for p in sorted(videos.iterdir()):
            sid = _id_of(p.name)
            if sid is not None and sid not in keep_ids and p.is_file():
                found.setdefault(sid, []).append(p)
    review = Path(out) / REVIEW_DIR
    if review.is_dir():  # the review files of an orphan go with it (never an orphan alone: nothing to upload)
        for p in sorted(review.iterdir()):
            sid = _id_of(p.name)
            if sid in found and p.is_file():
                found[sid].append(p)
    return found


def split_orphans(found: dict[str, list[Path]]) -> tuple[list[str], list[Path]]:
    """``found`` (:func:`orphans`) as the MP4 names of the ids that have one, and the files
    of the ids that have none: the poster, sheet or scene of a video a killed run never
    finished, which are leftovers, not videos."""
    videos, lone = [], []
    for sid, paths in found.items():
        if any(p.name == f"{sid}.mp4" for p in paths):
            videos.append(f"{sid}.mp4")
        else:
            lone += paths
    return videos, lone


def review_files_in_videos(out: str | os.PathLike[str]) -> list[Path]:
    """Contact sheets and scene files in ``videos/`` (a folder rendered before ``review/``)."""
    videos = Path(out) / "videos"
    if not videos.is_dir():
        return []
    return sorted(
        p
        for p in videos.iterdir()
        if p.is_file() and not p.name.startswith(".") and p.name.endswith(REVIEW_SUFFIXES)
    )


def move_review_files(out: str | os.PathLike[str]) -> list[Path]:
    """Move :func:`review_files_in_videos` into ``review/``; returns where they went."""
    from rlfd_study.fileio import write_error

    review = Path(out) / REVIEW_DIR
    moved = []
    for p in review_files_in_videos(out):
        try:
            review.mkdir(exist_ok=True)
            os.replace(p, review / p.name)
        except OSError as exc:
            raise write_error(review, exc, "cannot move the review files out of videos/") from None
        moved.append(review / p.name)
    return moved


def leftovers(out: str | os.PathLike[str], ids: set[str] | None = None) -> list[Path]:
    """Temporary files a killed run left in ``out`` and ``out/videos`` (of ``ids`` only when given)."""
    found = []
    for d in (Path(out), Path(out) / "videos"):
        if not d.is_dir():
            continue
        for p in sorted(d.iterdir()):
            n = p.name
            if n.startswith(".") and (n.endswith(".part.mp4") or n.endswith(".tmp")) and p.is_file():
                if ids is None or n[1:].split(".", 1)[0] in ids:
                    found.append(p)
    return found


def batch_problems(
    out: str | os.PathLike[str], ids: set[str], participants: ParticipantFiles, study_file: str | None = None
) -> list[str]:
    """One line per per-participant file (``participants``: the study's platform) that no
    longer matches: names ids not in ``ids``, or is older than the study file."""
    from rlfd_study.errors import InputError
    from rlfd_study.study.urls import url_file_name

    lines = []
    for b in participants.participant_files(out):
        try:
            rows = participants.read_participants(b, pad_short_rows=True).rows()
        except InputError:
            continue
        named = set()
        for row in rows:
            for k, v in row.items():
                if k and k.endswith(tuple(f"url_{i}" for i in range(1, 100))) and v and "poster" not in k:
                    named.add(url_file_name(v).split(".", 1)[0])
        unknown = sorted(named - ids)
        if unknown:
            lines.append(
                f"{b.name}: stale: names {len(unknown)} video(s) the study no longer has "
                f"(e.g. {unknown[0]}); re-run `rlfd-study counterbalance`"
            )
        elif study_file and os.path.exists(study_file) and os.path.getmtime(b) < os.path.getmtime(study_file):
            lines.append(
                f"{b.name}: older than {study_file}; if the design changed, re-run `rlfd-study counterbalance`"
            )
    return lines


def summarize(paths: Sequence[str | Path], what: str, limit: int = 3) -> str:
    """``N what: a, b, c and K more`` (a few names, never a wall of lines)."""
    names = [p.name if isinstance(p, Path) else str(p) for p in paths]
    shown = ", ".join(names[:limit]) + (f" and {len(names) - limit} more" if len(names) > limit else "")
    return f"{len(names)} {what}: {shown}"
