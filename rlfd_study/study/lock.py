"""One writer per output folder: an advisory ``fcntl`` lock on ``OUT/.rlfd-study.lock``.

``render`` (per manifest: each ``--shard`` has its own, so a job array still runs in
parallel) and ``counterbalance`` hold it while they write. A second run into the same
folder waits for the first (saying who holds it) or, with ``wait=False``, refuses with
that message. The kernel releases the lock when its holder exits, however it exits, so a
killed run never leaves the folder locked.

The folder's hidden temporary files have one lock of their own (:func:`temporary_files_lock`),
shared by every render into the folder whatever its writer lock.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from rlfd_study.errors import InputError
from rlfd_study.fileio import write_error

LOCK = ".rlfd-study.lock"


def _holder(fh) -> str:
    try:
        fh.seek(0)
        info = json.loads(fh.read() or "{}")
        return f"pid {info.get('pid')} on {info.get('host')}, {info.get('command', 'a run')}, since {info.get('since')}"
    except (OSError, ValueError):
        return "another run"


@contextlib.contextmanager
def output_lock(
    out: str | os.PathLike[str],
    *,
    name: str = LOCK,
    wait: bool = True,
    command: str = "",
    log: Callable[[str], None] = print,
    poll_s: float = 0.2,
) -> Iterator[None]:
    """Hold the lock of ``out`` for the block; wait for it (``wait``) or refuse."""
    import fcntl

    path = Path(out) / name
    try:
        fh = open(path, "a+", encoding="utf-8")
    except OSError as exc:
        raise write_error(path, exc, "cannot create the lock file of the output folder") from None
    try:
        said = False
        while True:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                who = _holder(fh)
                if not wait:
                    raise InputError(
                        f"another run is writing to this folder ({who}); wait for it to finish, "
                        "or run without --no-wait to wait for it",
                        file=Path(out),
                    ) from None
                if not said:
                    log(
                        f"waiting for the other run writing to {out} ({who}) to finish; Ctrl-C to stop waiting"
                    )
                    said = True
                time.sleep(poll_s)
        fh.seek(0)
        fh.truncate()
        fh.write(
            json.dumps(
                {
                    "pid": os.getpid(),
                    "host": socket.gethostname(),
                    "command": command,
                    "since": time.strftime("%Y-%m-%d %H:%M:%S"),
                }
            )
        )
        fh.flush()
        yield
    finally:
        fh.close()  # releases the lock


#: the lock of the folder's temporary files: every render holds it shared while it writes
#: them, and a leftover is deleted only by a run that holds it alone
TEMP_LOCK = ".rlfd-study.temp.lock"


@contextlib.contextmanager
def temporary_files_lock(out: str | os.PathLike[str], clean: Callable[[], None]) -> Iterator[bool]:
    """Hold the temporary-files lock of ``out`` shared for the block; first run ``clean``
    (delete the leftovers of killed runs) only when no other run holds it, so no live run's
    hidden ``.part.mp4`` or ``.tmp`` file is ever taken for a leftover (an unsharded run and
    the shards of a job array into one folder each hold their own writer lock, but all share
    this one). Yields whether ``clean`` ran."""
    import fcntl

    path = Path(out) / TEMP_LOCK
    try:
        fh = open(path, "a+", encoding="utf-8")
    except OSError as exc:
        raise write_error(path, exc, "cannot create the lock file of the output folder") from None
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            alone = True
        except BlockingIOError:
            alone = False
        if alone:
            clean()
        # shared from here on (blocks only while another run is cleaning: it writes nothing else)
        fcntl.flock(fh.fileno(), fcntl.LOCK_SH)
        yield alone
    finally:
        fh.close()  # releases the lock
