"""Hypothesis verdicts on tables built to expose mistakes: direction, Bonferroni p, the
corrected ANOVA p deciding, partial support, missing measures."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rlfd_study.analysis import hypotheses as hyp
from rlfd_study.analysis.apa import fmt_decision

MODES = ["N", "A", "I", "AI"]


def anova_row(measure: str, p: float = 1e-9, sphericity_p: float = 0.5, p_gg: float | None = None) -> dict:
    return {
        "measure": measure,
        "F": 20.0,
        "df1": 3.0,
        "df2": 141.0,
        "p": p,
        "eta2": 0.3,
        "eta2_kind": "partial",
        "sphericity_W": 0.8,
        "sphericity_p": sphericity_p,
        "gg_epsilon": 0.7,
        "p_gg": p if p_gg is None else p_gg,
    }


def post_rows(measure: str, diffs: dict[tuple[str, str], tuple[float, float]]) -> list[dict]:
    """``(a, b) -> (mean a - b, Bonferroni p)`` for every pair (a before b in MODES)."""
    rows = []
    for i, a in enumerate(MODES):
        for b in MODES[i + 1 :]:
            diff, p = diffs.get(
                (a, b), (-diffs[(b, a)][0], diffs[(b, a)][1]) if (b, a) in diffs else (0.0, 1.0)
            )
            rows.append(
                {
                    "measure": measure,
                    "mode_a": a,
                    "mode_b": b,
                    "t": 5.0 * np.sign(diff) if diff else 0.0,
                    "df": 47.0,
                    "p_unc": p / 6,
                    "p_bonf": p,
                    "mean_diff": diff,
                }
            )
    return rows


def table(measure: str, diffs, **anova) -> tuple[pd.DataFrame, pd.DataFrame]:
    return pd.DataFrame([anova_row(measure, **anova)]), pd.DataFrame(post_rows(measure, diffs))


def verdict_of(hid: str, anova, post) -> pd.Series:
    t = hyp.verdicts(anova, post, pd.DataFrame(), "main", MODES)
    return t.set_index("hypothesis").loc[hid]


def test_all_contrasts_significant_in_the_predicted_direction_is_supported():
    anova, post = table(
        "engagement", {("A", "N"): (3.0, 1e-6), ("I", "N"): (3.2, 1e-6), ("AI", "N"): (3.6, 1e-6)}
    )
    assert verdict_of("H1a", anova, post)["verdict"] == "supported"


def test_a_contrast_in_the_wrong_direction_does_not_count():
    # I is rated significantly LOWER than A: H1c (I > A) is not supported, whatever the p
    anova, post = table("engagement", {("A", "I"): (0.8, 1e-5)})
    row = verdict_of("H1c", anova, post)
    assert row["verdict"] == "not supported" and "I > A: diff -0.80" in row["contrast_results"]


def test_some_contrasts_is_partial_and_bonferroni_p_decides():
    anova, post = table("appropriateness", {("I", "A"): (0.4, 0.2), ("AI", "A"): (1.3, 1e-4)})
    row = verdict_of("H3b", anova, post)
    assert row["verdict"] == "partially supported"
    assert (
        "I > A: diff +0.40" in row["contrast_results"]
        and "p = .200 (does not hold)" in row["contrast_results"]
    )
    assert row["deciding_p"] == 0.2


def test_the_corrected_anova_p_decides_when_sphericity_fails():
    diffs = {("A", "N"): (1.0, 0.001), ("I", "N"): (1.0, 0.001), ("AI", "N"): (1.0, 0.001)}
    ok, post = table("capability", diffs, p=0.03, sphericity_p=0.2, p_gg=0.08)
    assert verdict_of("H2a", ok, post)["verdict"] == "supported"  # sphericity holds: the plain p
    bad, post = table("capability", diffs, p=0.03, sphericity_p=0.01, p_gg=0.08)
    row = verdict_of("H2a", bad, post)
    assert row["verdict"] == "not supported" and row["correction"] == "Greenhouse-Geisser"
    assert row["anova"] == fmt_decision(bad.iloc[0]) and "Greenhouse–Geisser corrected" in row["anova"]
    assert row["contrast_results"].startswith("the ANOVA is not significant")


def test_missing_measure_is_not_tested_and_every_paper_hypothesis_is_listed():
    anova, post = table("engagement", {})
    t = hyp.verdicts(anova, post, pd.DataFrame(), "main", MODES)
    assert t["hypothesis"].tolist() == [h.id for h in hyp.PAPER_HYPOTHESES] and len(t) == 14
    assert t.set_index("hypothesis").loc["H3a", "verdict"] == "not tested"
    assert "appropriateness" in t.set_index("hypothesis").loc["H3a", "contrast_results"]
    # the paper's own verdicts ride along (H3b partially accepted, H1c/H1e/H3a rejected)
    paper = t.set_index("hypothesis")["paper"]
    assert paper["H3b"] == "partially accepted" and {paper["H1c"], paper["H1e"], paper["H3a"]} == {"rejected"}


def test_summary_per_group():
    t = pd.DataFrame(
        {
            "hypothesis": ["H1a", "H1b", "H2a", "H3a"],
            "verdict": ["supported", "not supported", "supported", "not supported"],
        }
    )
    assert hyp.summary(t) == {"H1": "partially supported", "H2": "supported", "H3": "not supported"}
