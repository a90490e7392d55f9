"""Test statistics written as the paper (APA) writes them: numbers in, strings out.

"F(3, 141) = 153.79, p < .001, η² = .80": p values exact to three decimals (``p < .001``
below), values within -1..1 without their leading zero, and the headline statistic of a
measure the one its decision uses (Greenhouse-Geisser corrected where Mauchly's test
rejects sphericity). :mod:`~rlfd_study.analysis.report` and
:mod:`~rlfd_study.analysis.hypotheses` both write with these, so neither imports the other.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: the significance level of every decision (ANOVA, post hoc, hypotheses)
ALPHA = 0.05


def fmt_p(p: float) -> str:
    """APA: ``p < .001`` below .001, else exact to three decimals without the leading zero.

    >>> fmt_p(0.0004), fmt_p(0.0042), fmt_p(0.034), fmt_p(0.5), fmt_p(1.0)
    ('p < .001', 'p = .004', 'p = .034', 'p = .500', 'p = 1.000')
    """
    if not np.isfinite(p):
        return "p = n/a"
    if p < 0.001:
        return "p < .001"
    text = f"{p:.3f}"
    return "p = " + (text[1:] if text.startswith("0") else text)


def fmt_fraction(x: float, digits: int = 2) -> str:
    """A value between -1 and 1 without its leading zero (APA): ``.80``."""
    text = f"{x:.{digits}f}"
    return text.replace("0.", ".", 1) if abs(x) < 1 else text


def fmt_df(x: float) -> str:
    """Degrees of freedom: whole numbers plain, corrected ones to two decimals."""
    return f"{x:.0f}" if abs(x - round(x)) < 1e-9 else f"{x:.2f}"


def fmt_anova(row: pd.Series | dict) -> str:
    """``F(3, 141) = 153.79, p < .001, η² = .80``.

    >>> fmt_anova({"F": 153.79, "df1": 3.0, "df2": 141.0, "p": 1e-40, "eta2": 0.7659})
    'F(3, 141) = 153.79, p < .001, η² = .77'
    """
    return (
        f"F({fmt_df(row['df1'])}, {fmt_df(row['df2'])}) = {row['F']:.2f}, {fmt_p(row['p'])}, "
        f"η² = {fmt_fraction(row['eta2'])}"
    )


def sphericity_violated(row: pd.Series | dict) -> bool:
    """Mauchly's test rejects sphericity (only defined for three or more levels)."""
    p = row.get("sphericity_p", np.nan) if isinstance(row, dict) else row["sphericity_p"]
    return bool(row["df1"] >= 2 and np.isfinite(p) and p < ALPHA)


def decision_p(row: pd.Series | dict) -> float:
    """The p value the decision uses: Greenhouse-Geisser corrected where sphericity fails."""
    return float(row["p_gg"] if sphericity_violated(row) else row["p"])


def fmt_decision(row: pd.Series | dict) -> str:
    """The headline statistic: the corrected test where sphericity fails (named), else the plain one.

    >>> fmt_decision({"F": 12.0, "df1": 3.0, "df2": 141.0, "p": 1e-6, "eta2": 0.2, "sphericity_p": 0.01,
    ...               "gg_epsilon": 0.7, "p_gg": 2e-5})
    'F(2.10, 98.70) = 12.00, p < .001, η² = .20, Greenhouse–Geisser corrected (ε = .70; Mauchly p = .010)'
    """
    if not sphericity_violated(row):
        return fmt_anova(row)
    eps = row["gg_epsilon"]
    return (
        f"F({fmt_df(row['df1'] * eps)}, {fmt_df(row['df2'] * eps)}) = {row['F']:.2f}, {fmt_p(row['p_gg'])}, "
        f"η² = {fmt_fraction(row['eta2'])}, Greenhouse–Geisser corrected (ε = {fmt_fraction(eps)}; Mauchly "
        f"{fmt_p(row['sphericity_p'])})"
    )


def fmt_m_sd(mean: float, sd: float) -> str:
    """``M = 5.53, SD = 1.85``."""
    return f"M = {mean:.2f}, SD = {sd:.2f}"
