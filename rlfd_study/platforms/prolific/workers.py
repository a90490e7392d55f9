"""Prolific's participant lists: the ids ``analyze --exclude-workers`` reads (Turkle's results of a
Prolific study, or one id a line) and the block list ``qualify-workers`` writes (one id a line, as
Prolific's custom block list takes them: Study > Audience > Screeners > Custom blocklist)."""

from __future__ import annotations

import csv
import io
import os
import re
from pathlib import Path

from rlfd_study.csvfile import read_csv_records, read_text
from rlfd_study.errors import InputError
from rlfd_study.platforms.prolific.results import PID_COLUMN

#: a Prolific participant id (24 hex digits on Prolific; letters and digits accepted)
_PID = re.compile(r"[A-Za-z0-9_-]{1,64}")


def read_worker_list(path: str | os.PathLike[str]) -> list[str]:
    """Prolific ids listed in a file: Turkle's results CSV of a Prolific study (its
    ``Answer.PROLIFIC_PID`` column), Prolific's own export (``Participant id``), or plain text
    with one id per line (blank lines and ``#`` comments skipped)."""
    path = Path(path)
    text = read_text(path, "the Prolific id list")
    first = [h.strip() for h in next(csv.reader(io.StringIO(text)), [])]
    column = next((c for c in (PID_COLUMN, "Participant id", "PROLIFIC_PID") if c in first), None)
    if column is not None:
        frame, lines = read_csv_records(path)
        pairs = list(zip((v.strip() for v in frame[column]), lines))
    else:
        pairs = [
            (line.strip(), n)
            for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")
        ]
    out = []
    for pid, line in pairs:
        if not pid:
            continue
        if not _PID.fullmatch(pid):
            raise InputError(
                f"expected a Prolific id (letters and digits), got {pid!r}; give Turkle's results of a "
                f"Prolific study ({PID_COLUMN}) or a text file with one Prolific id per line",
                file=path,
                line=line,
            )
        out.append(pid)
    if not out:
        raise InputError("no Prolific ids in the file", file=path)
    return list(dict.fromkeys(out))


def block_list(workers: list[str]) -> str:
    """The block list: one Prolific id a line."""
    return "".join(f"{w}\n" for w in workers)
