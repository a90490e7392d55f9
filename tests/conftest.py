"""Shared test fixtures: where the real CMU clips are, and skips with a clear reason; rows of a made-up stimuli.csv."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
#: The real CMU clips (never committed): ../shared/mocap/cmu, or $RLFD_MOCAP_DIR.
CMU_DIR = Path(os.environ.get("RLFD_MOCAP_DIR", SHARED / "mocap" / "cmu"))
CHROMIUM = Path("/usr/bin/chromium")

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def cmu_dir() -> Path:
    """Directory of the real CMU clips; skips the test where it is missing."""
    if not (CMU_DIR / "13.asf").exists():
        pytest.skip(
            f"real CMU clips not found in {CMU_DIR} (set RLFD_MOCAP_DIR or place ../shared beside the checkout)"
        )
    return CMU_DIR


@pytest.fixture(scope="session")
def chromium_path() -> str:
    """Debian's chromium for Playwright; skips the test where it is missing."""
    if not CHROMIUM.exists() or shutil.which("chromium") is None:
        pytest.skip("/usr/bin/chromium is missing (apt-get install chromium; CI installs it)")
    try:
        import playwright  # noqa: F401
    except ImportError:
        pytest.skip("playwright is not installed (pip install -e '.[dev]')")
    return str(CHROMIUM)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


def _manifest_row(sid: str, **columns) -> dict:
    row = dict(
        stimulus_id=sid,
        file=f"{sid}.mp4",
        sha256="a" * 64,
        bytes=10,
        frames=90,
        fps=30.0,
        width=320,
        height=180,
        duration_s=3.0,
        phase="main",
        skill="wave",
        mode="AI",
        delay_s=0.5,
        camera="staged",
        seed=1,
        inputs_sha256="b" * 64,
    )
    return {**row, **columns}


@pytest.fixture
def manifest_row():
    """Rows of a stimuli.csv with every column filled (a made-up video): ``manifest_row(sid,
    column=value, ...)``, the keywords replacing columns."""
    return _manifest_row
