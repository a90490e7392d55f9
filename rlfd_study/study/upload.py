"""What to host: the upload rule of a study output folder.

Only ``videos/<id>.mp4`` and ``videos/<id>.poster.png`` of the rows of ``stimuli.csv``
(:func:`upload_files`); never ``stimuli.csv``, ``assignments.csv``, ``blinding.secret``, the
contact sheets or the scene files (in ``review/``), which reveal the conditions.
"""

from __future__ import annotations

import os
from pathlib import Path

from rlfd_study.errors import InputError
from rlfd_study.study.manifest import MANIFEST, read_manifest

#: the files of a manifest row that are hosted, by suffix after the id
UPLOAD_SUFFIXES = (".mp4", ".poster.png")


def upload_files(out: str | os.PathLike[str]) -> list[Path]:
    """Exactly the files to host at ``stimuli_base_url``: each manifest row's MP4 and poster."""
    out = Path(out)
    files = []
    for r in read_manifest(out / MANIFEST):
        video = out / r["file"]
        for suf in UPLOAD_SUFFIXES:
            p = video.with_name(video.name[: -len(".mp4")] + suf)
            if not p.is_file():
                raise InputError(
                    f"{p.relative_to(out)} is missing; run `rlfd-study render` again",
                    file=out / MANIFEST,
                    line=r["_line"],
                )
            files.append(p)
    return files
