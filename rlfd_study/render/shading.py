"""A measure of shadow acne: specks and saw-teeth in a rendered shadow, not its real edges.

Shadow acne (dark specks on lit cloth, a stepped shadow edge) is detail narrower than about
two pixels in the *shadow factor*: the frame rendered with shadows divided by the same frame
rendered without them (1 = lit, < 1 = in shadow), which cancels the shading, the colours
and the geometry's own edges. A 5 x 5 median keeps real shadows (regions, straight or
smoothly curved edges) and removes features narrower than about 2 px, so the pixels where
the shadow factor differs from its median by more than ``threshold`` are the acne.
Pure numpy/scipy on frames; :func:`speckle_fraction` is what tests/test_shading.py checks.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import binary_erosion, median_filter


def shadow_factor(lit: np.ndarray, unlit: np.ndarray) -> np.ndarray:
    """Per-pixel brightness ratio (H, W) of a frame with shadows to the same without."""
    a = np.asarray(lit, float).mean(axis=-1)
    b = np.asarray(unlit, float).mean(axis=-1)
    return np.clip(a / np.maximum(b, 1.0), 0.0, 1.5)


def body_mask(unlit: np.ndarray, erode: int = 3) -> np.ndarray:
    """Pixels of the instructor's shirt (blue) and skin (warm) in a frame, minus a border."""
    f = np.asarray(unlit, float) / 255.0
    r, g, b = f[..., 0], f[..., 1], f[..., 2]
    mask = ((b > r + 0.15) & (b > g + 0.05)) | ((r > b + 0.15) & (r > 0.5))
    return binary_erosion(mask, iterations=erode)


def speckle_fraction(
    lit: np.ndarray, unlit: np.ndarray, mask: np.ndarray | None = None, threshold: float = 0.08
) -> float:
    """Fraction of ``mask`` pixels (default: :func:`body_mask`) that are shadow acne."""
    s = shadow_factor(lit, unlit)
    m = body_mask(unlit) if mask is None else np.asarray(mask, bool)
    if not m.any():
        return 0.0
    d = np.abs(s - median_filter(s, size=5))
    return float(np.mean(d[m] > threshold))
