"""Render quality settings: edge anti-aliasing and the shadow map, measured by
``benchmarks/bench_render.py`` against a 16-samples-per-pixel reference.

On Mesa's llvmpipe, MSAA 4x doubles the cost of a whole frame (every colour pass is
shaded per sample), while the scene's fixed costs (geometry drawn in three passes:
shadow depth, main, shadow light) do not scale with pixels. :func:`fxaa` is the
cheaper edge filter: Lottes' FXAA ("PC console" variant) on the finished RGB frame,
a few milliseconds per 1280x720 frame on one core; it softens the staircase on the
silhouettes of thin limbs that MSAA was turned on for, but cannot recover sub-pixel
coverage the way MSAA does (the benchmark prints how much of the crawl each removes).

``ANTIALIAS``: name -> (MuJoCo ``offsamples``, post filter or None).
"""

from __future__ import annotations

from collections.abc import Callable

import numba
import numpy as np

#: shadow map texels per side when the study does not say (render.shadow_size)
DEFAULT_SHADOW_SIZE = 1024
#: render.antialias when the study does not say
DEFAULT_ANTIALIAS = "fxaa"


@numba.njit(cache=True, inline="always")
def _tap(img, fy, fx, c):
    """Bilinear sample of channel ``c`` at row ``fy``, column ``fx`` (clamped to the frame)."""
    h, w = img.shape[0], img.shape[1]
    fy = min(max(fy, 0.0), h - 1.0)
    fx = min(max(fx, 0.0), w - 1.0)
    y0, x0 = int(fy), int(fx)
    y1, x1 = min(y0 + 1, h - 1), min(x0 + 1, w - 1)
    ay, ax = fy - y0, fx - x0
    return (1.0 - ay) * ((1.0 - ax) * img[y0, x0, c] + ax * img[y0, x1, c]) + ay * (
        (1.0 - ax) * img[y1, x0, c] + ax * img[y1, x1, c]
    )


@numba.njit(cache=True)
def _fxaa(img, out, threshold, threshold_min, span_max):
    h, w = img.shape[0], img.shape[1]
    luma = np.empty((h, w), np.float32)
    for y in range(h):
        for x in range(w):
            luma[y, x] = (0.299 * img[y, x, 0] + 0.587 * img[y, x, 1] + 0.114 * img[y, x, 2]) * (1.0 / 255.0)
    a = np.empty(3)
    b = np.empty(3)
    for y in range(1, h - 1):
        for x in range(1, w - 1):
            m = luma[y, x]
            nw, ne, sw, se = luma[y - 1, x - 1], luma[y - 1, x + 1], luma[y + 1, x - 1], luma[y + 1, x + 1]
            lo = min(m, min(min(nw, ne), min(sw, se)))
            hi = max(m, max(max(nw, ne), max(sw, se)))
            if hi - lo < max(threshold * hi, threshold_min):
                continue  # no edge here: most pixels stop at this test
            # the edge runs along (dx, dy) in (columns, rows); blend along it, not across
            dx = -((nw + ne) - (sw + se))
            dy = (nw + sw) - (ne + se)
            reduce = max((nw + ne + sw + se) * (0.25 / 8.0), 1.0 / 128.0)
            rcp = 1.0 / (min(abs(dx), abs(dy)) + reduce)
            dx = min(span_max, max(-span_max, dx * rcp))
            dy = min(span_max, max(-span_max, dy * rcp))
            for c in range(3):
                a[c] = 0.5 * (
                    _tap(img, y - dy / 6.0, x - dx / 6.0, c) + _tap(img, y + dy / 6.0, x + dx / 6.0, c)
                )
                b[c] = 0.5 * a[c] + 0.25 * (
                    _tap(img, y - dy * 0.5, x - dx * 0.5, c) + _tap(img, y + dy * 0.5, x + dx * 0.5, c)
                )
            lb = (0.299 * b[0] + 0.587 * b[1] + 0.114 * b[2]) * (1.0 / 255.0)
            pick = (
                a if (lb < lo or lb > hi) else b
            )  # the wide blend crossed another edge: keep the narrow one
            for c in range(3):
                out[y, x, c] = np.uint8(min(255.0, pick[c] + 0.5))


def fxaa(
    frame: np.ndarray, *, threshold: float = 0.125, threshold_min: float = 1.0 / 24.0, span_max: float = 2.0
) -> np.ndarray:
    """A new (H, W, 3) uint8 frame with its luma edges anti-aliased (FXAA).

    A pixel is filtered where the luma range of it and its four diagonal neighbours
    exceeds ``threshold`` times the brightest of them and ``threshold_min`` (so the
    floor's faint checker and flat areas stay untouched); it is then blended along the
    edge over up to ``span_max`` pixels. Deterministic: the same frame gives the same bytes.
    """
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(f"expected an (H, W, 3) uint8 frame, got {frame.shape} {frame.dtype}")
    img = np.ascontiguousarray(frame)
    out = img.copy()
    _fxaa(img, out, float(threshold), float(threshold_min), float(span_max))
    return out


#: render.antialias -> (MuJoCo offscreen MSAA samples, filter applied to every finished frame)
ANTIALIAS: dict[str, tuple[int, Callable[[np.ndarray], np.ndarray] | None]] = {
    "fxaa": (0, fxaa),
    "msaa4": (4, None),
    "none": (0, None),
}


def msaa_samples(antialias: str | bool) -> int:
    """MuJoCo ``<quality offsamples>`` for a ``render.antialias`` name (True = msaa4, False = none)."""
    if isinstance(antialias, bool):
        return 4 if antialias else 0
    return ANTIALIAS[antialias][0]


def post_filter(antialias: str | bool) -> Callable[[np.ndarray], np.ndarray] | None:
    """The filter every finished frame goes through for this setting, or None."""
    if isinstance(antialias, bool):
        return None
    return ANTIALIAS[antialias][1]
