"""``main.delay: from_pilot``: the main study's imitation delay decided from the pilot's analysis.

The paper (Section 4.2) keeps the delay whose "actually learning" rating is highest and, by the
Bonferroni post hoc tests, significantly above each other delay (1.0 s above 0.5 s and 2.0 s,
both p < .01). :func:`choose_pilot_delay` is that decision on ``analyze --phase pilot``'s
``descriptives.csv`` and ``posthoc.csv`` (pure pandas); :func:`pilot_delay` reads the files of
``main.pilot_analysis`` and says what to run first when they are not there, or stops with the
figures when no delay wins. The study layer reads the analysis CSV files itself (it sits below
the analysis layer).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from rlfd_study.choices import FROM_PILOT
from rlfd_study.errors import InputError

if TYPE_CHECKING:
    import pandas as pd

    from rlfd_study.study.config import StudyConfig

#: the significance level of the post hoc tests (the paper's p < .05)
ALPHA = 0.05
DESCRIPTIVES, POSTHOC = "descriptives.csv", "posthoc.csv"


@dataclass(frozen=True)
class DelayDecision:
    """The pilot's verdict: ``delay_s`` (None without a clear winner), the mean rating of each
    delay and the post hoc tests of the best against the others (``(other, p_bonf, mean_diff)``)."""

    delay_s: float | None
    means: dict[float, float]
    tests: tuple[tuple[float, float, float], ...]

    def figures(self) -> str:
        """The means and p values, as one line of text."""
        means = ", ".join(f"{d:g} s M = {m:.2f}" for d, m in sorted(self.means.items()))
        tests = "; ".join(
            f"vs {o:g} s: p_bonf = {p:.3g}, mean difference {md:+.2f}" for o, p, md in self.tests
        )
        return f"{means}; best against the others: {tests}" if tests else means


def choose_pilot_delay(
    descriptives: pd.DataFrame, posthoc: pd.DataFrame, measure: str, alpha: float = ALPHA
) -> DelayDecision:
    """The delay whose ``measure`` mean is highest and above every other delay by the
    Bonferroni post hoc tests (``p_bonf < alpha`` and a positive difference), else None.

    ``descriptives``: ``measure, delay_s, mean, ...``; ``posthoc``: ``measure, delay_s_a,
    delay_s_b, ..., p_bonf, mean_diff`` (``mean_diff`` = mean of a - b), as ``analyze`` writes them.

    >>> import pandas as pd
    >>> d = pd.DataFrame({"measure": ["learning"] * 2, "delay_s": [0.5, 1.0], "mean": [3.0, 6.0]})
    >>> p = pd.DataFrame({"measure": ["learning"], "delay_s_a": [0.5], "delay_s_b": [1.0],
    ...                   "p_bonf": [0.001], "mean_diff": [-3.0]})
    >>> choose_pilot_delay(d, p, "learning").delay_s
    1.0
    """
    d = descriptives[descriptives["measure"] == measure]
    means = {float(k): float(v) for k, v in zip(d["delay_s"], d["mean"])}
    if not means:
        return DelayDecision(None, {}, ())
    best = max(means, key=lambda delay: means[delay])
    p = posthoc[posthoc["measure"] == measure]
    tests = []
    for other in sorted(set(means) - {best}):
        a, b = p["delay_s_a"].astype(float), p["delay_s_b"].astype(float)
        row = p[((a == best) & (b == other)) | ((a == other) & (b == best))]
        if row.empty:
            tests.append((other, float("nan"), means[best] - means[other]))
            continue
        r = row.iloc[0]
        sign = 1.0 if float(r["delay_s_a"]) == best else -1.0
        tests.append((other, float(r["p_bonf"]), sign * float(r["mean_diff"])))
    wins = all(pb < alpha and md > 0 for _, pb, md in tests)
    return DelayDecision(best if wins else None, means, tuple(tests))


@dataclass(frozen=True)
class PilotDelay:
    """The delay taken from the pilot and the sha256 of the post hoc file that decided it."""

    delay_s: float
    sha256: str
    folder: Path


def pilot_analysis_dir(cfg: StudyConfig) -> Path:
    """``main.pilot_analysis``, else ``<output.dir>/analysis/pilot`` (against the study file)."""
    given = cfg.main.pilot_analysis if cfg.main is not None else None
    return cfg.resolve(given) if given else cfg.resolve(cfg.output.dir) / "analysis" / "pilot"


def run_first(cfg: StudyConfig) -> str:
    """The commands that produce the pilot's analysis, in order."""
    study = cfg.source or "STUDY.yaml"
    folder = pilot_analysis_dir(cfg)
    return (
        f"rlfd-study render {study} --only pilot; rlfd-study counterbalance {study}; "
        f"rlfd-study survey {study}; run the pilot on the platform; then "
        f"rlfd-study analyze RESULTS.csv --study {study} --phase pilot --out {folder}"
    )


def pilot_measure(cfg: StudyConfig) -> str:
    """The pilot's rating that decides: its first likert item (the paper's "actually learning")."""
    items = [i for i in cfg.survey.pilot_items if i.kind == "likert"]
    if not items:
        raise InputError("main.delay: from_pilot needs a likert pilot item", field="survey.pilot_items")
    return items[0].id


def pilot_pending(cfg: StudyConfig) -> str | None:
    """None when the main delay is known (a number, or the pilot analysed); else what to run first."""
    if cfg.main is None or cfg.main.delay != FROM_PILOT:
        return None
    folder = pilot_analysis_dir(cfg)
    if (folder / DESCRIPTIVES).is_file() and (folder / POSTHOC).is_file():
        return None
    return (
        f"from_pilot: the pilot is not analysed yet (no {DESCRIPTIVES} and {POSTHOC} in "
        f"{folder}); run first: {run_first(cfg)}"
    )


def pilot_delay(cfg: StudyConfig) -> PilotDelay:
    """The main delay from the pilot's analysis; InputError (exit 2) when it is missing or no
    delay wins (the message gives the means and p values and asks for ``main.delay``)."""
    from rlfd_study.csvfile import read_csv_records

    pending = pilot_pending(cfg)
    if pending:
        raise InputError(pending, **cfg.where("main", "delay"))
    folder = pilot_analysis_dir(cfg)
    desc, _ = read_csv_records(folder / DESCRIPTIVES)
    post, _ = read_csv_records(folder / POSTHOC)
    need = {DESCRIPTIVES: (desc, ("measure", "delay_s", "mean")), POSTHOC: (post, _POSTHOC_COLUMNS)}
    for name, (table, cols) in need.items():
        missing = [c for c in cols if c not in table.columns]
        if missing:
            raise InputError(
                f"not a pilot analysis (no column {', '.join(missing)}): run analyze --phase pilot --out {folder}",
                file=folder / name,
                line=1,
            )
    measure = pilot_measure(cfg)
    try:
        decision = choose_pilot_delay(desc, post, measure)
    except ValueError:
        raise InputError(
            "expected numbers in delay_s, mean, p_bonf, mean_diff", file=folder / POSTHOC
        ) from None
    if not decision.means:
        raise InputError(
            f"no {measure!r} rows: run analyze --phase pilot --out {folder}", file=folder / DESCRIPTIVES
        )
    if decision.delay_s is None:
        raise InputError(
            f"from_pilot: no delay is rated highest and above every other by the Bonferroni "
            f"post hoc tests (p_bonf < {ALPHA:g}) on {measure!r}: {decision.figures()}. "
            "Decide and set main.delay to a number of seconds",
            **cfg.where("main", "delay"),
        )
    sha = hashlib.sha256((folder / POSTHOC).read_bytes()).hexdigest()
    return PilotDelay(decision.delay_s, sha, folder)


_POSTHOC_COLUMNS = ("measure", "delay_s_a", "delay_s_b", "p_bonf", "mean_diff")


def main_delay_s(cfg: StudyConfig) -> float:
    """``main.delay`` in seconds, from the pilot for ``from_pilot`` (:func:`pilot_delay`)."""
    if cfg.main is None:
        raise InputError("the study has no main phase", field="main")
    delay = cfg.main.delay
    return pilot_delay(cfg).delay_s if delay == FROM_PILOT else float(delay)


def pilot_sha256(cfg: StudyConfig) -> str:
    """The sha256 of the post hoc file the main delay came from ("" for a delay set by number)."""
    if cfg.main is None or cfg.main.delay != FROM_PILOT:
        return ""
    return pilot_delay(cfg).sha256
