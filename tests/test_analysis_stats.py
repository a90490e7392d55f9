"""Repeated-measures ANOVA, sphericity, post hoc tests: against textbook numbers, a
hand computation, pingouin and statsmodels (independent implementations)."""

from __future__ import annotations

import doctest
import warnings

import numpy as np
import pandas as pd
import pytest

from rlfd_study.analysis import report, stats

# Field, A. (2009). Discovering Statistics Using SPSS (3rd ed.), chapter 13, "Bushtucker
# trial": time to retch (s) of 8 celebrities eating 4 foods. SPSS output printed there:
# F(3, 21) = 3.79, p = .026; Mauchly's W = .136, chi2(5) = 11.41, p = .047;
# Greenhouse-Geisser epsilon = .533, corrected p = .063.
BUSHTUCKER = np.array(
    [
        [8, 7, 1, 6],
        [9, 5, 2, 5],
        [6, 2, 3, 8],
        [5, 3, 1, 9],
        [8, 4, 5, 8],
        [7, 5, 6, 7],
        [10, 2, 7, 2],
        [12, 6, 8, 1],
    ],
    dtype=float,
)


def long(y: np.ndarray, levels=None) -> pd.DataFrame:
    levels = levels or [f"L{j}" for j in range(y.shape[1])]
    return pd.DataFrame(
        [(f"s{i}", levels[j], y[i, j]) for i in range(y.shape[0]) for j in range(y.shape[1])],
        columns=["subject", "level", "y"],
    )


def test_textbook_example_field_2009():
    aov = stats.rm_anova(long(BUSHTUCKER), "y", "level", "subject").iloc[0]
    assert (aov["df1"], aov["df2"]) == (3, 21)
    assert round(aov["F"], 2) == 3.79
    assert round(aov["p"], 3) == 0.026
    assert round(aov["sphericity_W"], 3) == 0.136
    assert round(aov["sphericity_p"], 3) == 0.047
    assert round(aov["gg_epsilon"], 3) == 0.533
    assert round(aov["p_gg"], 3) == 0.063
    assert aov["eta2_kind"] == "partial"
    _, chi2, _, _ = stats.sphericity(BUSHTUCKER)
    assert round(chi2, 2) == 11.41


def test_hand_computed_example():
    # y = [[1, 3, 5], [2, 2, 5], [3, 4, 8]]; grand mean 11/3.
    # SS_effect = 3 * ((2 - 11/3)^2 + (3 - 11/3)^2 + (6 - 11/3)^2) = 26
    # SS_subject = 3 * (2 (3 - 11/3)^2 + (5 - 11/3)^2) = 8
    # SS_total = 157 - 9 (11/3)^2 = 36, SS_error = 36 - 26 - 8 = 2
    # F(2, 4) = (26 / 2) / (2 / 4) = 26; for df1 = 2, p = (1 + 2F/df2)^(-df2/2) = 1/196
    # partial eta^2 = 26 / (26 + 2) = 13/14
    y = np.array([[1, 3, 5], [2, 2, 5], [3, 4, 8]], dtype=float)
    aov = stats.rm_anova(long(y), "y", "level", "subject").iloc[0]
    assert aov["F"] == pytest.approx(26.0, rel=1e-12)
    assert (aov["df1"], aov["df2"]) == (2, 4)
    assert aov["p"] == pytest.approx(1 / 196, rel=1e-10)
    assert aov["eta2"] == pytest.approx(13 / 14, rel=1e-12)
    # Post hoc by hand: level 3 - level 1 differences (4, 3, 5): mean 4, sd 1, t = 4 sqrt(3)
    post = stats.pairwise_ttests(long(y), "y", "level", "subject")
    row = post[(post["a"] == "L0") & (post["b"] == "L2")].iloc[0]
    assert row["t"] == pytest.approx(-4 * np.sqrt(3), rel=1e-12)
    assert row["mean_diff"] == pytest.approx(-4.0)
    assert row["p_bonf"] == pytest.approx(min(1.0, 3 * row["p_unc"]))


def _random_designs():
    rng = np.random.default_rng(20240304)
    out = [("bushtucker", BUSHTUCKER)]
    for n, k in [(48, 4), (30, 3), (12, 5), (20, 2)]:
        subject = rng.normal(0, 1, (n, 1))
        y = np.clip(np.round(4 + rng.normal(0, 1, k) + subject + rng.normal(0, 1.2, (n, k))), 1, 7)
        out.append((f"n{n}k{k}", y))
    return out


@pytest.mark.parametrize("name,y", _random_designs())
def test_rm_anova_matches_pingouin_and_statsmodels(name, y):
    pg = pytest.importorskip("pingouin")
    from statsmodels.stats.anova import AnovaRM

    data = long(y)
    ours = stats.rm_anova(data, "y", "level", "subject").iloc[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pingouin's own pandas deprecations
        ref = pg.rm_anova(
            data=data, dv="y", within="level", subject="subject", correction=True, effsize="np2"
        ).iloc[0]
        spher = pg.sphericity(data, dv="y", within="level", subject="subject")
        eps = pg.epsilon(data, dv="y", within="level", subject="subject")
    sm = AnovaRM(data, "y", "subject", within=["level"]).fit().anova_table.iloc[0]
    for value, expected in [
        (ours["F"], ref["F"]),
        (ours["F"], sm["F Value"]),
        (ours["p"], ref["p_unc"]),
        (ours["p"], sm["Pr > F"]),
        (ours["eta2"], ref["np2"]),
        (ours["gg_epsilon"], eps),
    ]:
        assert value == pytest.approx(expected, rel=1e-6, abs=1e-12)
    assert (ours["df1"], ours["df2"]) == (ref["ddof1"], ref["ddof2"]) == (sm["Num DF"], sm["Den DF"])
    if y.shape[1] > 2:
        assert ours["sphericity_W"] == pytest.approx(spher.W, rel=1e-6)
        assert ours["sphericity_p"] == pytest.approx(spher.pval, rel=1e-6)
        assert ours["p_gg"] == pytest.approx(ref["p_GG_corr"], rel=1e-6, abs=1e-12)
    else:  # two levels: sphericity holds trivially
        assert (ours["sphericity_W"], ours["sphericity_p"], ours["gg_epsilon"]) == (1.0, 1.0, 1.0)
        assert ours["p_gg"] == ours["p"]


@pytest.mark.parametrize("name,y", _random_designs())
def test_pairwise_matches_pingouin(name, y):
    pg = pytest.importorskip("pingouin")
    data = long(y)
    ours = stats.pairwise_ttests(data, "y", "level", "subject")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = pg.pairwise_tests(data=data, dv="y", within="level", subject="subject", padjust="bonf")
    k = y.shape[1]
    assert len(ours) == len(ref) == k * (k - 1) // 2
    for _, r in ref.iterrows():
        mine = ours[(ours["a"] == r["A"]) & (ours["b"] == r["B"])]
        sign = 1.0
        if mine.empty:
            mine, sign = ours[(ours["a"] == r["B"]) & (ours["b"] == r["A"])], -1.0
        m = mine.iloc[0]
        assert sign * m["t"] == pytest.approx(r["T"], rel=1e-6)
        assert m["df"] == r["dof"]
        assert m["p_unc"] == pytest.approx(r["p_unc"], rel=1e-6)
        assert m["p_bonf"] == pytest.approx(r.get("p_corr", r["p_unc"]), rel=1e-6)
        a, b = (r["A"], r["B"]) if sign > 0 else (r["B"], r["A"])
        wide = data.pivot(index="subject", columns="level", values="y")
        assert m["mean_diff"] == pytest.approx((wide[a] - wide[b]).mean(), rel=1e-12)


def test_listwise_deletion_and_level_order():
    y = BUSHTUCKER.copy()
    data = long(y, ["stick", "testicle", "eye", "grub"])
    data = data[~((data["subject"] == "s0") & (data["level"] == "eye"))]  # s0 lacks one level
    aov = stats.rm_anova(data, "y", "level", "subject").iloc[0]
    assert aov["df2"] == 3 * 6
    ref = stats.rm_anova(long(y[1:], ["stick", "testicle", "eye", "grub"]), "y", "level", "subject").iloc[0]
    assert aov["F"] == pytest.approx(ref["F"], rel=1e-12)
    post = stats.pairwise_ttests(data, "y", "level", "subject", levels=["grub", "eye", "testicle", "stick"])
    assert list(zip(post["a"], post["b"]))[:3] == [("grub", "eye"), ("grub", "testicle"), ("grub", "stick")]


def test_descriptives_per_level():
    data = long(BUSHTUCKER, ["stick", "testicle", "eye", "grub"])
    d = stats.descriptives(data, "y", "level", levels=["grub", "stick", "testicle", "eye"])
    assert list(d["level"]) == ["grub", "stick", "testicle", "eye"]
    assert d["mean"].tolist() == pytest.approx(BUSHTUCKER[:, [3, 0, 1, 2]].mean(axis=0).tolist())
    assert d["sd"].tolist() == pytest.approx(BUSHTUCKER[:, [3, 0, 1, 2]].std(axis=0, ddof=1).tolist())
    assert d["n"].tolist() == [8, 8, 8, 8]


def test_bad_data_is_refused():
    data = long(BUSHTUCKER)
    with pytest.raises(ValueError, match="more than one"):
        stats.rm_anova(pd.concat([data, data.iloc[:1]]), "y", "level", "subject")
    with pytest.raises(ValueError, match="not in the data"):
        stats.rm_anova(data, "rating", "level", "subject")
    with pytest.raises(ValueError, match="two levels"):
        stats.rm_anova(data[data["level"] == "L0"], "y", "level", "subject")


def test_constant_data_does_not_crash():
    y = np.tile([1.0, 2.0, 3.0], (5, 1))  # no error variance at all
    aov = stats.rm_anova(long(y), "y", "level", "subject").iloc[0]
    assert aov["F"] == np.inf and aov["p"] == 0.0


@pytest.mark.parametrize("module", [stats, report])
def test_docstring_examples_run(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
