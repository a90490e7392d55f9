"""``rlfd-study init DIR``: the paper's study, commented, for a user who has only the wheel.

The study is the bundled ``rlfd_study/data/configs/study.yaml`` (the repository's
``configs/study.yaml``, byte for byte), written to ``DIR/configs/study.yaml``: the same
place it has in the repository, so its relative paths (``mocap.dir: ../mocap``,
``output.dir: ../out/study``) and the commands in its comments (run from DIR) hold as
written, with nothing rewritten. An existing file is never overwritten unless asked.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from rlfd_study.errors import InputError

#: where ``init`` writes the study, relative to DIR (its place in the repository)
STUDY_FILE = Path("configs") / "study.yaml"


def write_study(directory: Path, *, force: bool = False) -> Path:
    """Copy the bundled paper study to ``directory/configs/study.yaml``; an existing file
    is an InputError unless ``force``."""
    from rlfd_study.data import PAPER_STUDY
    from rlfd_study.fileio import atomic_path

    target = Path(directory) / STUDY_FILE
    if (target.exists() or target.is_symlink()) and not force:
        raise InputError("already exists; not overwritten (give --force to replace it)", file=target)
    if target.is_dir():
        raise InputError("is a folder; remove it or choose another DIR", file=target)
    with atomic_path(target) as tmp:
        shutil.copyfile(PAPER_STUDY, tmp)
    return target


def next_steps(study: Path) -> list[str]:
    """What to run after ``init``: fetch the clips into the study's ``mocap.dir``, validate,
    render into its ``output.dir`` (both read from the written file)."""
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    clips, videos = (_shown(cfg.resolve(d)) for d in (cfg.mocap.dir, cfg.output.dir))
    return [
        "next:",
        f"  rlfd-study mocap fetch --dest {clips}    # the paper's CMU clips, into mocap.dir of the study",
        f"  rlfd-study validate {study}",
        f"  rlfd-study render {study}    # the videos, into {videos}",
        "every setting: rlfd-study config --schema",
    ]


def _shown(path: Path) -> Path:
    """``path`` relative to the working directory when it is below it."""
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path
