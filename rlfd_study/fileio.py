"""Nothing half-written: every output goes to a unique temporary file beside its target,
is made readable (0644: stimuli, manifests and reports are meant to be shared) and is
renamed into place only when complete; on any failure the temporary file is removed.

A write that fails for a reason the user can fix (a full disk, a read-only or foreign
folder, a path that is a file where a folder is needed, or the reverse) becomes an
:class:`~rlfd_study.errors.InputError` naming the path and what to do
(:func:`write_error`); :func:`check_output_dir` and :func:`check_output_file` find these
before anything is rendered.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from rlfd_study.errors import InputError, UnwritableDiskError

_ADVICE = {
    errno.ENOSPC: "the disk is full: free some space (or choose another output folder) and run again",
    errno.EDQUOT: "the disk quota is exceeded: free some space (or choose another output folder) and run again",
    errno.EROFS: "the file system is read-only: choose a writable output folder",
    errno.EACCES: "permission denied: choose a folder you can write to, or fix its permissions",
    errno.EPERM: "permission denied: choose a folder you can write to, or fix its permissions",
    errno.EISDIR: "this is a directory, not a file: give a file name",
    errno.ENOTDIR: "a part of this path is a file, not a folder: choose another path",
    errno.EEXIST: "a file of this name is in the way: move it or choose another path",
    errno.ENAMETOOLONG: "the path is too long: choose a shorter one",
}


def write_error(path: str | os.PathLike[str], exc: OSError, what: str = "cannot write") -> InputError:
    """An InputError for a failed write of ``path``: the OS reason and what to do."""
    advice = _ADVICE.get(exc.errno or 0, "check the path and the disk, then run again")
    reason = exc.strerror or str(exc)
    # a full or read-only disk: the next write fails the same way
    unwritable = exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS)
    return (UnwritableDiskError if unwritable else InputError)(f"{what}: {reason}; {advice}", file=path)


def check_output_dir(path: str | os.PathLike[str], field: str | None = None) -> Path:
    """Create ``path`` (and its parents) and prove it writable with a probe file, so a bad
    output folder is reported before anything is rendered. A file where the folder or one of
    its parents must be is named (the write itself would only say "File exists" or "Not a
    directory"); ``field``: the option that gave the path (``--out``), for the message."""
    path = Path(path)
    for part in (path, *path.parents):
        if part.exists():
            if not part.is_dir():
                where = "" if part == path else f" on the output folder's path {path}"
                raise InputError(
                    f"this is a file, not a folder{where}: choose another path (the folder is created "
                    "when missing)",
                    file=part,
                    field=field,
                )
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-probe.", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise write_error(path, exc, "cannot write into the output folder") from None
    return path


def check_output_file(path: str | os.PathLike[str]) -> Path:
    """The file ``path`` can be written: not a directory, its folder exists and is writable."""
    path = Path(path)
    if path.is_dir():
        raise InputError("this is a directory; give the file to write (e.g. out/clip.mp4)", file=path)
    if not path.parent.is_dir():
        what = "is a file" if path.parent.exists() else "does not exist"
        raise InputError(f"the folder of this file {what}; create the folder first", file=path)
    check_output_dir(path.parent)
    return path


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` if the block succeeds.

    The name is unique (``mkstemp``), so shards writing to one shared disk never collide.
    An OSError of the filesystem (full disk, read-only, permissions) is an InputError.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise write_error(path, exc) from None
    tmp = Path(name)
    try:
        try:
            yield tmp
            os.chmod(tmp, 0o644)  # mkstemp makes it private
            os.replace(tmp, path)
        except OSError as exc:
            if exc.errno in _ADVICE:
                raise write_error(path, exc) from None
            raise
    finally:
        tmp.unlink(missing_ok=True)


def atomic_write_text(path: str | os.PathLike[str], text: str, *, newline: str = "") -> Path:
    """Write ``text`` (UTF-8, flushed to disk) to ``path`` atomically; returns ``path``."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline=newline) as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)
