"""What to tell someone whose motion file is not there: a file the clip catalog lists can
be downloaded (``rlfd-study mocap fetch``); any other name is most likely a typo, so the
nearest motion files that are there are named instead (difflib)."""

from __future__ import annotations

import difflib
from collections.abc import Collection, Iterable
from pathlib import Path

#: The files a study skill's ``file:``/``asf:`` can name.
MOTION_SUFFIXES = (".amc", ".asf", ".bvh")


def nearest_files(name: str, dirs: Iterable[Path], n: int = 3) -> list[str]:
    """The motion files in ``dirs`` whose names are closest to ``name``, best first (at most
    ``n``; difflib's ratio >= 0.6, its default threshold for a typo)."""
    present = sorted(
        {p.name for d in dirs if d.is_dir() for p in d.iterdir() if p.suffix.lower() in MOTION_SUFFIXES}
    )
    return difflib.get_close_matches(name, present, n=n)


def typo_hint(name: str, dirs: list[Path], catalog_files: Collection[str]) -> str | None:
    """How a "not found" message about the motion file ``name`` ends when ``mocap fetch``
    cannot help (``name`` is no file of the catalog): the nearest names in the searched
    ``dirs``, else that none is near. None for a file of the catalog (the caller says fetch)."""
    if name in catalog_files:
        return None
    searched = ", ".join(str(d) for d in dirs)
    close = nearest_files(name, dirs)
    if close:
        return f"did you mean {' or '.join(close)}? (searched {searched}; {name} is not in the clip catalog)"
    return f"no motion file of a similar name in {searched} ({name} is not in the clip catalog)"
