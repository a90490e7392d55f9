"""MTurk's worker files: the lists ``analyze --exclude-workers`` and ``qualify-workers`` read,
and the requester site's worker CSV that ``qualify-workers`` writes."""

from __future__ import annotations

import os
import re

import pandas as pd

from rlfd_study.errors import InputError
from rlfd_study.platforms.id_list import IdListFormat, read_id_list

#: qualification names the requester site accepts
_QUALIFICATION = re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.-]{0,99}")
_WORKER_ID = re.compile(r"[A-Za-z0-9_.@-]{1,64}")


#: MTurk's lists: a results CSV (MTurk's or Turkle's ``WorkerId``), the requester site's worker CSV
#: (``Worker ID``) or one WorkerId per line
WORKER_LIST = IdListFormat(
    columns=("WorkerId", "Worker ID"),
    pattern=_WORKER_ID,
    label="the worker list",
    expected="a WorkerId",
    plural="WorkerIds",
    hint="give a results CSV with a WorkerId column or a text file with one WorkerId per line",
)


def read_worker_list(path: str | os.PathLike[str]) -> list[str]:
    """WorkerIds listed in a file: an earlier batch's results CSV (MTurk's or Turkle's, its
    ``WorkerId`` column), the requester site's worker CSV (``Worker ID``), or plain text with
    one WorkerId per line (blank lines and ``#`` comments skipped)."""
    return read_id_list(path, WORKER_LIST)


def qualification_upload(workers: list[str], qualification: str, score: int = 1) -> pd.DataFrame:
    """The requester site's worker CSV ("Manage > Workers > Upload CSV"): ``Worker ID`` and
    ``UPDATE-<qualification name>`` = ``score`` for each worker, which assigns the qualification
    (a name the site would refuse is an ``InputError`` at ``--qualification``)."""
    if not _QUALIFICATION.fullmatch(qualification):
        raise InputError(
            "expected a qualification name of letters, digits, spaces, '_', '.', '-' "
            f"(as created on the requester site), got {qualification!r}",
            field="--qualification",
        )
    return pd.DataFrame({"Worker ID": workers, f"UPDATE-{qualification}": [str(score)] * len(workers)})
