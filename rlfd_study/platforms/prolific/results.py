"""Prolific's results: Turkle's batch results CSV (an MTurk dialect, :mod:`rlfd_study.platforms.mturk.results`)
in which the participant's identity is the Prolific id the page recorded (``Answer.PROLIFIC_PID``), not
Turkle's worker number (empty for its anonymous participants)."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np
import pandas as pd

from rlfd_study.csvfile import read_csv_records
from rlfd_study.errors import InputError
from rlfd_study.platforms.base import ResultsExport, SimulatedPosting, Submission
from rlfd_study.platforms.mturk import results as mturk
from rlfd_study.study.config import StudyConfig

#: the export's column of the participant's Prolific id
PID_COLUMN = "Answer.PROLIFIC_PID"
FIELDS = dataclasses.replace(mturk.FIELDS, worker=PID_COLUMN)


def read_results(path: str | os.PathLike[str]) -> ResultsExport:
    """Turkle's results CSV of a Prolific study (``rlfd-study collect``), its columns checked."""
    path = Path(path)
    frame, lines = read_csv_records(path)
    notes = mturk.check_columns(frame, path)
    if PID_COLUMN not in frame.columns:
        raise InputError(
            f"no {PID_COLUMN} column: expected Turkle's results of a Prolific study (the survey records "
            "each participant's Prolific id); for an MTurk or Turkle batch set platform: mturk",
            file=path,
            line=1,
        )
    for value, line in zip(frame[PID_COLUMN], lines):
        if not value.strip():
            raise InputError(
                "a submission without a Prolific id (the study URL lacked PROLIFIC_PID)", file=path, line=line
            )
    return mturk.export_of(path, frame, lines, notes, FIELDS)


def results_export(
    cfg: StudyConfig,
    submissions: list[Submission],
    inputs: pd.DataFrame,
    rng: np.random.Generator,
    posting: SimulatedPosting,
) -> pd.DataFrame:
    """Turkle's results of ``submissions``: MTurk's columns plus the three Prolific fields (the
    simulated worker id as ``PROLIFIC_PID``, the task group as ``STUDY_ID``)."""
    frame = mturk.results_export(cfg, submissions, inputs, rng, posting)
    frame.insert(len(frame.columns) - 2, PID_COLUMN, [s.worker for s in submissions])
    frame.insert(len(frame.columns) - 2, "Answer.STUDY_ID", posting.task_group)
    frame.insert(len(frame.columns) - 2, "Answer.SESSION_ID", [s.submission for s in submissions])
    return frame.astype("str")
