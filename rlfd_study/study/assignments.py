"""``assignments.csv``: every participant's sessions, each with its stimulus and condition.

Columns: :data:`COLUMNS` (``participant_id, phase, session, stimulus_id, skill, mode,
delay_s``), written by ``rlfd-study counterbalance`` (:func:`write_assignments`) and read by
the analysis (:func:`read_assignments`). A session's condition is a :class:`Condition`, the
key of :func:`rlfd_study.study.plan.stimulus_index`, which gives its stimulus.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from rlfd_study.choices import MODES, PHASES
from rlfd_study.csvfile import csv_text, read_csv_records
from rlfd_study.errors import InputError

if TYPE_CHECKING:
    import pandas as pd

COLUMNS = ["participant_id", "phase", "session", "stimulus_id", "skill", "mode", "delay_s"]
FILE = "assignments.csv"


class Condition(NamedTuple):
    """What a robot video shows: the phase, the skill, the engagement mode and the imitation
    delay (seconds, rounded to 9 decimals so that a delay read back from text is the same key)."""

    phase: str
    skill: str
    mode: str
    delay_s: float

    @classmethod
    def of(cls, phase: str, skill: str, mode: str, delay_s: float | str) -> Condition:
        """The key of these values (``delay_s`` may be the text of a CSV cell); ValueError
        when the delay is not a number."""
        return cls(phase, skill, mode, round(float(delay_s), 9))

    @property
    def label(self) -> str:
        """``phase/skill/mode/delay`` for messages (never shown to workers)."""
        return f"{self.phase}/{self.skill}/{self.mode}/{self.delay_s:g}"


def write_assignments(path: str | os.PathLike[str], rows: list[dict]) -> Path:
    """``rows`` (dicts with :data:`COLUMNS`) as ``assignments.csv``, atomically."""
    from rlfd_study.fileio import atomic_write_text

    return atomic_write_text(path, csv_text(COLUMNS, rows))


def read_assignments(path: str | os.PathLike[str]) -> pd.DataFrame:
    """``assignments.csv`` with ``session`` as int and ``delay_s`` as float."""
    frame, lines = read_csv_records(path)
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(f"missing columns {missing}; expected {','.join(COLUMNS)}", file=path, line=1)
    out = frame[COLUMNS].copy()
    out["line"] = lines
    for value, phase, line in zip(out["mode"], out["phase"], lines):
        if value.strip() not in MODES:
            raise InputError(
                f"unknown mode {value!r}; expected one of {', '.join(MODES)}",
                file=path,
                line=line,
                field="mode",
            )
        if phase.strip() not in PHASES:
            raise InputError(
                f"unknown phase {phase!r}; expected pilot or main", file=path, line=line, field="phase"
            )
    for column, cast in (("session", int), ("delay_s", float)):
        values = []
        for value, line in zip(out[column], lines):
            try:
                values.append(cast(value))
            except ValueError:
                raise InputError(
                    f"expected a number, got {value!r}", file=path, line=line, field=column
                ) from None
        out[column] = values
    dup = out.duplicated(["phase", "participant_id", "session"], keep="first")
    if dup.any():
        line = int(out.loc[dup, "line"].iloc[0])
        raise InputError("a participant has this session twice", file=path, line=line, field="session")
    return out
