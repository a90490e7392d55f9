"""The per-participant files of a study folder, as the study layer reads them.

``counterbalance`` writes one file per phase through the study's recruiting platform
(:mod:`rlfd_study.platforms`; MTurk's is ``mturk_batch_<phase>.csv``): one row per
participant with the URLs of their videos in session order. The study layer sits below
the platforms and never imports them: ``manifest check`` and ``render``'s stale-file
warnings are handed the platform as a value and use only what :class:`ParticipantFiles`
declares (:class:`rlfd_study.platforms.base.Platform` extends it, so every platform has it).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, cast

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class ParticipantTable:
    """A per-participant file read back: its ``columns``, ``frame`` (all cells strings) and
    the CSV ``lines`` of its rows."""

    path: Path
    columns: list[str]
    frame: pd.DataFrame
    lines: list[int]

    @property
    def url_columns(self) -> list[str]:
        """The columns holding a hosted file's URL (videos, posters, instructor clips)."""
        return [c for c in self.columns if "url_" in c]

    def rows(self) -> list[dict[str, str]]:
        return cast("list[dict[str, str]]", self.frame.to_dict("records"))  # every cell read as text


class ParticipantFiles(Protocol):
    """Where a platform keeps its per-participant files and how they read back."""

    #: the shell pattern of every such file in a folder (said in messages)
    participant_glob: str

    def participant_files(self, directory: str | os.PathLike[str]) -> list[Path]:
        """Every per-participant file in ``directory`` (any phase), sorted by name; none: ``[]``."""
        ...

    def read_participants(
        self, path: str | os.PathLike[str], *, pad_short_rows: bool = False
    ) -> ParticipantTable:
        """One such file, checked (an :class:`~rlfd_study.errors.InputError` with file and line
        when it is not one); ``pad_short_rows``: a row with fewer cells than the header has
        them empty instead of being an error (for checks that report empty URLs)."""
        ...
