"""MTurk's results export: the batch results CSV as the requester site (or Turkle) downloads it.

One row per assignment: the standard columns (:data:`STANDARD_COLUMNS`, ``HITId ...
Last7DaysApprovalRate``), the batch variables as ``Input.<name>``, the form fields as
``Answer.<name>`` (crowd-html radios as one-hot ``Answer.<name>.<1..7>``) and the
requester's ``Approve``/``Reject`` columns (:data:`TRAILING_COLUMNS`). Times are written
as ``Wed Dec 13 10:15:02 PST 2023`` in Pacific time.

Turkle's export (the open-source requester/worker site) is read as an MTurk dialect: it
has no ``AssignmentStatus`` column (every row counts as ``Submitted``, said once in the
notes) and numbers its HITs, assignments and workers with integers.
:func:`read_results` gives the platform-neutral :class:`~rlfd_study.platforms.base.ResultsExport`
that :mod:`rlfd_study.analysis.results` maps onto the design; :func:`results_export` writes
the download of simulated submissions (``simulate-responses``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from rlfd_study.csvfile import read_csv_records
from rlfd_study.errors import InputError
from rlfd_study.platforms.base import ExportFields, ResultsExport, SimulatedPosting, Submission
from rlfd_study.study.config import StudyConfig
from rlfd_study.survey.layout import LIKERT_POINTS

if TYPE_CHECKING:
    from pandas._libs import NaTType

#: Standard columns of a batch results download, before the Input.* columns.
STANDARD_COLUMNS = [
    "HITId",
    "HITTypeId",
    "Title",
    "Description",
    "Keywords",
    "Reward",
    "CreationTime",
    "MaxAssignments",
    "RequesterAnnotation",
    "AssignmentDurationInSeconds",
    "AutoApprovalDelayInSeconds",
    "Expiration",
    "NumberOfSimilarHITs",
    "LifetimeInSeconds",
    "AssignmentId",
    "WorkerId",
    "AssignmentStatus",
    "AcceptTime",
    "SubmitTime",
    "AutoApprovalTime",
    "ApprovalTime",
    "RejectionTime",
    "RequesterFeedback",
    "WorkTimeInSeconds",
    "LifetimeApprovalRate",
    "Last30DaysApprovalRate",
    "Last7DaysApprovalRate",
]
#: Requester columns at the end of the download.
TRAILING_COLUMNS = ["Approve", "Reject"]
REQUIRED_COLUMNS = ["HITId", "AssignmentId", "WorkerId", "Input.participant_id"]
#: the values MTurk's download has in ``AssignmentStatus``
STATUSES = ("Submitted", "Approved", "Rejected")
#: where the download keeps what the analysis reads
FIELDS = ExportFields(
    submission="AssignmentId",
    worker="WorkerId",
    task="HITId",
    status="AssignmentStatus",
    accepted="AcceptTime",
    submitted="SubmitTime",
    work_seconds="WorkTimeInSeconds",
    hidden_prefix="Input.",
    answer_prefix="Answer.",
)
TIME_EXAMPLE = "Wed Dec 13 10:15:02 PST 2023"
_TZ = {
    "UTC": 0,
    "GMT": 0,
    "PST": -8,
    "PDT": -7,
    "MST": -7,
    "MDT": -6,
    "CST": -6,
    "CDT": -5,
    "EST": -5,
    "EDT": -4,
}


def parse_mturk_time(value: str) -> pd.Timestamp | NaTType:
    """``"Wed Dec 13 10:15:02 PST 2023"`` (the download's format) or ISO 8601 -> UTC."""
    value = value.strip()
    if not value:
        return pd.NaT
    m = re.fullmatch(r"\w{3} (\w{3}) +(\d{1,2}) (\d{2}:\d{2}:\d{2}) ([A-Z]{3,4}) (\d{4})", value)
    if m:
        month, day, clock, zone, year = m.groups()
        if zone not in _TZ:
            raise ValueError(f"unknown time zone {zone}")
        local = pd.to_datetime(f"{day} {month} {year} {clock}", format="%d %b %Y %H:%M:%S")
        return (local - pd.Timedelta(hours=_TZ[zone])).tz_localize("UTC")
    stamp = pd.Timestamp(value)
    return stamp.tz_localize("UTC") if stamp.tzinfo is None else stamp.tz_convert("UTC")


def format_mturk_time(stamp: pd.Timestamp) -> str:
    """A UTC timestamp in the download's format, in Pacific time (PST/PDT as MTurk)."""
    pacific = stamp.tz_convert("UTC").tz_localize(None)
    # US daylight saving time: second Sunday of March to first Sunday of November, 2 a.m.
    year = pacific.year
    march = pd.Timestamp(year=year, month=3, day=8)
    november = pd.Timestamp(year=year, month=11, day=1)
    dst_start = march + pd.Timedelta(days=(6 - march.day_of_week) % 7, hours=10)
    dst_end = november + pd.Timedelta(days=(6 - november.day_of_week) % 7, hours=9)
    zone = "PDT" if dst_start <= pacific < dst_end else "PST"
    local = pacific + pd.Timedelta(hours=_TZ[zone])
    return local.strftime(f"%a %b %d %H:%M:%S {zone} %Y")


def answer_column(frame: pd.DataFrame, name: str) -> pd.Series | None:
    """``Answer.<name>``; or the one-hot ``Answer.<name>.<1..7>`` columns of crowd-html radios."""
    column = f"Answer.{name}"
    if column in frame.columns:
        return frame[column]
    onehot = {p: f"{column}.{p}" for p in range(1, LIKERT_POINTS + 1) if f"{column}.{p}" in frame.columns}
    if not onehot:
        return None
    out = pd.Series([""] * len(frame), index=frame.index, dtype="str")
    for point, col in onehot.items():
        out = out.where(~frame[col].str.strip().str.lower().eq("true"), str(point))
    return out


def check_columns(frame: pd.DataFrame, path: Path) -> list[str]:
    """A results download's columns (else what the file looks like instead); Turkle's lacking
    ``AssignmentStatus`` is taken as Submitted, said in the returned note."""
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        looks = ""
        if "participant_id" in frame.columns and any(c.startswith("video_url_") for c in frame.columns):
            looks = " (this looks like a batch *input* file, mturk_batch_<phase>.csv: give the results downloaded after the HITs)"
        elif "stimulus_id" in frame.columns:
            looks = " (this looks like assignments.csv or stimuli.csv, not results)"
        raise InputError(
            f"missing columns {missing}: expected an MTurk or Turkle batch results CSV "
            "as downloaded (HITId, AssignmentId, WorkerId, Input.participant_id, Answer.*)" + looks,
            file=path,
            line=1,
        )
    if "AssignmentStatus" in frame.columns:
        return []
    frame["AssignmentStatus"] = "Submitted"
    return [
        "the results have no AssignmentStatus column (as Turkle's export): every assignment "
        "is taken as Submitted"
    ]


def read_results(path: str | os.PathLike[str]) -> ResultsExport:
    """A batch results download (MTurk's or Turkle's), its columns checked."""
    path = Path(path)
    frame, lines = read_csv_records(path)
    return export_of(path, frame, lines, check_columns(frame, path))


def export_of(
    path: Path, frame: pd.DataFrame, lines: list[int], notes: list[str], fields: ExportFields = FIELDS
) -> ResultsExport:
    """A results CSV in MTurk's format (MTurk's, Turkle's) as the one results table, with the
    identity column of ``fields`` (Prolific's reader swaps in its own)."""
    return ResultsExport(
        path, frame, lines, fields, STATUSES, TIME_EXAMPLE, parse_mturk_time, answer_column, notes
    )


def results_export(
    cfg: StudyConfig,
    submissions: list[Submission],
    inputs: pd.DataFrame,
    rng: np.random.Generator,
    posting: SimulatedPosting,
) -> pd.DataFrame:
    """The download of ``submissions`` (in file order): standard columns, ``Input.*`` from
    the batch rows ``inputs`` (indexed by participant id), ``Answer.*`` sorted by name, then
    ``Approve``/``Reject``; every cell a string. ``rng`` draws each worker's approval rate."""
    answer_keys = sorted(submissions[0].answers)
    per_task = pd.Series([s.participant_id for s in submissions]).value_counts()
    rows = []
    for s in submissions:
        row = _standard_columns(rng, cfg, s, int(per_task[s.participant_id]), posting)
        batch_row = inputs.loc[s.participant_id]
        row.update({f"Input.{c}": batch_row[c] for c in inputs.columns})
        row.update({f"Answer.{k}": s.answers[k] for k in answer_keys})
        row.update({"Approve": "", "Reject": ""})
        rows.append(row)
    columns = (
        STANDARD_COLUMNS
        + [f"Input.{c}" for c in inputs.columns]
        + [f"Answer.{k}" for k in answer_keys]
        + TRAILING_COLUMNS
    )
    return pd.DataFrame(rows, columns=columns).astype("str")


def _standard_columns(
    rng: np.random.Generator, cfg: StudyConfig, s: Submission, assignments: int, posting: SimulatedPosting
) -> dict:
    """The download's standard columns of one submission (``HITId`` ... ``Last7DaysApprovalRate``)."""
    created = posting.posted
    submit = s.accept + pd.Timedelta(seconds=float(s.work_seconds))
    approved_rate = int(rng.integers(50, 5000))
    rate = f"100% ({approved_rate}/{approved_rate})"
    return {
        "HITId": s.task,
        "HITTypeId": posting.task_group,
        "Title": cfg.survey.title,
        "Description": cfg.survey_background(),
        "Keywords": "robot, video, survey, learning",
        "Reward": f"${cfg.survey.reward_usd:.2f}",
        "CreationTime": format_mturk_time(created),
        "MaxAssignments": str(assignments),
        "RequesterAnnotation": posting.annotation,
        "AssignmentDurationInSeconds": "3600",
        "AutoApprovalDelayInSeconds": "259200",
        "Expiration": format_mturk_time(created + pd.Timedelta(days=7)),
        "NumberOfSimilarHITs": "",
        "LifetimeInSeconds": "",
        "AssignmentId": s.submission,
        "WorkerId": s.worker,
        "AssignmentStatus": "Rejected" if s.rejected else "Submitted",
        "AcceptTime": format_mturk_time(s.accept),
        "SubmitTime": format_mturk_time(submit),
        "AutoApprovalTime": format_mturk_time(submit + pd.Timedelta(days=3)),
        "ApprovalTime": "",
        "RejectionTime": format_mturk_time(submit + pd.Timedelta(hours=20)) if s.rejected else "",
        "RequesterFeedback": "Answers did not follow the instructions." if s.rejected else "",
        "WorkTimeInSeconds": f"{s.work_seconds:.0f}",
        "LifetimeApprovalRate": rate,
        "Last30DaysApprovalRate": rate,
        "Last7DaysApprovalRate": rate,
    }
