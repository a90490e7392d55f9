"""The paper's hypotheses (Section 4.3.1) and their verdicts on the analysed data (pure).

Each hypothesis is a set of directed contrasts between modes on one measure, in the
paper's words. The paper states no decision rule; it reports a one-way repeated-measures
ANOVA per measure and Bonferroni post hoc tests, and accepts some hypotheses on the ANOVA
alone (H1a, H1b). The rule here is one fixed reading of those reports, applied to every
hypothesis alike: the measure's ANOVA must be significant (Greenhouse-Geisser corrected
where Mauchly's test rejects sphericity, which the paper does not mention), and each
contrast must go the predicted way with a significant Bonferroni-corrected paired t test
(two-sided, over all pairs of modes, as ``posthoc.csv``). All contrasts hold:
*supported*; some: *partially supported*; none (or the ANOVA is not significant): *not
supported*. The paper's own verdict is listed beside
it (``paper``). The paper states no hypothesis for the pilot; its finding (1.0 s rated
higher than 0.5 s and 2.0 s, Section 4.2) is tested the same way as ``P1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from rlfd_study.analysis.apa import ALPHA, fmt_decision, fmt_p, sphericity_violated

COLUMNS = [
    "hypothesis",
    "statement",
    "measure",
    "contrasts",
    "anova",
    "anova_p",
    "correction",
    "contrast_results",
    "deciding_p",
    "verdict",
    "paper",
]


@dataclass(frozen=True)
class Hypothesis:
    id: str
    statement: str  # the paper's words
    measure: str  # survey item id
    contrasts: tuple[tuple, ...]  # (higher, lower) levels: modes, or pilot delays in seconds
    paper: str  # the paper's verdict


_CUED_OVER_N = (("A", "N"), ("I", "N"), ("AI", "N"))
_AI_OVER_ALL = (("AI", "N"), ("AI", "A"), ("AI", "I"))

#: H1a-H1f, H2a-H2f, H3a-H3b of Section 4.3.1 (verdicts from Section 4.3.3).
PAPER_HYPOTHESES: tuple[Hypothesis, ...] = (
    Hypothesis(
        "H1a",
        "Regardless of actual cues taken, robots that communicate engagement are perceived to be "
        "significantly more engaged in learning than those in the N-mode.",
        "engagement",
        _CUED_OVER_N,
        "accepted",
    ),
    Hypothesis(
        "H1b",
        "Regardless of actual cues taken, robots that communicate engagement, their learning behavior "
        "is significantly more socially acceptable than those in the N-mode.",
        "acceptability",
        _CUED_OVER_N,
        "accepted",
    ),
    Hypothesis(
        "H1c",
        "Imitation cue will receive a significantly higher engagement rating than attention cue.",
        "engagement",
        (("I", "A"),),
        "rejected",
    ),
    Hypothesis(
        "H1d",
        "Combined cues will be rated significantly the most (engagement).",
        "engagement",
        _AI_OVER_ALL,
        "accepted",
    ),
    Hypothesis(
        "H1e",
        "Imitation cue will be rated significantly more acceptable than attention cue.",
        "acceptability",
        (("I", "A"),),
        "rejected",
    ),
    Hypothesis(
        "H1f",
        "Combined cues will be rated significantly the most (acceptability).",
        "acceptability",
        _AI_OVER_ALL,
        "accepted",
    ),
    Hypothesis(
        "H2a",
        "Regardless of the cues, communicating engagement will significantly influence humans' "
        "estimation of the robot learning capability than no communication.",
        "capability",
        _CUED_OVER_N,
        "accepted",
    ),
    Hypothesis(
        "H2b",
        "Regardless of the cues, communicating engagement will significantly raise the humans' "
        "expectations towards the learning outcomes than no communication.",
        "expectation",
        _CUED_OVER_N,
        "accepted",
    ),
    Hypothesis(
        "H2c",
        "Imitation cues will lead to a significantly higher estimation of the robot's capabilities "
        "than attention cues.",
        "capability",
        (("I", "A"),),
        "accepted",
    ),
    Hypothesis(
        "H2d",
        "Combined cues have the most significant influence than others (estimation of the robot's "
        "capabilities).",
        "capability",
        _AI_OVER_ALL,
        "accepted",
    ),
    Hypothesis(
        "H2e",
        "Imitation cues will result in a significantly higher expectation towards the learning "
        "outcome than attention cues.",
        "expectation",
        (("I", "A"),),
        "accepted",
    ),
    Hypothesis(
        "H2f",
        "Combined cues have significantly the highest expectation than others.",
        "expectation",
        _AI_OVER_ALL,
        "accepted",
    ),
    Hypothesis(
        "H3a",
        "Demonstrations for robots with attention cues, imitation cues and the hybrid cues will be "
        "rated as significantly more appropriate (in terms of the expected robot capabilities) than that "
        "without engagement cues even if they are actually the same.",
        "appropriateness",
        _CUED_OVER_N,
        "rejected",
    ),
    Hypothesis(
        "H3b",
        "Demonstrations for robots with imitation cues and the hybrid cues will have a significantly "
        "higher rating in appropriateness than that with attention cues.",
        "appropriateness",
        (("I", "A"), ("AI", "A")),
        "partially accepted",
    ),
)


#: The pilot's reported finding (Section 4.2), decided like a hypothesis.
PILOT_FINDING: tuple[Hypothesis, ...] = (
    Hypothesis(
        "P1",
        "The engagement rating of delaying for 1.0s is significantly higher than that of delaying for "
        "0.5s and 2.0s.",
        "learning",
        ((1.0, 0.5), (1.0, 2.0)),
        "reported (pilot finding)",
    ),
)


def decision_p(row: pd.Series) -> tuple[float, str]:
    """The ANOVA p value a decision uses, and the correction applied (``""`` if none)."""
    if sphericity_violated(row):
        return float(row["p_gg"]), "Greenhouse-Geisser"
    return float(row["p"]), ""


def _label(level) -> str:
    return f"{float(level):g} s" if isinstance(level, float) else str(level)


def _level_name(level) -> str:
    """A level as a sentence names it: ``A-mode``, ``delay 2 s``."""
    return f"delay {_label(level)}" if isinstance(level, float) else f"{level}-mode"


def verdicts(
    anova: pd.DataFrame,
    post: pd.DataFrame,
    desc: pd.DataFrame,
    phase: str,
    levels: list,
    hypotheses: tuple[Hypothesis, ...] | None = None,
) -> pd.DataFrame:
    """One row per hypothesis (:data:`COLUMNS`; default: the paper's for ``main``, the pilot
    finding for ``pilot``). A hypothesis whose measure or levels the study lacks gets the
    verdict ``not tested`` with the reason."""
    if hypotheses is None:
        hypotheses = PAPER_HYPOTHESES if phase == "main" else PILOT_FINDING
    columns = ("mode_a", "mode_b") if phase == "main" else ("delay_s_a", "delay_s_b")
    rows = []
    for h in hypotheses:
        base = {
            "hypothesis": h.id,
            "statement": h.statement,
            "measure": h.measure,
            "contrasts": "; ".join(f"{_label(a)} > {_label(b)}" for a, b in h.contrasts),
            "paper": h.paper,
        }
        arow = anova[anova["measure"] == h.measure]
        lacking = sorted({m for pair in h.contrasts for m in pair if m not in levels}, key=_label)
        if arow.empty or lacking:
            why = (
                "the design has no " + " or ".join(_level_name(m) for m in lacking)
                if lacking
                else f"no {h.measure} item in the survey"
            )
            rows.append({**base, **_NOT_TESTED, "contrast_results": why})
            continue
        rows.append({**base, **_decided(h, arow.iloc[0], post[post["measure"] == h.measure], columns)})
    return pd.DataFrame(rows, columns=COLUMNS)


#: the decision columns of a hypothesis the study cannot test (its reason goes in contrast_results)
_NOT_TESTED = {
    "anova": "",
    "anova_p": np.nan,
    "correction": "",
    "contrast_results": "",
    "deciding_p": np.nan,
    "verdict": "not tested",
}


def _decided(h: Hypothesis, arow: pd.Series, post: pd.DataFrame, columns: tuple[str, str]) -> dict:
    """The decision columns of a tested hypothesis: its ANOVA row, then every contrast's post-hoc
    (``post`` of its measure; ``columns`` name the two levels of a pair)."""
    p_anova, correction = decision_p(arow)
    held, parts, ps = 0, [], []
    for hi, lo in h.contrasts:
        ok, p_bonf, text = _contrast(post, columns, hi, lo)
        held += ok
        ps.append(p_bonf)
        parts.append(text)
    if p_anova >= ALPHA:
        verdict = "not supported"
        parts.insert(0, "the ANOVA is not significant")
    elif held == len(h.contrasts):
        verdict = "supported"
    elif held:
        verdict = "partially supported"
    else:
        verdict = "not supported"
    return {
        "anova": fmt_decision(arow),
        "anova_p": p_anova,
        "correction": correction,
        "contrast_results": "; ".join(parts),
        "deciding_p": max(ps + [p_anova]),
        "verdict": verdict,
    }


def _contrast(post: pd.DataFrame, columns: tuple[str, str], hi, lo) -> tuple[bool, float, str]:
    """Whether ``hi > lo`` holds (positive difference, Bonferroni p < ALPHA), its p and its text."""
    a_col, b_col = columns
    pair = post[((post[a_col] == hi) & (post[b_col] == lo)) | ((post[a_col] == lo) & (post[b_col] == hi))]
    r = pair.iloc[0]
    sign = 1.0 if r[a_col] == hi else -1.0
    diff, t = sign * float(r["mean_diff"]), sign * float(r["t"])
    ok = diff > 0 and float(r["p_bonf"]) < ALPHA
    text = (
        f"{_label(hi)} > {_label(lo)}: diff {diff:+.2f}, t({r['df']:.0f}) = {t:.2f}, Bonferroni "
        f"{fmt_p(float(r['p_bonf']))} ({'holds' if ok else 'does not hold'})"
    )
    return ok, float(r["p_bonf"]), text


def summary(table: pd.DataFrame) -> dict[str, str]:
    """H1, H2, H3 overall: supported when every part is, partially when some are."""
    out = {}
    for group in ("H1", "H2", "H3"):
        part = table[table["hypothesis"].str.startswith(group) & (table["verdict"] != "not tested")]
        if part.empty:
            continue
        full = (part["verdict"] == "supported").all()
        some = part["verdict"].isin(["supported", "partially supported"]).any()
        out[group] = "supported" if full else "partially supported" if some else "not supported"
    return out
