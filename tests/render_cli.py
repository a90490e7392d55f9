"""The ``rlfd-study render-one`` command lines the tests run."""

from __future__ import annotations

from pathlib import Path


def render_one_argv(study: Path, mode: str, out: Path, *options: str, skill: str = "wave") -> list[str]:
    """``render-one STUDY --skill SKILL --mode MODE [OPTIONS] --out OUT`` as CliRunner arguments."""
    return ["render-one", str(study), "--skill", skill, "--mode", mode, *options, "--out", str(out)]
