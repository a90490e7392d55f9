"""Joint-angle trajectories of any robot: the velocity limit and a forward fill (pure numpy).

:class:`rlfd_study.robot.model.Robot` applies these with its own limits
(``Robot.rate_limit``); the joint tables themselves live in each robot's ``robot.yaml``.
"""

from __future__ import annotations

import numpy as np


def hold_last_valid(values: np.ndarray, valid: np.ndarray, fallback) -> np.ndarray:
    """Where ``valid`` (T,) is False, hold the last valid value of ``values`` (T, ...);
    ``fallback`` before the first one. A vectorised forward fill over frames."""
    values = np.asarray(values)
    idx = np.where(valid, np.arange(len(values)), -1)
    np.maximum.accumulate(idx, out=idx)
    held = (idx >= 0).reshape((-1,) + (1,) * (values.ndim - 1))
    return np.where(held, values[np.maximum(idx, 0)], fallback)


def rate_limit(
    angles: np.ndarray, velocity: np.ndarray, fps: float, start: np.ndarray | None = None
) -> np.ndarray:
    """Limit frame-to-frame change of a (T, n) trajectory to each joint's ``velocity`` (n,) rad/s.

    A sequential filter (each frame depends on the one before), vectorised over joints.
    ``start`` is the pose before the first frame (default: the first frame itself).
    """
    angles = np.asarray(angles, dtype=float)
    out = np.empty_like(angles)
    step = velocity / float(fps)
    prev = angles[0] if start is None else np.asarray(start, dtype=float)
    for t in range(angles.shape[0]):
        prev = prev + np.clip(angles[t] - prev, -step, step)
        out[t] = prev
    return out
