"""CSV of the study folder: read with the physical line of every record, written as text.

Every file format of a study folder (``stimuli.csv``, ``assignments.csv``, the platform's
per-participant and results CSVs: MTurk's batch input and results) is read with
:func:`read_csv_records` and written with :func:`csv_text` (then
:func:`rlfd_study.fileio.atomic_write_text`); the modules of the formats
(:mod:`rlfd_study.study.manifest`, :mod:`rlfd_study.study.assignments`,
:mod:`rlfd_study.platforms.mturk.batch`, :mod:`rlfd_study.platforms.mturk.results`) say what
the columns mean.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from rlfd_study.errors import InputError


def _fmt(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6f}".rstrip("0").rstrip(".") if value != int(value) else f"{value:.1f}"
    return str(value)


def csv_text(header: list[str], rows: list[dict]) -> str:
    """``rows`` as CSV text with ``header`` (other keys ignored; floats without trailing zeros,
    whole floats as ``1.0``, None empty)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=header, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for row in rows:
        w.writerow({k: _fmt(row[k]) for k in header})
    return buf.getvalue()


def read_text(path: str | os.PathLike[str], what: str = "the file") -> str:
    """A UTF-8 text file (a byte-order mark dropped); unreadable or not UTF-8: InputError."""
    try:
        return Path(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror}", file=path) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text ({exc.reason} at byte {exc.start})", file=path) from None


def read_csv_records(path: str | os.PathLike[str], *, pad_short_rows: bool = False):
    """All cells as strings (a pandas DataFrame), and the physical line where each record starts.

    The csv module, not ``pd.read_csv``, so that reasons with line breaks inside quotes
    still give the right line numbers; a UTF-8 byte-order mark is dropped. A row with more
    fields than the header is an error, one with fewer too unless ``pad_short_rows`` (then
    its missing cells are empty).
    """
    import pandas as pd

    path = Path(path)
    text = read_text(path)
    reader = csv.reader(io.StringIO(text, newline=""))
    rows: list[list[str]] = []
    lines: list[int] = []
    try:
        header = next(reader)
        start = reader.line_num + 1
        for row in reader:
            if row and any(cell.strip() for cell in row):
                rows.append(row)
                lines.append(start)
            start = reader.line_num + 1
    except StopIteration:
        raise InputError("empty file: expected a CSV header line", file=path, line=1) from None
    except csv.Error as exc:
        raise InputError(f"not a valid CSV file: {exc}", file=path, line=reader.line_num) from None
    header = [h.strip() for h in header]
    dupes = sorted({h for h in header if header.count(h) > 1})
    if dupes:
        raise InputError(f"duplicate column names {dupes}", file=path, line=1)
    for row, line in zip(rows, lines):
        if pad_short_rows and len(row) < len(header):
            row += [""] * (len(header) - len(row))
        if len(row) != len(header):
            raise InputError(
                f"expected {len(header)} fields as in the header, got {len(row)}", file=path, line=line
            )
    frame = (
        pd.DataFrame(rows, columns=header, dtype="str")
        if rows
        else pd.DataFrame({h: pd.Series([], dtype="str") for h in header})
    )
    return frame, lines
