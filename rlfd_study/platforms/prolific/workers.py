"""Prolific's participant lists: the ids ``analyze --exclude-workers`` reads (Turkle's results of a
Prolific study, or one id a line) and the block list ``qualify-workers`` writes (one id a line, as
Prolific's custom block list takes them: Study > Audience > Screeners > Custom blocklist)."""

from __future__ import annotations

import os
import re

from rlfd_study.platforms.id_list import IdListFormat, read_id_list
from rlfd_study.platforms.prolific.results import PID_COLUMN

#: a Prolific participant id (24 hex digits on Prolific; letters and digits accepted)
_PID = re.compile(r"[A-Za-z0-9_-]{1,64}")


#: Prolific's lists: Turkle's results of a Prolific study (``Answer.PROLIFIC_PID``), Prolific's
#: own export (``Participant id``) or one id per line
PROLIFIC_LIST = IdListFormat(
    columns=(PID_COLUMN, "Participant id", "PROLIFIC_PID"),
    pattern=_PID,
    label="the Prolific id list",
    expected="a Prolific id",
    plural="Prolific ids",
    hint=f"give Turkle's results of a Prolific study ({PID_COLUMN}) or a text file with one Prolific id per line",
)


def read_worker_list(path: str | os.PathLike[str]) -> list[str]:
    """Prolific ids listed in a file: Turkle's results CSV of a Prolific study (its
    ``Answer.PROLIFIC_PID`` column), Prolific's own export (``Participant id``), or plain text
    with one id per line (blank lines and ``#`` comments skipped)."""
    return read_id_list(path, PROLIFIC_LIST)


def block_list(workers: list[str]) -> str:
    """The block list: one Prolific id a line."""
    return "".join(f"{w}\n" for w in workers)
