"""What a recruiting platform does for a study: the seam every platform implements.

A study is run on one platform (``platform:`` in the study YAML, default ``mturk``). The
commands take it as a value (:func:`rlfd_study.platforms.get_platform`) and never ask which
one they hold: ``survey`` writes its task files, ``counterbalance`` its per-participant
files, ``analyze`` reads its results export into the one results table,
``qualify-workers`` writes its qualification file, ``simulate-responses`` writes an export
as the platform would. Everything else (the survey's items, gating and screening, the
design, the session -> condition mapping, QC and the statistics) is platform-neutral.

The shapes are chosen so that a platform whose participants arrive from elsewhere fits
(Prolific sending them to a lab-hosted Turkle server with ``PROLIFIC_PID``, ``STUDY_ID``,
``SESSION_ID`` and redirecting them to a completion URL): the participant's identity on
the platform is whatever column :attr:`ExportFields.worker` names, extra hidden fields are
more :meth:`Platform.participant_variables`, and the completion step is part of the
platform's :meth:`Platform.task_files` (what the page does on submit).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from rlfd_study.study.participant_files import ParticipantFiles, ParticipantTable

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd
    from pandas._libs import NaTType

    from rlfd_study.study.config import StudyConfig


@dataclass(frozen=True)
class ExportFields:
    """Where a results export keeps what the analysis reads. The results table's columns
    keep their names whatever the platform (``AssignmentId`` one submission, ``WorkerId``
    the participant's identity on the platform, ``HITId`` the task answered); these are the
    export's own names, which messages about the export say."""

    submission: str
    worker: str
    task: str
    status: str
    accepted: str
    submitted: str
    work_seconds: str
    #: the per-participant variables as the export names them (``<prefix><name>``)
    hidden_prefix: str
    #: the form fields as the export names them (``<prefix><name>``)
    answer_prefix: str

    def hidden(self, name: str) -> str:
        return self.hidden_prefix + name

    def answer(self, name: str) -> str:
        return self.answer_prefix + name


@dataclass(frozen=True)
class ResultsExport:
    """A platform's results export, read: one row per submission, every cell as text.

    ``statuses``: the values the ``status`` column may hold (``Rejected`` is excluded by QC);
    ``parse_time``: an export time cell -> UTC timestamp (NaT when empty; ``ValueError``
    when unreadable, said with ``time_example``); ``notes``: what reading assumed."""

    path: Path
    frame: pd.DataFrame
    lines: list[int]
    fields: ExportFields
    statuses: tuple[str, ...]
    time_example: str
    parse_time: Callable[[str], pd.Timestamp | NaTType]
    read_answer: Callable[[pd.DataFrame, str], pd.Series | None]
    notes: list[str] = field(default_factory=list)

    def column(self, name: str) -> pd.Series:
        """The cells of column ``name``, empty strings where the export has no such column."""
        import pandas as pd

        if name in self.frame.columns:
            return self.frame[name]
        return pd.Series([""] * len(self.frame), index=self.frame.index, dtype="str")

    def hidden(self, name: str) -> pd.Series | None:
        """The per-participant variable ``name`` of each submission (None: not in the export)."""
        column = self.fields.hidden(name)
        return self.frame[column] if column in self.frame.columns else None

    def answer(self, name: str) -> pd.Series | None:
        """The form field ``name`` of each submission (None: not in the export)."""
        return self.read_answer(self.frame, name)


@dataclass(frozen=True)
class Submission:
    """One simulated submission, as ``simulate-responses`` hands it to a platform to write:
    ``participant_id`` (whose row of the per-participant file it answers), ``worker`` and
    ``submission`` ids, ``task`` id, accept time (UTC), work time in seconds, ``rejected``
    by the requester, and the form fields ``answers``."""

    participant_id: str
    worker: str
    submission: str
    task: str
    accept: pd.Timestamp
    work_seconds: float
    rejected: bool
    answers: dict[str, str]


@dataclass(frozen=True)
class SimulatedPosting:
    """What a simulated batch was posted as: when (UTC), the id of its task group, and the
    annotation that marks it as simulated."""

    posted: pd.Timestamp
    task_group: str
    annotation: str


@runtime_checkable
class Platform(ParticipantFiles, Protocol):
    """A recruiting platform. One module in :mod:`rlfd_study.platforms` implements it and is
    registered by name; every method is pure or writes/reads only the file it names."""

    #: the registered name (``platform:`` in the study YAML)
    name: str
    #: the shell pattern of the per-participant files in a folder (``participant_files``)
    participant_glob: str

    # -- task files: what ``rlfd-study survey`` writes

    def task_files(self, cfg: StudyConfig, phase: str) -> dict[str, str]:
        """File name -> text of the phase's task files (the survey wrapped as the platform
        takes it), in the order written. Pure; bad study input is an ``InputError``."""
        ...

    def layout_file(self, phase: str) -> str:
        """The task file a local preview shows (one of :meth:`task_files`'s names): a
        fragment whose ``${name}`` variables :meth:`fill_variables` fills in."""
        ...

    def task_notes(self, files: dict[str, str], phase: str) -> list[str]:
        """Warnings about written task files (e.g. a size limit of the platform's site); none: ``[]``."""
        ...

    def fill_variables(self, text: str, row: dict[str, str]) -> str:
        """``text`` with one participant's per-participant variables filled in, as the
        platform's site does (HTML-escaped); a variable the row lacks is an ``InputError``."""
        ...

    # -- per-participant rows: what ``counterbalance`` writes

    def participant_variables(self, cfg: StudyConfig, phase: str) -> list[str]:
        """The columns of the phase's per-participant file, in file order (the task's variables)."""
        ...

    def participant_file(self, directory: str | os.PathLike[str], phase: str) -> Path:
        """Where the phase's per-participant file goes in ``directory``."""
        ...

    def participant_rows(
        self,
        rows: list[dict],
        base_url: str,
        phase: str,
        instructor: dict[tuple[str, str], str] | None = None,
    ) -> tuple[list[str], list[dict]]:
        """(header, one row per participant) of a phase from the assignments' rows (URLs of
        each session's video and poster, and with ``instructor`` ((phase, skill) -> id) the
        instructor clip's). Pure."""
        ...

    def write_participants(self, path: str | os.PathLike[str], header: list[str], rows: list[dict]) -> Path:
        """Write the per-participant file atomically; returns its path."""
        ...

    def read_participants(
        self, path: str | os.PathLike[str], *, pad_short_rows: bool = False
    ) -> ParticipantTable:
        """See :class:`~rlfd_study.study.participant_files.ParticipantFiles`."""
        ...

    # -- results: what ``analyze`` reads, ``simulate-responses`` writes

    def read_results(self, path: str | os.PathLike[str]) -> ResultsExport:
        """The platform's results export, read and its columns checked (an ``InputError``
        at line 1 when the file is not such an export, saying what it looks like instead)."""
        ...

    def results_export(
        self,
        cfg: StudyConfig,
        submissions: list[Submission],
        inputs: pd.DataFrame,
        rng: np.random.Generator,
        posting: SimulatedPosting,
    ) -> pd.DataFrame:
        """The export the platform would give for ``submissions`` (in file order), every cell
        a string: ``inputs`` is the per-participant file (indexed by participant id), ``rng``
        draws what the platform makes up (deterministic for a seed). :meth:`read_results`
        reads it back."""
        ...

    # -- workers: ``analyze --exclude-workers`` and ``qualify-workers``

    def read_worker_list(self, path: str | os.PathLike[str]) -> list[str]:
        """Participant ids on the platform listed in a file (an earlier results export or
        the platform's own list), in file order without repeats; none is an ``InputError``."""
        ...

    def qualification_table(self, workers: list[str], qualification: str, score: int = 1) -> pd.DataFrame:
        """The file the platform's site takes to grant ``qualification`` to ``workers``
        (so that a later batch can exclude or invite them)."""
        ...

    def qualification_text(self, workers: list[str], qualification: str, score: int = 1) -> str:
        """The text of the file ``qualify-workers`` writes: :meth:`qualification_table` as
        the platform's site takes it (MTurk: its worker CSV; Prolific: a block list, one id a line)."""
        ...
