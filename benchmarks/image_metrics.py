"""Image quality figures for the render benchmark: each candidate against a reference
rendering of the same frames (pure numpy/scipy, no I/O).

* SSIM (Wang et al. 2004, Gaussian window sigma 1.5, on luma), over the whole frame and
  over the thin-limb mask;
* PSNR over the whole frame (RGB);
* flicker: RMS over the thin-limb mask of the difference between the candidate's and
  the reference's frame-to-frame change in luma (0-255). Edges that crawl (a silhouette
  stepping by whole pixels while the limb moves smoothly) change more from frame to
  frame than the reference's; motion both share cancels out.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import binary_dilation, gaussian_filter


def luma(frames: np.ndarray) -> np.ndarray:
    f = np.asarray(frames, dtype=np.float64)
    return f[..., 0] * 0.299 + f[..., 1] * 0.587 + f[..., 2] * 0.114


def ssim_map(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-pixel SSIM of two (H, W, 3) frames (luma)."""
    x, y = luma(a), luma(b)
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    mx, my = gaussian_filter(x, 1.5), gaussian_filter(y, 1.5)
    vx = gaussian_filter(x * x, 1.5) - mx * mx
    vy = gaussian_filter(y * y, 1.5) - my * my
    cov = gaussian_filter(x * y, 1.5) - mx * my
    return ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))


def thin_mask(geom_ids: np.ndarray, thin_geoms: np.ndarray, grow: int = 2) -> np.ndarray:
    """(T, H, W) bool: pixels showing a thin geom, grown by ``grow`` pixels to take in its edges."""
    hit = np.isin(geom_ids, thin_geoms)
    return np.stack([binary_dilation(h, iterations=grow) for h in hit])


def quality(frames: np.ndarray, ref: np.ndarray, thin: np.ndarray) -> dict[str, float]:
    """SSIM, thin-limb SSIM, PSNR (dB) and thin-limb flicker of ``frames`` (T, H, W, 3) vs ``ref``."""
    maps = [ssim_map(f, r) for f, r in zip(frames, ref)]
    ssim = float(np.mean([m.mean() for m in maps]))
    ssim_thin = float(np.mean([m[k].mean() for m, k in zip(maps, thin) if k.any()]))
    mse = float(np.mean((np.asarray(frames, np.float64) - ref) ** 2))
    psnr = 10 * np.log10(255.0**2 / max(mse, 1e-12))
    dc, dr = np.diff(luma(frames), axis=0), np.diff(luma(ref), axis=0)
    mask = thin[1:] | thin[:-1]
    flicker = float(np.sqrt(np.mean(((dc - dr) ** 2)[mask]))) if mask.any() else float("nan")
    return {"ssim": ssim, "ssim_thin": ssim_thin, "psnr": float(psnr), "flicker": flicker}


def downsample(frames: np.ndarray, k: int) -> np.ndarray:
    """Box-filter (T, kH, kW, 3) frames down by ``k`` (k x k supersampling)."""
    t, h, w, c = frames.shape
    return frames.reshape(t, h // k, k, w // k, k, c).mean(axis=(2, 4))
