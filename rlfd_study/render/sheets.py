"""A stimulus at a glance: the poster (first frame) and a contact sheet (evenly spaced frames).

The contact sheet is one row of thumbnails with their times underneath, like the paper's
Fig. sys-test, so a researcher can check a stimulus without playing it. Files are written
under a temporary name in the same directory, then renamed.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

#: thumbnails on a contact sheet
SHEET_FRAMES = 6


def sheet_indices(n_frames: int, count: int = SHEET_FRAMES) -> np.ndarray:
    """Frame indices of the contact sheet: ``count`` evenly spaced, first and last included."""
    if n_frames <= 0:
        return np.zeros(0, dtype=int)
    return np.unique(np.round(np.linspace(0, n_frames - 1, min(count, n_frames))).astype(int))


def _save_png(image: object, path: Path) -> Path:
    from rlfd_study.fileio import atomic_path

    with atomic_path(path) as tmp:
        image.save(tmp, format="PNG")  # type: ignore[attr-defined]
    return path


def write_poster(frame: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """The first frame as a full-size PNG (also usable as the ``<video poster>``)."""
    from PIL import Image

    return _save_png(Image.fromarray(np.ascontiguousarray(frame)), Path(path))


def write_contact_sheet(
    frames: list[np.ndarray], times_s: list[float], path: str | os.PathLike[str], *, thumb_width: int = 320
) -> Path:
    """One row of thumbnails (``thumb_width`` wide each) with ``t = ... s`` labels below."""
    from PIL import Image, ImageDraw, ImageFont

    if not frames:
        raise ValueError("a contact sheet needs at least one frame")
    h, w = frames[0].shape[:2]
    tw = min(thumb_width, w)
    th = max(2, round(h * tw / w))
    gap, label_h = 4, 22
    sheet = Image.new(
        "RGB", (len(frames) * tw + (len(frames) + 1) * gap, th + label_h + 2 * gap), (255, 255, 255)
    )
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default()
    for k, (frame, t) in enumerate(zip(frames, times_s)):
        x = gap + k * (tw + gap)
        sheet.paste(
            Image.fromarray(np.ascontiguousarray(frame)).resize((tw, th), Image.Resampling.LANCZOS), (x, gap)
        )
        draw.text((x + 2, gap + th + 4), f"t = {t:.2f} s", fill=(40, 40, 40), font=font)
    return _save_png(sheet, Path(path))
