"""Number parsing shared by the ASF/AMC and BVH readers: one message for a bad number."""
from __future__ import annotations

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
