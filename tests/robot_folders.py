"""The tests' robot folders: written from their files' texts."""

from __future__ import annotations

from pathlib import Path


def write_robot_folder(root: Path, files: dict[str, str], name: str = "panbot") -> Path:
    """``root/name`` holding each ``files`` entry (file name -> text)."""
    folder = root / name
    folder.mkdir()
    for file, text in files.items():
        (folder / file).write_text(text)
    return folder
