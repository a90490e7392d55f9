"""The files the package reads at run time, shipped inside it (``package-data``).

``robots/<name>/``: one folder per robot (as MuJoCo Menagerie has it): its MJCF, the scene
that includes it, the human-to-robot joint correspondence and ``robot.yaml`` (joint table,
rest pose, envelope, groups), read by :mod:`rlfd_study.robot.description`.
``mocap/``: the clip catalog (``catalog.yaml``) and the generated demo motion
(``demo_wave.bvh``). ``configs/``: the paper's study that ``rlfd-study init`` writes
(``study.yaml``, a byte-for-byte copy of the repository's ``configs/study.yaml``, the one
that is edited; a test fails when they differ). They are found through
:mod:`importlib.resources`, so an installed wheel works wherever it lands; a study's own
robot, correspondence or catalog is a path in its YAML instead. The MJCF scene includes files by relative path and MuJoCo reads
files, so the package must be installed as files (a wheel is), not imported from a zip.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def bundled(*parts: str) -> Path:
    """The file system path of a bundled file, e.g. ``bundled("mocap", "demo_wave.bvh")``."""
    res = files(__name__).joinpath(*parts)
    if not isinstance(res, Path):
        raise RuntimeError(
            f"rlfd_study/data/{'/'.join(parts)} is not a file on disk (zipped install?); "
            "install rlfd-study as files, e.g. `pip install rlfd-study`"
        )
    return res


ROBOTS_DIR = bundled("robots")
MOCAP_DIR = bundled("mocap")
CATALOG = MOCAP_DIR / "catalog.yaml"
DEMO_BVH = MOCAP_DIR / "demo_wave.bvh"
PAPER_STUDY = bundled("configs", "study.yaml")
