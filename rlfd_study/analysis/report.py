"""report.md and the figures: the results written the way the paper writes them.

Text helpers are pure (numbers in, strings out); :func:`write_figures` draws with
matplotlib's Agg backend and writes each PNG atomically. Statistics follow the paper's
form, "F(3, 141) = 153.79, p < .001, η² = .80", with APA p values (exact to three
decimals, ``p < .001`` below), M and SD per level and Bonferroni post hoc statements.
The headline statistic of a measure is the one its decision uses: where Mauchly's test
rejects sphericity it is the Greenhouse-Geisser corrected F test, named as such.
A report made from ``simulate-responses`` output opens with a banner saying so.
"""

from __future__ import annotations

import math
import os
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from rlfd_study.analysis.apa import (
    ALPHA,
    decision_p,
    fmt_anova,
    fmt_decision,
    fmt_df,
    fmt_fraction,
    fmt_m_sd,
    fmt_p,
    sphericity_violated,
)
from rlfd_study.analysis.qc import REASONS, straight_lining_applies
from rlfd_study.analysis.results import Results
from rlfd_study.analysis.stats import ETA2_KIND
from rlfd_study.study.config import CUE_LETTER, StudyConfig

_CUE_WORD = {"attention": "attention", "imitation": "imitation behaviour"}


# ----------------------------------------------------------------------------- text


def level_label(factor: str, level) -> str:
    """``A-mode`` for a mode, ``1.0 s delay`` for a delay."""
    if factor == "mode":
        return f"{level}-mode"
    return f"{float(level):.1f} s delay"


def _desc_map(desc: pd.DataFrame, factor: str, measure: str) -> dict:
    d = desc[desc["measure"] == measure]
    return {row[factor]: (row["mean"], row["sd"], row["n"]) for _, row in d.iterrows()}


def _post_map(post: pd.DataFrame, factor: str, measure: str) -> dict:
    d = post[post["measure"] == measure]
    out = {}
    for _, row in d.iterrows():
        a, b = row[f"{factor}_a"], row[f"{factor}_b"]
        out[(a, b)] = row
        flipped = row.copy()
        flipped["t"], flipped["mean_diff"] = -row["t"], -row["mean_diff"]
        out[(b, a)] = flipped
    return out


def posthoc_sentences(post: pd.DataFrame, factor: str, measure: str, levels: list) -> list[str]:
    """One statement per pair: which level is rated higher, or no significant difference."""
    pairs = _post_map(post, factor, measure)
    lines = []
    for i, a in enumerate(levels):
        for b in levels[i + 1 :]:
            if (a, b) not in pairs:
                continue
            row = pairs[(a, b)]
            hi, lo = (a, b) if row["mean_diff"] > 0 else (b, a)
            r = pairs[(hi, lo)]
            stat = f"t({fmt_df(r['df'])}) = {r['t']:.2f}, Bonferroni {fmt_p(r['p_bonf'])}"
            if r["p_bonf"] < ALPHA:
                lines.append(
                    f"{level_label(factor, hi)} is rated significantly higher than "
                    f"{level_label(factor, lo)} ({stat})."
                )
            else:
                lines.append(
                    f"No significant difference between {level_label(factor, a)} and "
                    f"{level_label(factor, b)} ({stat})."
                )
    return lines


def _and(parts: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def _levels_text(factor: str, levels: list, d: dict) -> str:
    return ", ".join(
        f"{level_label(factor, lv)} ({fmt_m_sd(d[lv][0], d[lv][1])})" for lv in levels if lv in d
    )


def _sphericity_text(row: pd.Series) -> str:
    if row["df1"] < 2:
        return ""
    text = f"Mauchly's test: W = {fmt_fraction(row['sphericity_W'])}, {fmt_p(row['sphericity_p'])}"
    if sphericity_violated(row):
        return (
            text + f"; sphericity is violated, so the decision uses the Greenhouse–Geisser corrected test "
            f"(uncorrected: {fmt_anova(row)})."
        )
    return text + "; sphericity holds."


def manipulation_text(
    results: Results, anova: pd.DataFrame, desc: pd.DataFrame, post: pd.DataFrame
) -> list[str]:
    """The paper's manipulation-check paragraph: ANOVA per check, cued vs uncued modes."""
    checks = [i for i in results.analysed_items if i.check]
    if not checks or results.factor != "mode":
        return []
    tests = []
    claims = []
    for item in checks:
        cue: str = item.check or ""  # every item of checks names its cue
        row = anova[anova["measure"] == item.id]
        if row.empty:
            continue
        row = row.iloc[0]
        tests.append(f"for the {item.check} cue ({item.id}): repeated measures ANOVA, {fmt_decision(row)}")
        d = _desc_map(desc, "mode", item.id)
        pairs = _post_map(post, "mode", item.id)
        cued = [m for m in results.levels if CUE_LETTER[cue] in str(m)]
        uncued = [m for m in results.levels if m not in cued]
        if not cued or not uncued:
            continue
        worst = max(pairs[(c, u)]["p_bonf"] for c in cued for u in uncued)
        higher = all(pairs[(c, u)]["mean_diff"] > 0 for c in cued for u in uncued)
        subject = "Robots in " + _and([_levels_text("mode", [m], d) for m in cued])
        against = _and([_levels_text("mode", [m], d) for m in uncued])
        if higher and worst < ALPHA:
            claims.append(
                f"{subject} are indeed perceived to show more {_CUE_WORD[cue]} than robots in "
                f"{against}; Bonferroni post-hoc test p < .05 for every such pair "
                f"(largest {fmt_p(worst)})."
            )
        else:
            failed = [
                f"{c}-mode vs {u}-mode ({fmt_p(pairs[(c, u)]['p_bonf'])})"
                for c in cued
                for u in uncued
                if not (pairs[(c, u)]["mean_diff"] > 0 and pairs[(c, u)]["p_bonf"] < ALPHA)
            ]
            claims.append(
                f"{subject} are not perceived to show significantly more {_CUE_WORD[cue]} than "
                f"robots in {against} in every comparison: not significant for "
                + ", ".join(failed)
                + " (Bonferroni)."
            )
    effective = all(
        decision_p(anova[anova["measure"] == i.id].iloc[0]) < ALPHA
        for i in checks
        if (anova["measure"] == i.id).any()
    )
    head = (
        "The manipulation check shows that the manipulation is effective"
        if effective
        else "The manipulation check does not show an effect of the manipulation for every cue"
    )
    return [f"{head} ({'; '.join(tests)}). " + " ".join(claims)]


def agreement_text(ratings: pd.DataFrame, factor: str, measure: str, levels: list) -> str:
    """Share of 6 and 7 ratings per level (the paper: "70% agree and strongly agree")."""
    r = ratings[ratings["measure"] == measure]
    parts = []
    for lv in levels:
        values = r.loc[r[factor] == lv, "rating"]
        if len(values):
            parts.append(f"{level_label(factor, lv)} {100 * float((values >= 6).mean()):.0f}%")
    return "Agree or strongly agree (6 or 7): " + ", ".join(parts) + "."


def is_simulated(responses: pd.DataFrame) -> bool:
    """Results written by ``simulate-responses`` (every WorkerId starts with ``SIM``)."""
    from rlfd_study.analysis.simulate import SIM_PREFIX

    workers = responses["WorkerId"].astype(str)
    return bool(len(workers)) and bool(workers.str.startswith(SIM_PREFIX).all())


def stimuli_text(stimuli: pd.DataFrame | None, results: Results) -> list[str]:
    """Which clip each skill of the phase used, and which were stand-ins (from ``stimuli.csv``)."""
    if stimuli is None:
        return [
            "The clips are not listed: no `stimuli.csv` was found beside the assignments (pass `--stimuli`).",
            "",
        ]
    skills = list(pd.unique(results.ratings["skill"].dropna()))
    rows = stimuli[stimuli["phase"] == results.phase]
    lines, stand = [], []
    for skill in skills:
        part = rows[rows["skill"] == skill]
        clips = sorted({c for c in part["clip"] if c}) or ["(not recorded in stimuli.csv)"]
        labels = sorted({c for c in part["stand_in"] if c})
        lines.append(f"| {skill} | {', '.join(clips)} | {'; '.join(labels) if labels else 'no'} |")
        if labels:
            stand.append(f"{skill} ({', '.join(clips)}: {'; '.join(labels)})")
    head = (
        f"**Stand-in clips were used for {', '.join(stand)}**: ratings of these skills are about the stand-in "
        "motion, not the paper's skill."
        if stand
        else "No stand-in clips were used."
    )
    instructor = (stimuli["role"] == "instructor") & (stimuli["phase"] == results.phase)
    n_clips = int(instructor.sum())
    extra = (
        [
            f"Each session played the instructor-alone clip of its skill before the robot video "
            f"({n_clips} instructor clip{'s' * (n_clips != 1)} in this phase)."
        ]
        if n_clips
        else []
    )
    return [head, *extra, "", "| skill | clip | stand-in |", "|---|---|---|", *lines, ""]


def untested_line(table: pd.DataFrame) -> str:
    """One sentence for the hypotheses the design cannot test, grouped by why ("" when none):
    ``Not testable in this design: H1a, H1b (N-mode not in the design); H3a (no ... item).``"""
    untested = table[table["verdict"] == "not tested"]
    if untested.empty:
        return ""
    groups: dict[str, list[str]] = {}
    for r in untested.itertuples(index=False):
        groups.setdefault(r.contrast_results, []).append(r.hypothesis)
    parts = [f"{', '.join(ids)} ({why})" for why, ids in groups.items()]
    return "Not testable in this design: " + "; ".join(parts) + "."


def hypotheses_text(table: pd.DataFrame) -> list[str]:
    """The verdict table of ``hypotheses.csv`` (the hypotheses the design can test), one line
    for those it cannot, and the overall H1-H3 verdicts."""
    from rlfd_study.analysis.hypotheses import summary

    tested = table[table["verdict"] != "not tested"]
    out = []
    if not tested.empty:
        out += [
            "Each hypothesis is decided by the measure's repeated measures ANOVA (Greenhouse–Geisser corrected "
            "where sphericity fails) and the directed Bonferroni post hoc contrasts it names; all contrasts "
            "hold: supported, some: partially supported. The paper's verdicts are beside them."
            + (
                " The paper states no hypothesis for the pilot; its finding is tested the same way."
                if table["hypothesis"].str.startswith("P").any()
                else ""
            ),
            "",
            "| | hypothesis (the paper's words) | measure | deciding test | verdict | paper |",
            "|---|---|---|---|---|---|",
        ]
        r: Any  # a row of the verdict table (text cells)
        for r in tested.itertuples(index=False):
            test = f"{r.anova}; {r.contrast_results}" if r.anova else r.contrast_results
            out.append(
                f"| {r.hypothesis} | {r.statement} | {r.measure} | {test} | **{r.verdict}** | {r.paper} |"
            )
        out.append("")
    line = untested_line(table)
    if line:
        out += [line, ""]
    overall = summary(table)
    if overall:
        out += ["Overall: " + "; ".join(f"{k} {v}" for k, v in overall.items()) + ".", ""]
    return out


@dataclass(frozen=True)
class ReportInputs:
    """Everything report.md says: the mapped results, the study, and the analysis tables.

    ``kept``: AssignmentIds analysed; ``ratings``: the analysed ratings (for agreement
    shares); ``figures``: measure -> PNG names (and ``"all"``); ``paper``: the paper's
    means (see :mod:`rlfd_study.analysis.paper_means`); ``notes``: what reading the files
    assumed; ``hypotheses``: the verdict table; ``stimuli``: ``stimuli.csv`` for the clips
    and stand-ins; ``excluded_workers``: names of the worker-list files applied.
    """

    results: Results
    cfg: StudyConfig
    excluded: pd.DataFrame
    kept: list[str]
    anova: pd.DataFrame
    desc: pd.DataFrame
    post: pd.DataFrame
    figures: dict[str, list[str]]
    paper: dict | None = None
    manipulation_checks: bool = False
    ratings: pd.DataFrame | None = None
    notes: list[str] = field(default_factory=list)
    hypotheses: pd.DataFrame | None = None
    stimuli: pd.DataFrame | None = None
    excluded_workers: list[str] = field(default_factory=list)


def markdown_report(r: ReportInputs) -> str:
    """The whole report.md as text: header, stimuli, participants and QC, manipulation
    check, results per measure, hypotheses, the paper's values, files."""
    out = _header_section(r)
    out += ["## Stimuli", "", *stimuli_text(r.stimuli, r.results)]
    out += _participants_section(r)
    manip = manipulation_text(r.results, r.anova, r.desc, r.post)
    if manip:
        out += ["## Manipulation check", "", *manip, ""]
    out += _results_section(r)
    if r.hypotheses is not None:
        out += ["## Hypotheses", "", *hypotheses_text(r.hypotheses)]
    out += _paper_section(r)
    out += _files_section(r)
    return "\n".join(out)


def _header_section(r: ReportInputs) -> list[str]:
    results, resp = r.results, r.results.responses
    title = "Pilot study (imitation delay)" if results.phase == "pilot" else "Main study (engagement modes)"
    out = [f"# {r.cfg.name}: {title}", ""]
    if is_simulated(resp):
        out += [
            "> **SIMULATED DATA.** These results were generated by `rlfd-study simulate-responses` from "
            "assumed means and SDs (WorkerIds starting with `SIM`); no participant took part. Nothing in "
            "this report is a finding.",
            "",
        ]
    out += [
        f"Results file: `{Path(results.file).name}`, {len(resp)} assignments, "
        f"{resp['participant_id'].nunique()} participants of the design "
        f"({results.sessions} sessions each).",
        "",
    ]
    if r.notes:
        out += [f"- Note: {note}" for note in r.notes] + [""]
    return out


def _participants_section(r: ReportInputs) -> list[str]:
    resp, excluded = r.results.responses, r.excluded
    kept_resp = resp[resp["AssignmentId"].isin(r.kept)]
    out = ["## Participants and quality control", ""]
    ages = kept_resp["age"].dropna()
    female = int(kept_resp["gender"].str.lower().str.strip().isin(["female", "f", "woman"]).sum())
    age_text = f"mean age: {ages.mean():.1f}" if len(ages) else "age not recorded"
    out.append(
        f"{len(r.kept)} responses are analysed ({age_text}, female: {female}); "
        f"{excluded['AssignmentId'].nunique()} of {len(resp)} assignments are excluded."
    )
    out.append("")
    if len(excluded):
        counts = excluded["reason"].value_counts()
        out += ["| reason | assignments |", "|---|---|"]
        out += [f"| {reason} | {int(counts[reason])} |" for reason in REASONS if reason in counts]
        out.append("")
        out.append("Every reason per assignment is listed in `exclusions.csv`.")
        out.append("")
    return out + ["Rules applied: " + "; ".join(_rules_applied(r)) + ".", ""]


def _rules_applied(r: ReportInputs) -> list[str]:
    """The QC rules of the study, in the order QC applies them."""
    cfg, results = r.cfg, r.results
    rules = []
    if cfg.qc.rejected_assignments:
        rules.append("rejected assignments")
    screening = cfg.survey.screening_items(results.phase)
    if cfg.qc.screening and screening:
        rules.append("screening: " + "; ".join(i.criterion for i in screening))
    if r.excluded_workers:
        rules.append("workers listed in " + ", ".join(f"`{f}`" for f in r.excluded_workers))
    if cfg.qc.duplicate_workers:
        rules.append("duplicate workers (the first submission is kept)")
    if cfg.qc.straight_lining:
        rules.append(
            "straight-lining (one answer to every Likert item)"
            if straight_lining_applies(results)
            else "straight-lining not judged (a single Likert item per video)"
        )
    if any(i.kind == "text" for i in results.items):
        rules.append("missing or too short reasons")
    if r.manipulation_checks:
        rules.append(
            f"failed manipulation checks (a cued mode rated at or below {cfg.qc.manipulation_threshold:g})"
        )
    rules.append("unanswered Likert items")
    if cfg.qc.duplicate_participants:
        rules.append(
            "a participant id answered by several workers (the first submission passing every other "
            "rule is kept)"
        )
    return rules


def _results_section(r: ReportInputs) -> list[str]:
    factor = r.results.factor
    by = "mode" if factor == "mode" else "time delay"
    out = [
        "## Results",
        "",
        f"One-way repeated measures ANOVA per measure with the {by} as the factor; "
        f"η² is {ETA2_KIND} eta squared (SS_effect / (SS_effect + SS_error)); "
        "post hoc: paired t tests, Bonferroni corrected.",
        "",
    ]
    for _, row in r.anova.iterrows():
        out += _measure_section(r, row, by)
    return out


def _measure_section(r: ReportInputs, row: pd.Series, by: str) -> list[str]:
    """One measure: its item, the ANOVA sentence, agreement, sphericity, post hoc, figures."""
    factor, levels = r.results.factor, r.results.levels
    texts = {i.id: i.text for i in r.results.items}
    measure = row["measure"]
    d = _desc_map(r.desc, factor, measure)
    out = [f"### {measure}", "", f"> {texts.get(measure, '')}", ""]
    verdict = "a significant" if decision_p(row) < ALPHA else "no significant"
    out.append(
        f"There is {verdict} difference between the {by}s: repeated measures ANOVA, "
        f"{fmt_decision(row)}. {_levels_text(factor, levels, d)}."
    )
    if r.ratings is not None:
        out += ["", agreement_text(r.ratings, factor, measure, levels)]
    sph = _sphericity_text(row)
    if sph:
        out += ["", sph]
    out += [""] + [f"- {s}" for s in posthoc_sentences(r.post, factor, measure, levels)] + [""]
    for fig in r.figures.get(measure, []):
        out.append(f"![{measure}]({fig})")
    out.append("")
    return out


def _paper_section(r: ReportInputs) -> list[str]:
    """The paper's M (SD) and F beside ours, where the paper (or the assumed values) has them."""
    if not r.paper:
        return []
    factor, levels = r.results.factor, r.results.levels
    rows = []
    block = r.paper.get(r.results.phase, {}).get("items", {})
    for _, row in r.anova.iterrows():
        spec = block.get(row["measure"])
        if not spec:
            continue
        d = _desc_map(r.desc, factor, row["measure"])
        for lv in levels:
            key = lv if lv in spec["levels"] else next((k for k in spec["levels"] if str(k) == str(lv)), None)
            if key is None or lv not in d:
                continue
            ref = spec["levels"][key]
            mark = " *assumed*" if "assumed" in ref else ""
            rows.append(
                f"| {row['measure']} | {level_label(factor, lv)} | {ref['mean']:.2f} ({ref['sd']:.2f}){mark} "
                f"| {d[lv][0]:.2f} ({d[lv][1]:.2f}) |"
            )
        if "F" in spec:
            implied = spec["F"] * row["df1"] / (spec["F"] * row["df1"] + row["df2"])
            rows.append(
                f"| {row['measure']} | F, η² | {spec['F']:.2f}, {fmt_fraction(spec.get('eta2', math.nan))} "
                f"(partial η² implied by its F: {fmt_fraction(implied)}) | {row['F']:.2f}, {fmt_fraction(row['eta2'])} |"
            )
    if not rows:
        return []
    return [
        "## Compared with the paper's reported values",
        "",
        "Values marked *assumed* are not reported in the paper (see "
        "`rlfd_study/analysis/paper_means.py`). The paper's η² values are larger than the "
        "partial η² its own F and df imply (F·df1 / (F·df1 + df2)); compare F rather than η².",
        "",
        "| measure | level | paper M (SD) | here M (SD) |",
        "|---|---|---|---|",
        *rows,
        "",
    ]


def _files_section(r: ReportInputs) -> list[str]:
    out = [
        "## Files",
        "",
        "`descriptives.csv` (M, SD, n per level), `anova.csv` (F, df, p, η², Mauchly's W and p, "
        "Greenhouse–Geisser ε and p), `posthoc.csv` (paired t tests, Bonferroni), "
        "`exclusions.csv`, `ratings.csv` (the analysed ratings, long format)"
        + (
            ", `hypotheses.csv` (each hypothesis, its deciding test and verdict)"
            if r.hypotheses is not None
            else ""
        )
        + ".",
        "",
    ]
    if "all" in r.figures:
        out += [f"![all measures]({r.figures['all'][0]})", ""]
    return out


# ----------------------------------------------------------------------------- figures


def _colors(levels: list):
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return [cmap(i % 10) for i in range(len(levels))]


def _means_figure(desc: pd.DataFrame, factor: str, levels: list, measure: str, text: str):
    import matplotlib.pyplot as plt

    d = _desc_map(desc, factor, measure)
    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    x = np.arange(len(levels))
    means = [d[lv][0] for lv in levels]
    sds = [d[lv][1] for lv in levels]
    ax.bar(
        x,
        means,
        yerr=clipped_errors(means, sds),
        capsize=4,
        color=_colors(levels),
        edgecolor="black",
        linewidth=0.6,
    )
    for xi, m in zip(x, means):
        ax.text(
            xi + 0.22, m - 0.08, f"{m:.2f}", ha="center", va="top", fontsize=8
        )  # beside the bar's error bar
    ax.set_xticks(x, [level_label(factor, lv) for lv in levels])
    ax.set_ylim(1, 7.2)
    ax.set_yticks(range(1, 8))
    ax.set_ylabel("mean rating (1-7)\nerror bars: ±SD within the scale", fontsize=8)
    ax.set_title("\n".join(textwrap.wrap(f"{measure}: {text}", 48)), fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    return fig


def clipped_errors(means, sds, low: float = 1.0, high: float = 7.0) -> np.ndarray:
    """Asymmetric error bars of ±SD cut at the ends of the rating scale (2 x n, for ``yerr``).

    >>> clipped_errors([6.5, 2.0], [1.0, 1.5]).tolist()
    [[1.0, 1.0], [0.5, 1.5]]
    """
    m = np.asarray(means, float)
    sd = np.nan_to_num(np.asarray(sds, float))
    return np.vstack([m - np.maximum(m - sd, low), np.minimum(m + sd, high) - m])


def _all_figure(desc: pd.DataFrame, factor: str, levels: list, measures: list[str]):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(5.0, 1.5 * len(measures) + 1.5), 3.8))
    width = 0.8 / len(levels)
    colors = _colors(levels)
    for j, lv in enumerate(levels):
        means, sds = [], []
        for m in measures:
            d = _desc_map(desc, factor, m)
            means.append(d[lv][0])
            sds.append(d[lv][1])
        x = np.arange(len(measures)) - 0.4 + width * (j + 0.5)
        ax.bar(
            x,
            means,
            width,
            yerr=clipped_errors(means, sds),
            capsize=2,
            color=colors[j],
            edgecolor="black",
            linewidth=0.5,
            label=level_label(factor, lv),
        )
    ax.set_xticks(np.arange(len(measures)), [m.replace("_", "\n") for m in measures], fontsize=8)
    ax.set_ylim(1, 7.2)
    ax.set_yticks(range(1, 8))
    ax.set_ylabel("mean rating (1-7)\n± SD within the scale", fontsize=8)
    ax.legend(ncol=len(levels), fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 1.15), frameon=False)
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    return fig


def _distribution_figure(ratings: pd.DataFrame, factor: str, levels: list, measure: str, low: str, high: str):
    import matplotlib
    import matplotlib.pyplot as plt

    r = ratings[ratings["measure"] == measure]
    counts = pd.crosstab(r[factor], r["rating"]).reindex(
        index=levels, columns=np.arange(1.0, 8.0), fill_value=0
    )
    share = counts.div(counts.sum(axis=1).replace(0, 1), axis=0).to_numpy()
    cmap = matplotlib.colormaps["RdYlGn"]
    fig, ax = plt.subplots(figsize=(6.4, 0.55 * len(levels) + 1.6))
    left = np.zeros(len(levels))
    y = np.arange(len(levels))[::-1]
    for point in range(7):
        ax.barh(
            y,
            share[:, point],
            left=left,
            color=cmap(point / 6),
            edgecolor="white",
            linewidth=0.5,
            label=str(point + 1),
        )
        for yi, x0, s in zip(y, left, share[:, point]):
            if s >= 0.08:
                ax.text(x0 + s / 2, yi, f"{100 * s:.0f}%", ha="center", va="center", fontsize=7)
        left += share[:, point]
    ax.set_yticks(y, [level_label(factor, lv) for lv in levels])
    ax.set_xlim(0, 1)
    ax.set_xlabel(f"share of ratings (1 = {low}, 7 = {high})")
    ax.set_title(f"{measure}: rating distribution", fontsize=9)
    ax.legend(ncol=7, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22), frameon=False)
    return fig


def save_figure(path: str | os.PathLike[str], fig) -> Path:
    """A figure as PNG (120 dpi), written atomically through :func:`rlfd_study.fileio.atomic_path`."""
    from rlfd_study.fileio import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120, bbox_inches="tight")
    return Path(path)


SIMULATED_MARK = "SIMULATED DATA"


def mark_simulated(fig) -> None:
    """Write :data:`SIMULATED_MARK` across a figure, so a copy of it never passes for a finding."""
    fig.text(
        0.5,
        0.5,
        SIMULATED_MARK,
        transform=fig.transFigure,
        ha="center",
        va="center",
        rotation=25,
        fontsize=26,
        fontweight="bold",
        color="red",
        alpha=0.35,
        zorder=10,
    )


def write_figures(
    out: Path, results: Results, ratings: pd.DataFrame, desc: pd.DataFrame
) -> dict[str, list[str]]:
    """Mean ± SD bars and rating distributions per measure, plus all measures together;
    each marked SIMULATED DATA when the results are ``simulate-responses``'.

    Returns ``{measure: [file names]}`` (and ``"all"``), relative to ``out``.
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    factor, levels = results.factor, results.levels
    simulated = is_simulated(results.responses)
    items = {i.id: i for i in results.analysed_items}
    measures = list(pd.unique(desc["measure"]))
    files: dict[str, list[str]] = {}
    for measure in measures:
        item = items[measure]
        names = [f"means_{measure}.png", f"distribution_{measure}.png"]
        for name, fig in zip(
            names,
            (
                _means_figure(desc, factor, levels, measure, item.text),
                _distribution_figure(ratings, factor, levels, measure, item.low, item.high),
            ),
        ):
            if simulated:
                mark_simulated(fig)
            save_figure(out / name, fig)
            plt.close(fig)
        files[measure] = names
    if len(measures) > 1:
        fig = _all_figure(desc, factor, levels, measures)
        if simulated:
            mark_simulated(fig)
        save_figure(out / "means_all.png", fig)
        plt.close(fig)
        files["all"] = ["means_all.png"]
    return files
