"""One entry point for every motion file: :func:`load_motion` dispatches on the suffix.

``.amc`` needs its subject's ASF (``asf=``; when omitted, ``<subject>.asf`` beside the
AMC is used, e.g. ``13_17.amc`` -> ``13.asf``); ``.asf`` alone gives the rest pose as a
one-frame motion; ``.bvh`` takes ``scale`` (meters per file unit or a unit name) and
``up`` (see :mod:`rlfd_study.mocap.bvh` for what is detected when they are not given). :func:`require_clip_file` is the one message for a clip
that is not there yet.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Motion

FETCH_HINT = "download the catalog's clips with `rlfd-study mocap fetch` (or set RLFD_MOCAP_DIR to a folder holding them)"


def require_clip_file(path: str | Path, what: str = "motion clip") -> Path:
    """``path`` if it exists, else an :class:`InputError` naming it and the fetch command."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} not found: {p}; {FETCH_HINT}", file=str(p))
    return p


def subject_asf(amc: str | Path) -> Path:
    """The ASF a CMU AMC goes with: ``<dir>/<subject>.asf`` for ``<subject>_<trial>.amc``."""
    p = Path(amc)
    return p.with_name(p.stem.split("_")[0] + ".asf")


def load_motion(
    path: str | Path,
    asf: str | Path | None = None,
    *,
    scale: float | str | None = None,
    fps: float | None = None,
    drop_tpose: bool | None = None,
    up: str | None = None,
) -> Motion:
    """Read ``path`` (.amc with ``asf``, .asf, .bvh) into a :class:`Motion`.

    ``fps`` sets the frame rate of AMC files (CMU: 120, the default) and overrides a BVH
    Frame Time; ``up`` (``y``/``z``) and ``scale`` override a BVH's detected up axis and unit
    (an ASF says both). Every bad input raises :class:`InputError` with file and line.
    """
    from rlfd_study.mocap import asf_amc

    p = Path(path)
    suffix = p.suffix.lower()
    if fps is not None and not (fps > 0 and math.isfinite(fps)):
        raise InputError(f"frame rate must be positive, got {fps}", field="fps")
    if suffix == ".amc":
        return _load_amc(p, asf, fps)
    if suffix == ".asf":
        require_clip_file(p, "ASF skeleton")
        return asf_amc.rest_motion(asf_amc.read_asf(p), fps or asf_amc.CMU_FPS)
    if suffix == ".bvh":
        return _load_bvh(p, fps, scale=scale, up=up, drop_tpose=drop_tpose)
    raise InputError(
        f"unknown motion file type {p.suffix!r}; expected .amc (with .asf), .asf or .bvh", file=str(p)
    )


def _load_amc(p: Path, asf: str | Path | None, fps: float | None) -> Motion:
    """An AMC with the given ASF, else ``<subject>.asf`` beside it (said when missing)."""
    from rlfd_study.mocap import asf_amc

    require_clip_file(p)
    skel = Path(asf) if asf is not None else subject_asf(p)
    if not skel.is_file():
        hint = "" if asf is not None else f" (an AMC needs its subject's ASF; pass --asf, looked for {skel})"
        raise InputError(f"ASF skeleton file not found: {skel}{hint}", file=str(skel))
    return asf_amc.read_amc(p, skel, fps=fps or asf_amc.CMU_FPS)


def _load_bvh(
    p: Path, fps: float | None, *, scale: float | str | None, up: str | None, drop_tpose: bool | None
) -> Motion:
    """A BVH at ``fps`` instead of its Frame Time when given."""
    from rlfd_study.mocap import bvh

    require_clip_file(p)
    motion = bvh.read_bvh(p, scale=scale, up=up, drop_tpose=drop_tpose)
    return motion if fps is None else replace(motion, fps=float(fps))
