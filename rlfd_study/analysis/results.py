"""Read a platform's results export and map every session back to its stimulus.

The study's platform reads its export (:meth:`rlfd_study.platforms.base.Platform.read_results`:
MTurk's or Turkle's batch results CSV) into one
:class:`~rlfd_study.platforms.base.ResultsExport`: one row per submission, its ids, status
and times, the per-participant variables and the form fields. The form fields are
``s<k>_<item>`` (``k`` the 1-based session, ``item`` a survey item id of the study YAML)
plus the demographics ``age`` and ``gender``. The variable ``participant_id`` and
``assignments.csv`` give each session's stimulus, skill, mode and delay; a variable
``video_url_<k>`` that names another stimulus than the assignments is an error (the
results do not belong to these assignments). Messages name the export's own columns
(MTurk: ``Input.participant_id``, ``Answer.s1_engagement``, ``AssignmentStatus``).

Everything wrong with the input is an :class:`InputError` with the file, the CSV line
(of the record's first physical line) and the column: Likert answers other than the ASCII
digits 1-7 (no ``1e0``, no Arabic-Indic ``٥``), an unknown status, a
submit time before its accept time, modes, skills or delays the study YAML does not
have. A file of the other phase, or of another design, is said in one line. :func:`write_csv` writes
the analysis tables (through :mod:`rlfd_study.fileio`, as every output).
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path, PurePosixPath
from typing import Any, cast

import numpy as np
import pandas as pd

from rlfd_study.errors import InputError, Problem
from rlfd_study.platforms import Platform, get_platform
from rlfd_study.platforms.base import ResultsExport

# assignments.csv lives in rlfd_study.study.assignments; re-exported for the analysis tests
from rlfd_study.study.assignments import COLUMNS as ASSIGNMENT_COLUMNS  # noqa: F401
from rlfd_study.study.assignments import Condition, read_assignments  # noqa: F401
from rlfd_study.study.config import StudyConfig, SurveyItem
from rlfd_study.study.urls import url_file_name

_LIKERT = re.compile(r"[1-7]", re.ASCII)
#: The factor analysed in each phase (a column of assignments.csv).
FACTORS = {"main": "mode", "pilot": "delay_s"}
_MAX_PROBLEMS = 20


@dataclass
class Results:
    """A batch results file mapped to the design.

    ``responses``: one row per assignment (``line, AssignmentId, WorkerId, HITId,
    participant_id, AssignmentStatus, missing_identity, AcceptTime, SubmitTime,
    WorkTimeInSeconds, age, gender``; ``missing_identity`` names the empty id fields, and an
    empty AssignmentId is keyed by :func:`missing_id`; times as UTC ``datetime64``, NaT when empty). ``ratings``: one row per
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


def _empty(value: str) -> bool:
    return value.strip() in ("", "{}")


def _infer_phase(export: ResultsExport, assignments: pd.DataFrame, cfg: StudyConfig) -> str:
    """The phase whose assignments know most of the participants and whose answers are here."""
    ids = cast("pd.Series", export.hidden("participant_id")).str.strip()  # the platform's reader required it
    score = {}
    for phase in ("main", "pilot"):
        known = set(assignments.loc[assignments["phase"] == phase, "participant_id"])
        item = next((i for i in cfg.items(phase)), None)
        if item is not None and export.answer(f"s1_{item.id}") is not None:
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
    order: list[str | float]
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
    if b.export.answer(f"s1_{first.id}") is None:
        return None
    known = set(b.assignments.loc[b.assignments["phase"] == other, "participant_id"])
    share = b.participants.isin(known).mean() if len(b.participants) else 0.0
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
    """A results file being read: the export, its lines, the phase's design (of ``assignments``,
    all phases; ``phase_given``: the phase was asked for, not inferred) and the answer columns."""

    path: Path
    export: ResultsExport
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
    platform: Platform | None = None,
) -> Results:
    """Read, validate and map a results export of the study's platform (``platform``: another
    one; see the module docstring)."""
    path = Path(path)
    export = (platform or get_platform(cfg.platform)).read_results(path)
    lines, fields = export.lines, export.fields
    notes = list(export.notes)
    phase_given = phase is not None
    phase, design = _phase_design(export, cfg, assignments, phase, assignments_file)
    b = _Batch(
        path,
        export,
        lines,
        phase,
        design,
        int(design["session"].max()),
        cfg.items(phase),
        _submission_ids(export, lines),
        cast("pd.Series", export.hidden("participant_id")).str.strip(),
        assignments,
        assignments_file,
        phase_given=phase_given,
    )
    b = replace(b, answer_of=_answer_columns(b, cfg))
    problems = _Problems(path, lines)
    for row in np.flatnonzero(b.assignment_ids.duplicated(keep="first").to_numpy()):
        problems.add(f"this {fields.submission} appears twice", int(row), fields.submission)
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


def _phase_design(
    export: ResultsExport,
    cfg: StudyConfig,
    assignments: pd.DataFrame,
    phase: str | None,
    assignments_file: str | None,
) -> tuple[str, pd.DataFrame]:
    """The phase (given or inferred) and its assignments, checked against the study YAML."""
    if phase is None:
        phase = _infer_phase(export, assignments, cfg)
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
    field_of = b.export.fields.answer
    for k in range(1, b.sessions + 1):
        for item in b.items:
            series = b.export.answer(f"s{k}_{item.id}")
            if series is None:
                absent.append(field_of(f"s{k}_{item.id}"))
            else:
                answer_of[(k, item.id)] = series
    screening = cfg.survey.screening_items(b.phase)
    absent += [field_of(f"screen_{s.id}") for s in screening if b.export.answer(f"screen_{s.id}") is None]
    if not absent:
        return answer_of
    hint = _other_phase_hint(b, cfg)
    if hint:
        raise InputError(hint, file=b.path, line=1)
    if all(a.startswith(field_of("screen_")) for a in absent):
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
    """Each row's status (stripped); one the platform does not know is a problem."""
    column, statuses = b.export.fields.status, b.export.statuses
    status = b.export.frame[column].str.strip()
    for row, value in enumerate(status):
        if value.lower() not in {s.lower() for s in statuses}:
            problems.add(
                f"unknown {column} {value!r}; expected one of {', '.join(statuses)}",
                row,
                column,
            )
    return status


def _check_participants(b: _Batch, problems: _Problems) -> None:
    """Every row's participant has a whole sequence of this phase (one file of other
    participants is said in one line)."""
    phase, factor = b.phase, FACTORS[b.phase]
    by_participant = {pid: part.set_index("session") for pid, part in b.design.groupby("participant_id")}
    where = f" ({b.assignments_file})" if b.assignments_file else ""
    column = b.export.fields.hidden("participant_id")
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
            problems.add(f"participant {pid!r} is not in the {phase} assignments" + where, row, column)
        elif sorted(by_participant[pid].index) != list(range(1, b.sessions + 1)):
            problems.add(
                f"participant {pid!r} has sessions {sorted(by_participant[pid].index)} in the "
                f"assignments, expected 1 to {b.sessions}",
                row,
                column,
            )
        elif by_participant[pid][factor].duplicated().any():
            problems.add(
                f"participant {pid!r} sees a {factor} twice in the assignments; the "
                f"repeated-measures analysis needs each {factor} once",
                row,
                column,
            )


def _check_video_urls(b: _Batch, problems: _Problems) -> None:
    """Video URLs, where present, must name the assigned stimuli."""
    by_participant = {pid: part.set_index("session") for pid, part in b.design.groupby("participant_id")}
    for k in range(1, b.sessions + 1):
        column, urls = b.export.fields.hidden(f"video_url_{k}"), b.export.hidden(f"video_url_{k}")
        if urls is None:
            continue
        for row, (pid, url) in enumerate(zip(b.participants, urls)):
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
        field_name = b.export.fields.answer(f"s{k}_{item_id}")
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


def missing_id(name: str, line: int) -> str:
    """The stand-in key of a response whose ``name`` (AssignmentId) is empty: unique (its
    line), never a real id; qc excludes the response (``no_identity``)."""
    return f"(no {name}, line {line})"


def _submission_ids(export: ResultsExport, lines: list[int]) -> pd.Series:
    """The submission ids (AssignmentId), an empty one replaced by :func:`missing_id` so that
    the response can still be keyed, excluded and reported."""
    name = export.fields.submission
    ids = export.frame[name].str.strip()
    return pd.Series(
        [v if v else missing_id(name, line) for v, line in zip(ids, lines)], index=ids.index, dtype=object
    )


def _responses(b: _Batch, status: pd.Series, problems: _Problems) -> pd.DataFrame:
    """One row per assignment with its ids, status and UTC times (a SubmitTime before its
    AcceptTime is a problem; an unreadable time an error)."""
    export, fields = b.export, b.export.fields
    responses = pd.DataFrame(
        {
            "line": b.lines,
            "AssignmentId": b.assignment_ids,
            "WorkerId": export.frame[fields.worker].str.strip(),
            "HITId": export.frame[fields.task].str.strip(),
            "participant_id": b.participants,
            "AssignmentStatus": status,
            # which of the response's identity fields are empty (qc: no_identity)
            "missing_identity": [
                ", ".join(n for n, v in ((fields.worker, w), (fields.submission, a)) if not str(v).strip())
                for w, a in zip(export.frame[fields.worker], export.frame[fields.submission])
            ],
        }
    )
    for name, column in (("AcceptTime", fields.accepted), ("SubmitTime", fields.submitted)):
        stamps = []
        for row, value in enumerate(export.column(column)):
            try:
                stamps.append(export.parse_time(value))
            except ValueError:
                raise InputError(
                    f"expected a time such as {export.time_example!r}, got {value!r}",
                    file=b.path,
                    line=b.lines[row],
                    field=column,
                ) from None
        responses[name] = pd.to_datetime(pd.Series(stamps, dtype="object"), utc=True)
    backwards = responses["SubmitTime"] < responses["AcceptTime"]
    for back in np.flatnonzero(backwards.fillna(False).to_numpy()).tolist():
        problems.add(
            f"{fields.submitted} {export.frame[fields.submitted].iat[back].strip()!r} is before "
            f"{fields.accepted} {export.frame[fields.accepted].iat[back].strip()!r}",
            int(back),
            fields.submitted,
        )
    return responses


def _demographics(responses: pd.DataFrame, b: _Batch, cfg: StudyConfig, screening: list) -> list[str]:
    """Work time, age, gender and screening answers into ``responses``. Ages: ASCII whole
    numbers within qc.min_age..max_age; others are flagged (not excluded), said in the note."""
    export = b.export
    work = export.column(export.fields.work_seconds)
    responses["WorkTimeInSeconds"] = pd.to_numeric(work.str.strip(), errors="coerce")
    for name in ("age", "gender"):
        series = export.answer(name)
        responses[name] = series.str.strip() if series is not None else ""
    for item in screening:
        screen = cast("pd.Series", export.answer(f"screen_{item.id}"))  # _answer_columns required it
        responses[f"screen_{item.id}"] = screen.str.strip().str.lower()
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
        row, mine_label, theirs_label = differ[0]
        problems.append(
            Problem(
                f"{len(differ)} assigned stimuli stand for other conditions in {stimuli_file} (first: "
                f"{row.stimulus_id!r} is {mine_label} here, {theirs_label} there): the assignments no longer "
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
