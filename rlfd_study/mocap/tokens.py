"""What the ASF/AMC and BVH readers share: reading a clip file as text and parsing a number,
each with one message for what goes wrong."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rlfd_study.errors import InputError


def parse_number(tok: str, path: str, line: int, what: str) -> float:
    """``tok`` as a finite float, else an :class:`InputError` naming file, line and field."""
    try:
        v = float(tok)
    except ValueError:
        raise InputError(f"expected a number for {what}, got {tok!r}", file=path, line=line) from None
    if not np.isfinite(v):
        raise InputError(f"expected a finite number for {what}, got {tok!r}", file=path, line=line)
    return v


def read_clip_text(path: str | os.PathLike[str], kind: str, what: str = "text") -> str:
    """The file as UTF-8 text; InputError ``<kind> file not found`` or ``cannot read the
    <kind> file as <what>: ...``."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{kind} file not found", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the {kind} file as {what}: {exc}", file=str(path)) from None
