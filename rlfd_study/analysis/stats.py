"""One-way repeated-measures ANOVA, sphericity, Bonferroni post hoc tests, descriptives.

Pure functions in the style of pingouin: a long-format DataFrame and column names in (the
per-measure ``*_table`` functions: one :class:`LongTable`, the data with its column roles), a
DataFrame with documented columns out, no I/O. The formulas are written out with numpy
and scipy (see each Notes section) and cross-checked against pingouin and statsmodels
in ``tests/test_analysis_stats.py``.

Effect size: **partial** eta squared, ``SS_effect / (SS_effect + SS_error)``, everywhere
(``eta2_kind == "partial"``). It is what SPSS prints as "partial eta squared" for a
within-subject factor, the statistic the paper's eta squared is closest to, and it can be
recomputed from F and the degrees of freedom alone (``F df1 / (F df1 + df2)``), so a
reader can check a reported value. (Generalized eta squared, ``SS_effect / (SS_effect +
SS_subject + SS_error)`` in a one-way within design, is pingouin's default; it is smaller
and not recoverable from F.)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
import pandas as pd
from scipy import stats as _st

ETA2_KIND = "partial"

ANOVA_COLUMNS = [
    "F",
    "df1",
    "df2",
    "p",
    "eta2",
    "eta2_kind",
    "sphericity_W",
    "sphericity_p",
    "gg_epsilon",
    "p_gg",
]


def wide(
    data: pd.DataFrame, dv: str, within: str, subject: str, levels: Sequence | None = None
) -> pd.DataFrame:
    """Subjects x levels matrix of ``dv``; subjects missing any level are dropped.

    The one validation helper of this module: the columns must exist, ``dv`` must be
    numeric, and each subject must have at most one observation per level.

    Examples
    --------
    >>> df = pd.DataFrame({"s": [1, 1, 2, 2, 3], "m": ["a", "b", "a", "b", "a"],
    ...                    "y": [1.0, 2.0, 3.0, 5.0, 4.0]})
    >>> wide(df, "y", "m", "s").to_numpy()
    array([[1., 2.],
           [3., 5.]])
    """
    missing = [c for c in (dv, within, subject) if c not in data.columns]
    if missing:
        raise ValueError(f"columns not in the data: {missing}")
    values = pd.to_numeric(data[dv], errors="raise").astype(float)
    frame = pd.DataFrame(
        {subject: data[subject].to_numpy(), within: data[within].to_numpy(), dv: values.to_numpy()}
    )
    if frame.duplicated([subject, within]).any():
        raise ValueError(f"more than one {dv!r} per {subject!r} and {within!r}")
    table = frame.pivot(index=subject, columns=within, values=dv)
    if levels is not None:
        table = table.reindex(columns=list(levels))
    table = table.dropna(axis=0, how="any")
    if table.shape[1] < 2:
        raise ValueError(f"{within!r} needs at least two levels, got {list(table.columns)}")
    if table.shape[0] < 2:
        raise ValueError("need at least two subjects with a value at every level")
    return table


def _helmert(k: int) -> np.ndarray:
    """k x (k-1) orthonormal contrasts, every column orthogonal to the ones vector."""
    c = np.zeros((k, k - 1))
    for j in range(1, k):
        c[:j, j - 1] = 1.0
        c[j, j - 1] = -float(j)
        c[:, j - 1] /= np.sqrt(j * (j + 1))
    return c


def sphericity(y: np.ndarray) -> tuple[float, float, float, float]:
    """Mauchly's test and the Greenhouse-Geisser epsilon of an n x k matrix.

    Returns ``(W, chi2, p, epsilon)``.

    Notes
    -----
    With ``S`` the k x k sample covariance of the columns and ``C`` orthonormal
    contrasts (k x p, p = k - 1), ``T = C' S C``:

    * Mauchly (1940): ``W = det(T) / (tr(T) / p) ** p``. With ``r = n - 1``,
      ``f = 1 - (2 p^2 + p + 2) / (6 p r)`` and ``q = p (p + 1) / 2 - 1``:
      ``chi2 = -r f ln W``, and the p value with Anderson's (2003, sec. 10.7)
      second-order term, as R's ``mauchly.test`` computes it:
      ``p = P1 + w2 (P2 - P1)`` where ``P1 = P(chi2_q > chi2)``,
      ``P2 = P(chi2_{q+4} > chi2)`` and
      ``w2 = (p + 2)(p - 1)(p - 2)(2 p^3 + 6 p^2 + 3 k + 2) / (288 (r p f)^2)``
      (Anderson writes ``3 p`` where R, and pingouin after it, use the number of levels
      ``k``; ``k`` is kept so the p value agrees with theirs. The term is 0 for k <= 3.)
    * Greenhouse & Geisser (1959), Box (1954): ``eps = tr(T)^2 / (p tr(T^2))``,
      between ``1 / p`` and 1.

    With two levels sphericity holds trivially: ``W = 1``, ``p = 1``, ``eps = 1``; without
    any variance of the differences W and p are NaN and ``eps = 1``.

    Examples
    --------
    >>> y = np.array([[8, 7, 1, 6], [9, 5, 2, 5], [6, 2, 3, 8], [5, 3, 1, 9],
    ...               [8, 4, 5, 8], [7, 5, 6, 7], [10, 2, 7, 2], [12, 6, 8, 1]])
    >>> [round(float(v), 3) for v in sphericity(y)]
    [0.136, 11.406, 0.047, 0.533]
    """
    y = np.asarray(y, dtype=float)
    n, k = y.shape
    p = k - 1
    if p == 1:
        return 1.0, 0.0, 1.0, 1.0
    c = _helmert(k)
    t = c.T @ np.cov(y, rowvar=False, ddof=1) @ c
    trace = float(np.trace(t))
    if trace <= 0:  # every subject has the same profile: nothing to test
        return float("nan"), float("nan"), float("nan"), 1.0
    eps = trace**2 / (p * float(np.trace(t @ t)))
    sign, logdet = np.linalg.slogdet(t)
    if sign <= 0:  # singular covariance (n <= p, or a constant difference)
        return 0.0, float("inf"), 0.0, eps
    log_w = logdet - p * np.log(trace / p)
    r = n - 1
    q = p * (p + 1) / 2 - 1
    f = 1 - (2 * p**2 + p + 2) / (6 * p * r)
    w2 = (p + 2) * (p - 1) * (p - 2) * (2 * p**3 + 6 * p**2 + 3 * k + 2) / (288 * (r * p * f) ** 2)
    chi2 = -r * f * log_w
    p1, p2 = _st.chi2.sf(chi2, q), _st.chi2.sf(chi2, q + 4)
    return float(np.exp(log_w)), float(chi2), float(p1 + w2 * (p2 - p1)), eps


def rm_anova(
    data: pd.DataFrame, dv: str, within: str, subject: str, levels: Sequence | None = None
) -> pd.DataFrame:
    """One-way repeated-measures ANOVA with Mauchly's test and the GG correction.

    Parameters
    ----------
    data : DataFrame
        Long format: one row per subject and level.
    dv, within, subject : str
        Columns of the rating, the factor (e.g. ``mode``) and the subject.
    levels : sequence, optional
        Factor levels to use (default: all present). Subjects lacking any level are
        dropped (listwise deletion).

    Returns
    -------
    DataFrame
        One row: ``F, df1, df2, p, eta2, eta2_kind, sphericity_W, sphericity_p,
        gg_epsilon, p_gg``.

    Notes
    -----
    For ``n`` subjects and ``k`` levels, with ``y_ij`` the rating of subject ``i`` at
    level ``j``, ``m`` the grand mean, ``m_.j`` the level means and ``m_i.`` the
    subject means:

    * ``SS_effect = n sum_j (m_.j - m)^2``
    * ``SS_subject = k sum_i (m_i. - m)^2``
    * ``SS_error = sum_ij (y_ij - m)^2 - SS_effect - SS_subject``
    * ``F = (SS_effect / df1) / (SS_error / df2)``, ``df1 = k - 1``,
      ``df2 = (n - 1)(k - 1)``, ``p = P(F(df1, df2) > F)``
    * partial eta squared ``= SS_effect / (SS_effect + SS_error)``
    * ``p_gg = P(F(eps df1, eps df2) > F)`` with the Greenhouse-Geisser epsilon
      (see :func:`sphericity`).

    Examples
    --------
    Field (2009, *Discovering Statistics Using SPSS*, 3rd ed., ch. 13): retching times
    of 8 celebrities eating 4 bushtucker foods, F(3, 21) = 3.79, p = .026.

    >>> y = [[8, 7, 1, 6], [9, 5, 2, 5], [6, 2, 3, 8], [5, 3, 1, 9],
    ...      [8, 4, 5, 8], [7, 5, 6, 7], [10, 2, 7, 2], [12, 6, 8, 1]]
    >>> df = pd.DataFrame([(i, j, v) for i, row in enumerate(y) for j, v in enumerate(row)],
    ...                   columns=["subject", "food", "retch"])
    >>> aov = rm_anova(df, "retch", "food", "subject")
    >>> aov[["F", "df1", "df2", "p", "eta2"]].round(3).to_dict("records")
    [{'F': 3.794, 'df1': 3.0, 'df2': 21.0, 'p': 0.026, 'eta2': 0.351}]
    """
    y = wide(data, dv, within, subject, levels).to_numpy()
    n, k = y.shape
    ss_effect, ss_error = _effect_and_error(y)
    df1, df2 = k - 1, (n - 1) * (k - 1)
    f, p = _f_test(ss_effect, ss_error, df1, df2)
    denom = ss_effect + ss_error
    w, _chi2, p_w, eps = sphericity(y)
    row = {
        "F": f,
        "df1": float(df1),
        "df2": float(df2),
        "p": p,
        "eta2": ss_effect / denom if denom > 0 else float("nan"),
        "eta2_kind": ETA2_KIND,
        "sphericity_W": w,
        "sphericity_p": p_w,
        "gg_epsilon": eps,
        "p_gg": float(_st.f.sf(f, df1 * eps, df2 * eps)) if np.isfinite(f) else p,
    }
    return pd.DataFrame([row], columns=ANOVA_COLUMNS)


def _effect_and_error(y: np.ndarray) -> tuple[float, float]:
    """``SS_effect`` and ``SS_error`` of an n x k matrix: the subjects' own sum of squares
    is taken out of the error (the within-subject design)."""
    n, k = y.shape
    m = y.mean()
    ss_effect = n * float(((y.mean(axis=0) - m) ** 2).sum())
    ss_subject = k * float(((y.mean(axis=1) - m) ** 2).sum())
    return ss_effect, float(((y - m) ** 2).sum()) - ss_effect - ss_subject


def _f_test(ss_effect: float, ss_error: float, df1: int, df2: int) -> tuple[float, float]:
    """F and its p value; without error variance (every subject rates alike) F is infinite
    (p 0) when the levels differ, else NaN."""
    if ss_error <= 1e-12 * max(1.0, ss_effect):
        f = float("inf") if ss_effect > 0 else float("nan")
    else:
        f = (ss_effect / df1) / (ss_error / df2)
    p = float(_st.f.sf(f, df1, df2)) if np.isfinite(f) else (0.0 if f == np.inf else np.nan)
    return f, p


def pairwise_ttests(
    data: pd.DataFrame, dv: str, within: str, subject: str, levels: Sequence | None = None
) -> pd.DataFrame:
    """Paired t tests between every pair of levels, Bonferroni corrected.

    Returns
    -------
    DataFrame
        One row per pair ``(a, b)`` in level order: ``a, b, t, df, p_unc, p_bonf,
        mean_diff`` where ``mean_diff`` is the mean of ``a - b``.

    Notes
    -----
    For the differences ``d_i = y_ia - y_ib`` of the ``n`` subjects with both levels
    (listwise over all levels, like the ANOVA): ``t = mean(d) / (sd(d) / sqrt(n))``,
    ``df = n - 1``, two-sided ``p_unc = 2 P(T_df > |t|)``, and with ``c = k (k - 1) / 2``
    comparisons ``p_bonf = min(1, c p_unc)``.

    Examples
    --------
    >>> df = pd.DataFrame({"s": [1, 1, 2, 2, 3, 3], "m": ["a", "b"] * 3,
    ...                    "y": [1.0, 3.0, 2.0, 3.0, 1.0, 4.0]})
    >>> pairwise_ttests(df, "y", "m", "s").round(3).to_dict("records")
    [{'a': 'a', 'b': 'b', 't': -3.464, 'df': 2.0, 'p_unc': 0.074, 'p_bonf': 0.074, 'mean_diff': -2.0}]
    """
    table = wide(data, dv, within, subject, levels)
    names = list(table.columns)
    y = table.to_numpy()
    n = y.shape[0]
    pairs = list(combinations(range(len(names)), 2))
    rows = []
    for a, b in pairs:
        d = y[:, a] - y[:, b]
        sd = d.std(ddof=1)
        mean = float(d.mean())
        if sd == 0:
            t = float("nan") if mean == 0 else np.sign(mean) * float("inf")
            p = float("nan") if mean == 0 else 0.0
        else:
            t = mean / (sd / np.sqrt(n))
            p = float(2 * _st.t.sf(abs(t), n - 1))
        rows.append(
            {
                "a": names[a],
                "b": names[b],
                "t": float(t),
                "df": float(n - 1),
                "p_unc": p,
                "p_bonf": min(1.0, p * len(pairs)),
                "mean_diff": mean,
            }
        )
    return pd.DataFrame(rows, columns=["a", "b", "t", "df", "p_unc", "p_bonf", "mean_diff"])


def descriptives(data: pd.DataFrame, dv: str, within: str, levels: Sequence | None = None) -> pd.DataFrame:
    """Mean, SD (n - 1 denominator) and n of ``dv`` per level of ``within``.

    Examples
    --------
    >>> df = pd.DataFrame({"m": ["a", "a", "b"], "y": [1.0, 3.0, 5.0]})
    >>> descriptives(df, "y", "m").to_dict("records")
    [{'m': 'a', 'mean': 2.0, 'sd': 1.4142135623730951, 'n': 2}, {'m': 'b', 'mean': 5.0, 'sd': nan, 'n': 1}]
    """
    values = pd.to_numeric(data[dv], errors="raise").astype(float)
    grouped = values.groupby(data[within].to_numpy(), sort=levels is None)
    out = grouped.agg(["mean", "std", "count"])
    if levels is not None:
        out = out.reindex(list(levels))
    out = out.rename(columns={"std": "sd", "count": "n"})
    out.index.name = within
    out = out.reset_index()
    out["n"] = out["n"].fillna(0).astype(int)
    return out[[within, "mean", "sd", "n"]]


@dataclass(frozen=True)
class LongTable:
    """A long-format table (one row per subject, level and measure) and what its columns
    are: the rating ``dv``, the factor ``within``, the ``subject`` and ``by`` (each survey
    measure is tested on its own); ``levels``: the factor levels to use, in order (default:
    all present)."""

    data: pd.DataFrame
    dv: str
    within: str
    subject: str
    by: str = "measure"
    levels: Sequence | None = None

    def parts(self):
        """``(value of by, its rows)`` in order of first appearance."""
        for key in pd.unique(self.data[self.by]):
            yield key, self.data[self.data[self.by] == key]


def anova_table(t: LongTable) -> pd.DataFrame:
    """:func:`rm_anova` for every value of ``t.by`` (e.g. each survey measure)."""
    parts = []
    for key, part in t.parts():
        row = rm_anova(part, t.dv, t.within, t.subject, t.levels)
        row.insert(0, t.by, key)
        parts.append(row)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=[t.by, *ANOVA_COLUMNS])


def posthoc_table(t: LongTable) -> pd.DataFrame:
    """:func:`pairwise_ttests` for every value of ``t.by``; columns ``<within>_a, <within>_b``."""
    cols = [t.by, f"{t.within}_a", f"{t.within}_b", "t", "df", "p_unc", "p_bonf", "mean_diff"]
    parts = []
    for key, part in t.parts():
        tests = pairwise_ttests(part, t.dv, t.within, t.subject, t.levels)
        tests = tests.rename(columns={"a": f"{t.within}_a", "b": f"{t.within}_b"})
        tests.insert(0, t.by, key)
        parts.append(tests)
    return pd.concat(parts, ignore_index=True)[cols] if parts else pd.DataFrame(columns=cols)


def descriptives_table(t: LongTable) -> pd.DataFrame:
    """:func:`descriptives` for every value of ``t.by``: ``<by>, <within>, mean, sd, n``."""
    parts = []
    for key, part in t.parts():
        d = descriptives(part, t.dv, t.within, t.levels)
        d.insert(0, t.by, key)
        parts.append(d)
    cols = [t.by, t.within, "mean", "sd", "n"]
    return pd.concat(parts, ignore_index=True)[cols] if parts else pd.DataFrame(columns=cols)
