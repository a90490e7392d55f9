"""One writer per output folder: an advisory ``fcntl`` lock on ``OUT/.rlfd-study.lock``.

``render`` (per manifest: each ``--shard`` has its own, so a job array still runs in
parallel) and ``counterbalance`` hold it while they write. A second run into the same
folder waits for the first (saying who holds it) or, with ``wait=False``, refuses with
that message. The kernel releases the lock when its holder exits, however it exits, so a
killed run never leaves the folder locked.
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
