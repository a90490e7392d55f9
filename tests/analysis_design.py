"""A balanced assignments table for the analysis tests, independent of the study layer's
counterbalancing (so an analysis test cannot pass only because both share a bug)."""

from __future__ import annotations

import itertools

import pandas as pd

from rlfd_study.analysis import results as res

MODES = ["N", "A", "I", "AI"]
SKILLS = ["boxing", "rowing", "swimming", "frisbee"]


def design(n_main: int = 48, n_pilot: int = 30) -> pd.DataFrame:
    """Balanced Latin square: mode order from a Williams square, skill shifted by block."""
    williams = [[0, 1, 3, 2], [1, 2, 0, 3], [2, 3, 1, 0], [3, 0, 2, 1]]
    rows = []
    for p in range(n_main):
        order, shift = williams[p % 4], (p // 4) % 4
        for k, m in enumerate(order):
            skill = SKILLS[(m + shift) % 4]
            rows.append((f"M{p + 1:03d}", "main", k + 1, f"{MODES[m].lower()}_{skill}", skill, MODES[m], 1.0))
    orders = list(itertools.permutations([0.5, 1.0, 2.0]))
    for p in range(n_pilot):
        for k, d in enumerate(orders[p % 6]):
            rows.append((f"P{p + 1:03d}", "pilot", k + 1, f"pilot_{int(d * 10):02d}", "boxing", "I", d))
    return pd.DataFrame(rows, columns=res.ASSIGNMENT_COLUMNS)
