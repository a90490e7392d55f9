"""MTurk's per-participant file, the batch input CSV ``mturk_batch_<phase>.csv``: one row per HIT (participant).

Columns (= the HIT's variables, :func:`batch_header`): ``participant_id``, ``video_url_1..K``,
``poster_url_1..K`` and, with the instructor clip first (``survey.instructor_first``),
``instructor_url_1..K`` and ``instructor_poster_url_1..K``. Built by :func:`batch_rows` from
the assignments, written by :func:`write_batch` (``counterbalance``), read by
:func:`read_batch` (survey preview and checks, ``simulate-responses``, ``manifest check``,
stale-file warnings). Turkle reads the same file for its batches.
"""

from __future__ import annotations

import os
from pathlib import Path

from rlfd_study.csvfile import csv_text, read_csv_records
from rlfd_study.errors import InputError
from rlfd_study.study.participant_files import ParticipantTable
from rlfd_study.study.urls import POSTER_SUFFIX, hosted_url

#: every batch file of an output folder
GLOB = "mturk_batch_*.csv"


def batch_path(directory: str | os.PathLike[str], phase: str) -> Path:
    """``<directory>/mturk_batch_<phase>.csv``."""
    return Path(directory) / f"mturk_batch_{phase}.csv"


def batch_header(sessions: int, instructor_first: bool) -> list[str]:
    """The batch CSV columns (= the HIT's variables): ``participant_id, video_url_1..K,
    poster_url_1..K`` and with the instructor clip ``instructor_url_1..K, instructor_poster_url_1..K``."""
    ks = range(1, sessions + 1)
    header = ["participant_id"] + [f"video_url_{k}" for k in ks] + [f"poster_url_{k}" for k in ks]
    if instructor_first:
        header += [f"instructor_url_{k}" for k in ks] + [f"instructor_poster_url_{k}" for k in ks]
    return header


def batch_rows(
    rows: list[dict], base_url: str, phase: str, instructor: dict[tuple[str, str], str] | None = None
) -> tuple[list[str], list[dict]]:
    """MTurk batch input of a phase (the one builder: ``counterbalance`` and
    ``simulate-responses`` both use it): one row per participant (HIT), URLs in session
    order, each video with its poster; with ``instructor`` (``(phase, skill) -> id``, see
    :func:`rlfd_study.study.plan.instructor_ids`) session k also gets the instructor clip of its skill."""
    by_pid: dict[str, list[dict]] = {}
    for r in rows:
        if r["phase"] == phase:
            by_pid.setdefault(r["participant_id"], []).append(r)
    k = max((len(v) for v in by_pid.values()), default=0)
    header = batch_header(k, instructor is not None)
    out = []
    for pid, seq in by_pid.items():
        seq = sorted(seq, key=lambda r: int(r["session"]))
        row = {"participant_id": pid}
        for r in seq:
            n = int(r["session"])
            row[f"video_url_{n}"] = hosted_url(base_url, r["stimulus_id"])
            row[f"poster_url_{n}"] = hosted_url(base_url, r["stimulus_id"], POSTER_SUFFIX)
        if instructor is not None:
            for r in seq:
                n = int(r["session"])
                sid = instructor.get((phase, r["skill"]))
                if sid is None:
                    raise InputError(
                        f"no instructor clip for skill {r['skill']!r} of the {phase} phase in the "
                        "plan; survey.instructor_first needs one per skill (or set it to false)",
                        field="survey.instructor_first",
                    )
                row[f"instructor_url_{n}"] = hosted_url(base_url, sid)
                row[f"instructor_poster_url_{n}"] = hosted_url(base_url, sid, POSTER_SUFFIX)
        out.append({c: row.get(c, "") for c in header})
    return header, out


def write_batch(path: str | os.PathLike[str], header: list[str], rows: list[dict]) -> Path:
    """The batch rows as CSV, atomically."""
    from rlfd_study.fileio import atomic_write_text

    return atomic_write_text(path, csv_text(header, rows))


def read_batch(path: str | os.PathLike[str], *, pad_short_rows: bool = False) -> ParticipantTable:
    """A batch file (file and line in every error); it must have ``participant_id``.
    ``pad_short_rows``: a row with fewer cells than the header has them empty (checks that
    report empty URLs) instead of being an error."""
    frame, lines = read_csv_records(path, pad_short_rows=pad_short_rows)
    if "participant_id" not in frame.columns:
        raise InputError(
            "expected a column participant_id (a batch made by `rlfd-study counterbalance`)",
            file=path,
            line=1,
        )
    return ParticipantTable(Path(path), list(frame.columns), frame, lines)
