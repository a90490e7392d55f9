"""The one reader of participant-id lists (``analyze --exclude-workers``, ``qualify-workers``):
a results CSV with an id column, or plain text with one id per line; each platform names its
columns, its id pattern and its words."""

from __future__ import annotations

import csv
import io
import os
import re
from dataclasses import dataclass
from pathlib import Path

from rlfd_study.csvfile import read_csv_records, read_text
from rlfd_study.errors import InputError


@dataclass(frozen=True)
class IdListFormat:
    """How one platform's id lists read: ``columns`` (the first present is the id column),
    ``pattern`` (a valid id), and the words of its messages."""

    columns: tuple[str, ...]
    pattern: re.Pattern[str]
    label: str  # what the file is, for read errors: "the worker list"
    expected: str  # one id: "a WorkerId"
    plural: str  # "WorkerIds"
    hint: str  # what to give instead


def read_id_list(path: str | os.PathLike[str], fmt: IdListFormat) -> list[str]:
    """The distinct ids listed in ``path``, in file order: the id column of a CSV whose header
    names one of ``fmt.columns``, else one id per line (blank lines and ``#`` comments skipped)."""
    path = Path(path)
    text = read_text(path, fmt.label)
    first = [h.strip() for h in next(csv.reader(io.StringIO(text)), [])]
    column = next((c for c in fmt.columns if c in first), None)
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
    for ident, line in pairs:
        if not ident:
            continue
        if not fmt.pattern.fullmatch(ident):
            raise InputError(
                f"expected {fmt.expected} (letters and digits), got {ident!r}; {fmt.hint}",
                file=path,
                line=line,
            )
        out.append(ident)
    if not out:
        raise InputError(f"no {fmt.plural} in the file", file=path)
    return list(dict.fromkeys(out))
