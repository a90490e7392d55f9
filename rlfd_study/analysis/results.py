"""Read an MTurk batch results CSV and map every session back to its stimulus.

The requester site's download has one row per assignment: the standard columns
(``HITId ... Last7DaysApprovalRate``), the batch variables as ``Input.<name>``, the form
fields as ``Answer.<name>`` and the requester's ``Approve``/``Reject`` columns. Here the
form fields are ``s<k>_<item>`` (``k`` the 1-based session, ``item`` a survey item id of
the study YAML) plus the demographics ``age`` and ``gender``. ``Input.participant_id``
and ``assignments.csv`` give each session's stimulus, skill, mode and delay; a
``Input.video_url_<k>`` that names another stimulus than the assignments is an error (the
results do not belong to these assignments).

MTurk's download and Turkle's (the open-source requester/worker site) are read alike:
Turkle has no ``AssignmentStatus`` column (every row counts as ``Submitted``, said once in
``Results.notes``) and numbers its HITs, assignments and workers with integers.

Everything wrong with the input is an :class:`InputError` with the file, the CSV line
(of the record's first physical line) and the column: Likert answers other than the ASCII
digits 1-7 (no ``1e0``, no Arabic-Indic ``٥``), an unknown ``AssignmentStatus``, a
``SubmitTime`` before its ``AcceptTime``, modes, skills or delays the study YAML does not
have. A file of the other phase, or of another design, is said in one line. :func:`write_csv` writes
the analysis tables (through :mod:`rlfd_study.fileio`, as every output).
"""

from __future__ import annotations

import csv
import io
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np
import pandas as pd

from rlfd_study.csvfile import read_csv_records, read_text
from rlfd_study.errors import InputError, Problem

# assignments.csv lives in rlfd_study.study.assignments; re-exported for the analysis tests
from rlfd_study.study.assignments import COLUMNS as ASSIGNMENT_COLUMNS  # noqa: F401
from rlfd_study.study.assignments import Condition, read_assignments  # noqa: F401
from rlfd_study.study.batch import url_file_name
from rlfd_study.study.config import StudyConfig, SurveyItem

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
_LIKERT = re.compile(r"[1-7]", re.ASCII)
LIKERT_POINTS = tuple(range(1, 8))
#: The factor analysed in each phase (a column of assignments.csv).
FACTORS = {"main": "mode", "pilot": "delay_s"}
_MAX_PROBLEMS = 20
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


@dataclass
class Results:
    """A batch results file mapped to the design.

    ``responses``: one row per assignment (``line, AssignmentId, WorkerId, HITId,
    participant_id, AssignmentStatus, AcceptTime, SubmitTime, WorkTimeInSeconds, age,
    gender``; times as UTC ``datetime64``, NaT when empty). ``ratings``: one row per
    assignment, session and Likert item (``AssignmentId, participant_id, session,
    stimulus_id, skill, mode, delay_s, item, rating``; rating NaN when unanswered).
    ``texts``: one row per assignment, session and text item (``AssignmentId, session,
    item, text``).
    """

    phase: str
    factor: str
    levels: list
    sessions: int
    items: list[SurveyItem]
    responses: pd.DataFrame
    ratings: pd.DataFrame
    texts: pd.DataFrame
    file: str = ""
    #: what the reader assumed or noticed (shown by the CLI and in report.md)
    notes: list[str] = field(default_factory=list)

    @property
    def likert_items(self) -> list[SurveyItem]:
        return [i for i in self.items if i.kind == "likert"]

    @property
    def analysed_items(self) -> list[SurveyItem]:
        """Likert items analysed: dependent measures and manipulation checks."""
        return [i for i in self.likert_items if i.measure or i.check]


# ----------------------------------------------------------------------------- reading


def parse_mturk_time(value: str) -> pd.Timestamp:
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


def _answer_column(frame: pd.DataFrame, name: str) -> pd.Series | None:
    """``Answer.<name>``; or the one-hot ``Answer.<name>.<1..7>`` columns of crowd-html radios."""
    column = f"Answer.{name}"
    if column in frame.columns:
        return frame[column]
    onehot = {p: f"{column}.{p}" for p in LIKERT_POINTS if f"{column}.{p}" in frame.columns}
    if not onehot:
        return None
    out = pd.Series([""] * len(frame), index=frame.index, dtype="str")
    for point, col in onehot.items():
        out = out.where(~frame[col].str.strip().str.lower().eq("true"), str(point))
    return out


def _empty(value: str) -> bool:
    return value.strip() in ("", "{}")


def _infer_phase(frame: pd.DataFrame, assignments: pd.DataFrame, cfg: StudyConfig) -> str:
    """The phase whose assignments know most of the participants and whose answers are here."""
    ids = frame["Input.participant_id"].str.strip()
    score = {}
    for phase in ("main", "pilot"):
        known = set(assignments.loc[assignments["phase"] == phase, "participant_id"])
        item = next((i for i in cfg.items(phase)), None)
        if item is not None and _answer_column(frame, f"s1_{item.id}") is not None:
            score[phase] = int(ids.isin(known).sum())
    best = sorted(score.items(), key=lambda kv: -kv[1])
    if best and best[0][1] > 0 and (len(best) == 1 or best[1][1] < best[0][1]):
        return best[0][0]
    raise InputError(
        "cannot tell the phase of these results (pass --phase pilot or --phase main)", field="--phase"
    )


def _levels(cfg: StudyConfig, phase: str, design: pd.DataFrame) -> list:
    factor = FACTORS[phase]
    present = list(pd.unique(design[factor]))
    if phase == "main" and cfg.main is not None:
        order = [m for m in cfg.main.modes if m in present]
    elif phase == "pilot" and cfg.pilot is not None:
        order = [float(d) for d in cfg.pilot.delays if float(d) in present]
    else:
        order = []
    return order + sorted(x for x in present if x not in order)


def _other_phase_hint(b: _Batch, cfg: StudyConfig) -> str | None:
    """One line when the file looks like the other phase's results."""
    other = "pilot" if b.phase == "main" else "main"
    if getattr(cfg, other) is None or not cfg.items(other):
        return None
    first = cfg.items(other)[0]
    if _answer_column(b.frame, f"s1_{first.id}") is None:
        return None
    known = set(b.assignments.loc[b.assignments["phase"] == other, "participant_id"])
    share = b.frame["Input.participant_id"].str.strip().isin(known).mean() if len(b.frame) else 0.0
    if share < 0.5 and known:
        return None
    fix = "drop --phase" if b.phase_given else f"pass --phase {other}"
    whose = {"pilot": "pilot's", "main": "main study's"}[other]
    return f"this looks like the {whose} results (its answer fields, its participants): {fix}"


def _design_problems(
    cfg: StudyConfig, phase: str, design: pd.DataFrame, assignments_file: str | None
) -> list[Problem]:
    """The assignments must be a design of this study YAML: its modes, skills, delays, sessions."""
    sec = getattr(cfg, phase)
    src = assignments_file
    where = f" (study {cfg.name!r}, {cfg.source or 'the study YAML'})"
    if sec is None:
        return [Problem(f"the study has no {phase} phase, but the assignments do{where}", src, None, "phase")]
    design = design.assign(line=design["line"] if "line" in design else 0)
    skills = set(sec.skills)
    problems = _first_unknown(
        design,
        "skill",
        lambda skill: skill in skills,
        lambda skill: (
            f"skill {skill!r} is not a {phase} skill of this study ({', '.join(sec.skills)})"
            f"{where}: assignments of another study?"
        ),
        src,
    )
    if phase == "main":
        problems += _first_unknown(
            design,
            "mode",
            lambda mode: mode in sec.modes,
            lambda mode: (
                f"mode {mode!r} is not a mode of this study's main phase ({', '.join(sec.modes)}){where}"
            ),
            src,
        )
        expected = len(sec.modes)
    else:
        delays = {round(float(d), 9) for d in sec.delays}
        problems += _first_unknown(
            design,
            "delay_s",
            lambda delay: round(float(delay), 9) in delays,
            lambda delay: (
                f"delay {delay:g} s is not a pilot delay of this study "
                f"({', '.join(f'{d:g}' for d in sec.delays)}){where}"
            ),
            src,
        )
        expected = len(sec.delays)
    sessions = int(design["session"].max())
    if sessions != expected:
        problems.append(
            Problem(
                f"the {phase} assignments have {sessions} sessions, this study's {phase} has "
                f"{expected}{where}",
                src,
                None,
                "session",
            )
        )
    return problems


def _first_unknown(
    design: pd.DataFrame,
    column: str,
    known: Callable[[Any], bool],
    message: Callable[[Any], str],
    src: str | None,
) -> list[Problem]:
    """The first design row whose ``column`` the study does not know, as a problem (or none)."""
    for value, line in zip(design[column], design["line"]):
        if not known(value):
            return [Problem(message(value), src, int(line) or None, column)]
    return []


class _Problems(list):
    """Problems of a results file, each at its CSV line, at most ``_MAX_PROBLEMS`` of them."""

    def __init__(self, path: Path, lines: list[int], problems: list[Problem] | None = None):
        super().__init__(problems or [])
        self.path, self.lines = path, lines

    def add(self, message: str, row: int, field: str) -> None:
        if len(self) < _MAX_PROBLEMS:
            self.append(Problem(message, str(self.path), self.lines[row], field))

    def raise_any(self) -> None:
        if self:
            raise InputError(problems=list(self))


@dataclass(frozen=True)
class _Batch:
    """A results file being read: its cells, lines, the phase's design (of ``assignments``,
    all phases; ``phase_given``: the phase was asked for, not inferred) and the answer columns."""

    path: Path
    frame: pd.DataFrame
    lines: list[int]
    phase: str
    design: pd.DataFrame
    sessions: int
    items: list[SurveyItem]
    assignment_ids: pd.Series
    participants: pd.Series
    assignments: pd.DataFrame
    assignments_file: str | None
    phase_given: bool
    answer_of: dict = field(default_factory=dict)


def load_results(
    path: str | os.PathLike[str],
    cfg: StudyConfig,
    assignments: pd.DataFrame,
    phase: str | None = None,
    *,
    assignments_file: str | None = None,
) -> Results:
    """Read, validate and map a batch results CSV (see the module docstring)."""
    path = Path(path)
    frame, lines = read_csv_records(path)
    notes = _check_columns(frame, path)
    phase_given = phase is not None
    phase, design = _phase_design(frame, cfg, assignments, phase, assignments_file)
    b = _Batch(
        path,
        frame,
        lines,
        phase,
        design,
        int(design["session"].max()),
        cfg.items(phase),
        frame["AssignmentId"].str.strip(),
        frame["Input.participant_id"].str.strip(),
        assignments,
        assignments_file,
        phase_given=phase_given,
    )
    b = replace(b, answer_of=_answer_columns(b, cfg))
    problems = _Problems(path, lines)
    for row in np.flatnonzero(b.assignment_ids.duplicated(keep="first").to_numpy()):
        problems.add("this AssignmentId appears twice", int(row), "AssignmentId")
    _check_participants(b, problems)
    status = _statuses(b, problems)
    _check_video_urls(b, problems)
    ratings, texts = _ratings_and_texts(b, problems)
    responses = _responses(b, status, problems)
    problems.raise_any()
    notes += _demographics(responses, b, cfg, cfg.survey.screening_items(phase))
    return Results(
        phase=phase,
        factor=FACTORS[phase],
        levels=_levels(cfg, phase, design),
        sessions=b.sessions,
        items=b.items,
        responses=responses,
        ratings=_with_conditions(ratings, design),
        texts=texts,
        file=str(path),
        notes=notes,
    )


def _check_columns(frame: pd.DataFrame, path: Path) -> list[str]:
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


def _phase_design(
    frame: pd.DataFrame,
    cfg: StudyConfig,
    assignments: pd.DataFrame,
    phase: str | None,
    assignments_file: str | None,
) -> tuple[str, pd.DataFrame]:
    """The phase (given or inferred) and its assignments, checked against the study YAML."""
    if phase is None:
        phase = _infer_phase(frame, assignments, cfg)
    if phase not in FACTORS:
        raise InputError(f"expected pilot or main, got {phase!r}", field="--phase")
    design = assignments[assignments["phase"] == phase]
    if design.empty:
        raise InputError(f"no {phase} sessions in the assignments", file=assignments_file)
    problems = _design_problems(cfg, phase, design, assignments_file)
    if problems:
        raise InputError(problems=problems)
    return phase, design


def _answer_columns(b: _Batch, cfg: StudyConfig) -> dict[tuple[int, str], pd.Series]:
    """``(session, item id) -> answers``; every answer and screening column must be there
    (else: the other phase's file, a HIT without screening, or another study's HIT)."""
    answer_of: dict[tuple[int, str], pd.Series] = {}
    absent = []
    for k in range(1, b.sessions + 1):
        for item in b.items:
            series = _answer_column(b.frame, f"s{k}_{item.id}")
            if series is None:
                absent.append(f"Answer.s{k}_{item.id}")
            else:
                answer_of[(k, item.id)] = series
    screening = cfg.survey.screening_items(b.phase)
    absent += [
        f"Answer.screen_{s.id}" for s in screening if _answer_column(b.frame, f"screen_{s.id}") is None
    ]
    if not absent:
        return answer_of
    hint = _other_phase_hint(b, cfg)
    if hint:
        raise InputError(hint, file=b.path, line=1)
    if all(a.startswith("Answer.screen_") for a in absent):
        raise InputError(
            f"no answers to the screening questions ({', '.join(absent)}): results of a HIT made "
            "without them? To analyse them, set survey: {screening: []} in a copy of the study "
            "YAML",
            file=b.path,
            line=1,
        )
    shown = ", ".join(absent[:8]) + (f" and {len(absent) - 8} more" if len(absent) > 8 else "")
    screen = " and the screening questions" if screening else ""
    raise InputError(
        f"missing answer columns {shown} (the {b.phase} survey has {b.sessions} "
        f"sessions with items {[i.id for i in b.items]}{screen}; results of a HIT made "
        "from another study YAML?)",
        file=b.path,
        line=1,
    )


def _statuses(b: _Batch, problems: _Problems) -> pd.Series:
    """Each row's ``AssignmentStatus`` (stripped); one MTurk does not know is a problem."""
    status = b.frame["AssignmentStatus"].str.strip()
    for row, value in enumerate(status):
        if value.lower() not in {s.lower() for s in STATUSES}:
            problems.add(
                f"unknown AssignmentStatus {value!r}; expected one of {', '.join(STATUSES)}",
                row,
                "AssignmentStatus",
            )
    return status


def _check_participants(b: _Batch, problems: _Problems) -> None:
    """Every row's participant has a whole sequence of this phase (one file of other
    participants is said in one line)."""
    phase, factor = b.phase, FACTORS[b.phase]
    by_participant = {pid: part.set_index("session") for pid, part in b.design.groupby("participant_id")}
    where = f" ({b.assignments_file})" if b.assignments_file else ""
    unknown = [pid for pid in b.participants if pid not in by_participant]
    if unknown and len(unknown) == len(b.participants):
        other = set(b.assignments.loc[b.assignments["phase"] != phase, "participant_id"])
        if all(pid in other for pid in unknown):
            raise InputError(
                f"this looks like the other phase's results: none of the {len(unknown)} participants "
                f"is a {phase} participant" + ("; drop --phase" if b.phase_given else ""),
                file=b.path,
            )
        raise InputError(
            f"none of the {len(unknown)} participant ids (e.g. {unknown[0]!r}) is in the "
            f"{phase} assignments" + where + ": results of another study or of another counterbalance "
            "run?",
            file=b.path,
        )
    for row, pid in enumerate(b.participants):
        if pid not in by_participant:
            problems.add(
                f"participant {pid!r} is not in the {phase} assignments" + where, row, "Input.participant_id"
            )
        elif sorted(by_participant[pid].index) != list(range(1, b.sessions + 1)):
            problems.add(
                f"participant {pid!r} has sessions {sorted(by_participant[pid].index)} in the "
                f"assignments, expected 1 to {b.sessions}",
                row,
                "Input.participant_id",
            )
        elif by_participant[pid][factor].duplicated().any():
            problems.add(
                f"participant {pid!r} sees a {factor} twice in the assignments; the "
                f"repeated-measures analysis needs each {factor} once",
                row,
                "Input.participant_id",
            )


def _check_video_urls(b: _Batch, problems: _Problems) -> None:
    """Video URLs, where present, must name the assigned stimuli."""
    by_participant = {pid: part.set_index("session") for pid, part in b.design.groupby("participant_id")}
    for k in range(1, b.sessions + 1):
        column = f"Input.video_url_{k}"
        if column not in b.frame.columns:
            continue
        for row, (pid, url) in enumerate(zip(b.participants, b.frame[column])):
            if pid in by_participant and k in by_participant[pid].index and url.strip():
                stem = PurePosixPath(url_file_name(url.strip())).stem
                expected = by_participant[pid].loc[k, "stimulus_id"]
                if stem != expected:
                    problems.add(
                        f"video {url.strip()!r} is not stimulus {expected!r} of session {k} "
                        "in the assignments (results from another design?)",
                        row,
                        column,
                    )


def _ratings_and_texts(b: _Batch, problems: _Problems) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Likert answers as ratings (NaN when unanswered; anything but the ASCII digits 1-7 is
    a problem) and the text answers, one row per assignment, session and item."""
    rating_rows = []
    text_rows = []
    for (k, item_id), series in b.answer_of.items():
        item = next(i for i in b.items if i.id == item_id)
        field_name = f"Answer.s{k}_{item_id}"
        for row, value in enumerate(series):
            aid = b.assignment_ids.iat[row]
            if item.kind == "text":
                text_rows.append((aid, k, item_id, "" if value.strip() == "{}" else value))
                continue
            if _empty(value):
                rating = np.nan
            elif _LIKERT.fullmatch(value.strip()):
                rating = float(value.strip())
            else:
                problems.add(
                    f"expected one of the ASCII digits 1 to 7, got {value.strip()!r}", row, field_name
                )
                continue
            rating_rows.append((aid, b.participants.iat[row], k, item_id, rating))
    ratings = pd.DataFrame(
        rating_rows, columns=["AssignmentId", "participant_id", "session", "item", "rating"]
    )
    ratings["rating"] = ratings["rating"].astype(float)
    texts = pd.DataFrame(text_rows, columns=["AssignmentId", "session", "item", "text"]).astype(
        {"text": "str"}
    )
    return ratings, texts


def _with_conditions(ratings: pd.DataFrame, design: pd.DataFrame) -> pd.DataFrame:
    """Each rating with its session's stimulus, skill, mode and delay, sorted by assignment, session, item."""
    keys = design[["participant_id", "session", "stimulus_id", "skill", "mode", "delay_s"]]
    ratings = ratings.merge(keys, on=["participant_id", "session"], how="left", validate="many_to_one")
    return (
        ratings[
            [
                "AssignmentId",
                "participant_id",
                "session",
                "stimulus_id",
                "skill",
                "mode",
                "delay_s",
                "item",
                "rating",
            ]
        ]
        .sort_values(["AssignmentId", "session", "item"], kind="stable")
        .reset_index(drop=True)
    )


def _responses(b: _Batch, status: pd.Series, problems: _Problems) -> pd.DataFrame:
    """One row per assignment with its ids, status and UTC times (a SubmitTime before its
    AcceptTime is a problem; an unreadable time an error)."""
    frame = b.frame
    responses = pd.DataFrame(
        {
            "line": b.lines,
            "AssignmentId": b.assignment_ids,
            "WorkerId": frame["WorkerId"].str.strip(),
            "HITId": frame["HITId"].str.strip(),
            "participant_id": b.participants,
            "AssignmentStatus": status,
        }
    )
    for column in ("AcceptTime", "SubmitTime"):
        stamps = []
        source = frame[column] if column in frame.columns else pd.Series([""] * len(frame), dtype="str")
        for row, value in enumerate(source):
            try:
                stamps.append(parse_mturk_time(value))
            except ValueError:
                raise InputError(
                    f"expected a time such as 'Wed Dec 13 10:15:02 PST 2023', got {value!r}",
                    file=b.path,
                    line=b.lines[row],
                    field=column,
                ) from None
        responses[column] = pd.to_datetime(pd.Series(stamps, dtype="object"), utc=True)
    backwards = responses["SubmitTime"] < responses["AcceptTime"]
    for row in np.flatnonzero(backwards.fillna(False).to_numpy()):
        problems.add(
            f"SubmitTime {frame['SubmitTime'].iat[row].strip()!r} is before AcceptTime "
            f"{frame['AcceptTime'].iat[row].strip()!r}",
            int(row),
            "SubmitTime",
        )
    return responses


def _demographics(responses: pd.DataFrame, b: _Batch, cfg: StudyConfig, screening: list) -> list[str]:
    """Work time, age, gender and screening answers into ``responses``. Ages: ASCII whole
    numbers within qc.min_age..max_age; others are flagged (not excluded), said in the note."""
    frame = b.frame
    work = (
        frame["WorkTimeInSeconds"] if "WorkTimeInSeconds" in frame.columns else pd.Series([""] * len(frame))
    )
    responses["WorkTimeInSeconds"] = pd.to_numeric(work.str.strip(), errors="coerce")
    for name in ("age", "gender"):
        series = _answer_column(frame, name)
        responses[name] = series.str.strip() if series is not None else ""
    for item in screening:
        responses[f"screen_{item.id}"] = _answer_column(frame, f"screen_{item.id}").str.strip().str.lower()
    age_text = responses["age"]
    age = pd.to_numeric(
        age_text.where(age_text.str.fullmatch(r"[0-9]{1,3}", na=False), np.nan), errors="coerce"
    )
    lo, hi = cfg.qc.min_age, cfg.qc.max_age
    flag = (age_text != "") & ~age.between(lo, hi)
    responses["age"] = age.where(~flag, np.nan)
    responses["age_flag"] = flag
    if not flag.any():
        return []
    odd = [f"line {line}: {value!r}" for line, value, f in zip(b.lines, age_text, flag) if f]
    return [
        f"{len(odd)} implausible age{'s' * (len(odd) > 1)} (not a whole number from {lo} to {hi}: "
        f"{', '.join(odd[:5])}{' ...' if len(odd) > 5 else ''}) flagged and left out of the mean "
        "age; check these responses by hand"
    ]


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
    ``UPDATE-<qualification name>`` = ``score`` for each worker, which assigns the qualification."""
    return pd.DataFrame({"Worker ID": workers, f"UPDATE-{qualification}": [str(score)] * len(workers)})


def check_against_stimuli(
    assignments: pd.DataFrame, stimuli: pd.DataFrame, stimuli_file: str, assignments_file: str | None
) -> None:
    """Every assigned stimulus is in ``stimuli.csv`` with the same phase, skill, mode and delay
    (said in one line per kind of mismatch, with the first example's line)."""
    table = stimuli.drop_duplicates("stimulus_id").set_index("stimulus_id")
    absent, differ = [], []
    for row in assignments.drop_duplicates("stimulus_id").itertuples(index=False):
        if row.stimulus_id not in table.index:
            absent.append(row)
            continue
        st = table.loc[row.stimulus_id]
        mine = Condition.of(row.phase, row.skill, row.mode, row.delay_s)
        theirs = Condition.of(
            st["phase"], st["skill"], st["mode"], st["delay_s"]
        )  # robot rows: typed by read_manifest
        if mine != theirs:
            differ.append((row, mine.label, theirs.label))
    problems = []
    total = assignments["stimulus_id"].nunique()
    if absent:
        first = absent[0]
        problems.append(
            Problem(
                f"{len(absent)} of the {total} assigned stimuli are not in {stimuli_file} (first: {first.stimulus_id!r}): "
                "the assignments and the rendered stimuli come from different configs (re-run `rlfd-study "
                "counterbalance`, or render again)",
                assignments_file,
                int(first.line),
                "stimulus_id",
            )
        )
    if differ:
        row, mine, theirs = differ[0]
        problems.append(
            Problem(
                f"{len(differ)} assigned stimuli stand for other conditions in {stimuli_file} (first: "
                f"{row.stimulus_id!r} is {mine} here, {theirs} there): the assignments no longer "
                "match the stimuli (re-run `rlfd-study counterbalance`)",
                assignments_file,
                int(row.line),
                "stimulus_id",
            )
        )
    if problems:
        raise InputError(problems=problems)


# ----------------------------------------------------------------------------- writing


def write_csv(path: str | os.PathLike[str], frame: pd.DataFrame, **kwargs) -> Path:
    """A table of the analysis (results, exclusions, ANOVA ...) as CSV without the index,
    written through :func:`rlfd_study.fileio.atomic_write_text`."""
    from rlfd_study.fileio import atomic_write_text

    kwargs.setdefault("index", False)
    kwargs.setdefault("lineterminator", "\n")
    return atomic_write_text(path, frame.to_csv(**kwargs))
