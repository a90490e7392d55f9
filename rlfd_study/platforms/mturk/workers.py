"""MTurk's worker files: the lists ``analyze --exclude-workers`` and ``qualify-workers`` read,
and the requester site's worker CSV that ``qualify-workers`` writes."""

from __future__ import annotations

import csv
import io
import os
import re
from pathlib import Path

import pandas as pd

from rlfd_study.csvfile import read_csv_records, read_text
from rlfd_study.errors import InputError

#: qualification names the requester site accepts
_QUALIFICATION = re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.-]{0,99}")
_WORKER_ID = re.compile(r"[A-Za-z0-9_.@-]{1,64}")


def read_worker_list(path: str | os.PathLike[str]) -> list[str]:
    """WorkerIds listed in a file: an earlier batch's results CSV (MTurk's or Turkle's, its
    ``WorkerId`` column), the requester site's worker CSV (``Worker ID``), or plain text with
    one WorkerId per line (blank lines and ``#`` comments skipped)."""
    path = Path(path)
    text = read_text(path, "the worker list")
    first = next(csv.reader(io.StringIO(text)), [])
    column = next((c for c in ("WorkerId", "Worker ID") if c in [h.strip() for h in first]), None)
    if column is not None:
        frame, lines = read_csv_records(path)
        ids = [v.strip() for v in frame[column]]
        pairs = list(zip(ids, lines))
    else:
        pairs = [
            (line.strip(), n)
            for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")
        ]
    out = []
    for worker, line in pairs:
        if not worker:
            continue
        if not _WORKER_ID.fullmatch(worker):
            raise InputError(
                f"expected a WorkerId (letters and digits), got {worker!r}; give a results CSV with "
                "a WorkerId column or a text file with one WorkerId per line",
                file=path,
                line=line,
            )
        out.append(worker)
    if not out:
        raise InputError("no WorkerIds in the file", file=path)
    return list(dict.fromkeys(out))


def qualification_upload(workers: list[str], qualification: str, score: int = 1) -> pd.DataFrame:
    """The requester site's worker CSV ("Manage > Workers > Upload CSV"): ``Worker ID`` and
    ``UPDATE-<qualification name>`` = ``score`` for each worker, which assigns the qualification
    (a name the site would refuse is an ``InputError`` at ``--qualification``)."""
    if not _QUALIFICATION.fullmatch(qualification):
        raise InputError(
            "expected a qualification name of letters, digits, spaces, '_', '.', '-' "
            f"(as created on the requester site), got {qualification!r}",
            field="--qualification",
        )
    return pd.DataFrame({"Worker ID": workers, f"UPDATE-{qualification}": [str(score)] * len(workers)})
