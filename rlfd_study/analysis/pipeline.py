"""The analysis pipeline behind ``rlfd-study analyze``, ``simulate-responses`` and
``qualify-workers``: files in, files out, one named step each.

``analyze``: study YAML + ``assignments.csv`` (+ the render's ``stimuli.csv``) + the
results export of the study's platform (MTurk: a batch results CSV) -> exclusions, descriptives, ANOVA, post hoc tests, hypotheses, figures and
``report.md``. The statistics, QC rules and report text live in their own modules
(:mod:`~rlfd_study.analysis.stats`, :mod:`~rlfd_study.analysis.qc`,
:mod:`~rlfd_study.analysis.report`); this module only reads, checks, chains and writes
(every output through :mod:`rlfd_study.fileio`). The CLI (:mod:`rlfd_study.analysis.cli`)
parses options and prints.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from rlfd_study.errors import InputError
from rlfd_study.platforms import Platform, get_platform

if TYPE_CHECKING:
    from rlfd_study.analysis.results import Results
    from rlfd_study.analysis.simulate import SimulationSpec
    from rlfd_study.study.config import StudyConfig


@dataclass(frozen=True)
class AnalysisRequest:
    """What ``rlfd-study analyze`` was asked.

    ``phase``: None infers it from the results; ``manipulation_checks``: None takes
    ``qc.manipulation_checks`` of the study; ``exclude_workers``: files listing workers to
    exclude (see ``read_worker_list``); ``stimuli_csv``: the render's ``stimuli.csv``
    (default: beside the assignments, if there): the assignments are checked against it,
    and its ``clip``/``stand_in`` columns go into the report.
    """

    results_csv: Path
    study: Path
    assignments_csv: Path
    out: Path
    phase: str | None = None
    manipulation_checks: bool | None = None
    exclude_workers: list[Path] = field(default_factory=list)
    stimuli_csv: Path | None = None


@dataclass
class AnalysisSummary:
    """What ``analyze`` did: ``n`` responses analysed, ``excluded`` assignments, the ANOVA
    and hypotheses tables, the ``notes`` said, the ``files`` and ``figures`` written."""

    phase: str
    n: int
    excluded: int
    anova: pd.DataFrame
    files: dict[str, Path]
    figures: dict[str, list[str]]
    notes: list[str]
    hypotheses: pd.DataFrame | None


@dataclass(frozen=True)
class _Tables:
    """The statistics of one analysis (see :mod:`rlfd_study.analysis.stats`)."""

    desc: pd.DataFrame
    anova: pd.DataFrame
    post: pd.DataFrame
    verdicts: pd.DataFrame | None


@dataclass(frozen=True)
class _Inputs:
    """The files of one analysis, read and checked against each other: the study, the
    results (mapped onto the assignments), ``stimuli.csv`` (None: not there) and the notes."""

    cfg: StudyConfig
    results: Results
    stimuli: pd.DataFrame | None
    notes: list[str]


def run_analysis(req: AnalysisRequest) -> AnalysisSummary:
    """Results CSV -> exclusions, descriptives, ANOVA, post hoc, hypotheses, figures and
    report.md in ``req.out`` (see the module docstring)."""
    from rlfd_study.analysis import qc as qc_mod
    from rlfd_study.analysis import report
    from rlfd_study.analysis.paper_means import paper_means
    from rlfd_study.fileio import atomic_write_text

    inputs = _read_inputs(req)
    cfg, results = inputs.cfg, inputs.results
    qc = (
        cfg.qc
        if req.manipulation_checks is None
        else cfg.qc.model_copy(update={"manipulation_checks": req.manipulation_checks})
    )
    platform = get_platform(cfg.platform)
    listed = listed_workers(req.exclude_workers, platform)
    excluded = qc_mod.exclusions(results, qc, cfg.survey, listed)
    notes = inputs.notes + _listed_note(results, listed, req.exclude_workers)
    kept = qc_mod.kept_assignments(results, excluded)
    ratings = analysed_ratings(results, kept, req)
    req.out.mkdir(parents=True, exist_ok=True)
    tables = _statistics(results, ratings)
    files = _write_tables(req.out, excluded, ratings, tables)
    figures = report.write_figures(req.out, results, ratings, tables.desc)
    text = report.markdown_report(
        report.ReportInputs(
            results,
            cfg,
            excluded,
            kept,
            tables.anova,
            tables.desc,
            tables.post,
            figures,
            paper=paper_means(),
            manipulation_checks=qc.manipulation_checks,
            ratings=ratings,
            notes=notes,
            hypotheses=tables.verdicts,
            stimuli=inputs.stimuli,
            excluded_workers=sorted({p.name for p in req.exclude_workers}),
        )
    )
    files["report"] = atomic_write_text(req.out / "report.md", text)
    excluded_n = excluded["AssignmentId"].nunique()
    return AnalysisSummary(
        results.phase, len(kept), excluded_n, tables.anova, files, figures, notes, tables.verdicts
    )


def _listed_note(results: Results, listed: dict[str, str], paths: list[Path]) -> list[str]:
    """How many workers of the ``--exclude-workers`` lists answered this batch (a list that
    matches none is said, not silently ignored)."""
    from rlfd_study.analysis import qc as qc_mod

    if not paths:
        return []
    matched, by_case = qc_mod.listed_matches(results, listed)
    files = ", ".join(sorted({p.name for p in paths}))
    text = f"--exclude-workers ({files}): {matched} of the {len(listed)} listed workers answered this batch"
    if by_case:
        text += f" ({by_case} of them listed in another case: WorkerIds are compared ignoring case)"
    return [text + ("; the rest did not take part" if matched < len(listed) else "")]


def _read_inputs(req: AnalysisRequest) -> _Inputs:
    """Read the study, the assignments, ``stimuli.csv`` and the results, and check that
    they belong together (stimulus ids, conditions) before anything is computed."""
    from rlfd_study.analysis.results import load_results
    from rlfd_study.study.assignments import read_assignments
    from rlfd_study.study.config import load_study

    cfg = load_study(req.study)
    assignments = read_assignments(req.assignments_csv)
    stimuli, stimuli_path, notes = _read_stimuli(req)
    notes += study_id_check(cfg, assignments, req.assignments_csv, req.study)
    results = load_results(
        req.results_csv, cfg, assignments, req.phase, assignments_file=str(req.assignments_csv)
    )
    if stimuli is not None:
        _check_stimuli(stimuli, stimuli_path, assignments, results.phase, req.assignments_csv)
    return _Inputs(cfg, results, stimuli, results.notes + notes)


def _read_stimuli(req: AnalysisRequest) -> tuple[pd.DataFrame | None, Path, list[str]]:
    """The render's ``stimuli.csv`` (given, or beside the assignments), its path, and a note
    when there is none."""
    from rlfd_study.study.manifest import read_stimuli_table

    path = req.stimuli_csv if req.stimuli_csv is not None else req.assignments_csv.parent / "stimuli.csv"
    if path.exists():
        return read_stimuli_table(path), path, []
    if req.stimuli_csv is not None:
        raise InputError("file not found", file=req.stimuli_csv)
    return (
        None,
        path,
        [
            f"no stimuli.csv beside {req.assignments_csv.name}: the assignments are not checked "
            "against the rendered stimuli and the report cannot name the clips (pass --stimuli)"
        ],
    )


def _check_stimuli(
    stimuli: pd.DataFrame, stimuli_path: Path, assignments: pd.DataFrame, phase: str, assignments_csv: Path
) -> None:
    """The phase's assignments name robot stimuli of ``stimuli.csv`` with their conditions."""
    from rlfd_study.analysis.results import check_against_stimuli

    robot = stimuli[stimuli["role"] == "robot"]
    check_against_stimuli(
        assignments[assignments["phase"] == phase], robot, stimuli_path.name, str(assignments_csv)
    )


def study_id_check(
    cfg: StudyConfig, assignments: pd.DataFrame, assignments_csv: Path, study: Path
) -> list[str]:
    """The assignments' stimulus ids must be ids this study YAML plans (with the blinding
    secret beside the assignments): another study's YAML or assignments is an error. Returns
    notes where it cannot be checked."""
    from rlfd_study.study.blinding import study_secret
    from rlfd_study.study.plan import plan_study

    secret = study_secret(assignments_csv.parent, create=False)
    try:
        planned = {s.stimulus_id for s in plan_study(cfg, hash_inputs=False, secret=secret)}
    except InputError as exc:
        return [
            f"the stimulus ids were not checked against the study YAML (it cannot be planned here: "
            f"{exc.problems[0].message})"
        ]
    ids = list(dict.fromkeys(assignments["stimulus_id"]))
    foreign = [i for i in ids if i not in planned]
    if not foreign:
        return []
    if secret is None:
        return [
            f"no blinding.secret beside {assignments_csv.name}: cannot check that the assignments were made "
            f"from {study.name} (study {cfg.name!r})"
        ]
    raise InputError(
        f"{len(foreign)} of the {len(ids)} stimulus ids in {assignments_csv.name} (e.g. {foreign[0]!r}) "
        f"are not ones that {study.name} (study {cfg.name!r}) plans with the blinding secret beside "
        "them: the assignments belong to another study YAML, or the YAML changed since "
        "`rlfd-study counterbalance`",
        file=study,
    )


def listed_workers(paths: list[Path], platform: Platform) -> dict[str, str]:
    """WorkerId -> the name of the first file that lists it (files of ``platform``)."""
    listed: dict[str, str] = {}
    for path in paths:
        for worker in platform.read_worker_list(path):
            listed.setdefault(worker, path.name)
    return listed


def analysed_ratings(results, kept: list[str], req: AnalysisRequest) -> pd.DataFrame:
    """The kept responses' ratings of the analysed items (column ``measure``), in item order,
    then by assignment and session; refuses fewer than two responses."""
    measures = [i.id for i in results.analysed_items]
    if not measures:
        raise InputError(f"the {results.phase} survey has no Likert item to analyse", file=req.study)
    ratings = results.ratings[
        results.ratings["AssignmentId"].isin(kept) & results.ratings["item"].isin(measures)
    ].rename(columns={"item": "measure"})
    order = {m: i for i, m in enumerate(measures)}
    ratings = ratings.sort_values(
        ["measure", "AssignmentId", "session"],
        kind="stable",
        key=lambda c: c.map(order) if c.name == "measure" else c,
    )
    if ratings["AssignmentId"].nunique() < 2:
        raise InputError(
            f"only {ratings['AssignmentId'].nunique()} responses pass quality control; "
            "the ANOVA needs at least two (see exclusions.csv)",
            file=req.results_csv,
        )
    return ratings


def _statistics(results, ratings: pd.DataFrame) -> _Tables:
    from rlfd_study.analysis import hypotheses as hyp
    from rlfd_study.analysis import stats

    table = stats.LongTable(ratings, "rating", results.factor, "AssignmentId", "measure", results.levels)
    desc = stats.descriptives_table(table)
    anova = stats.anova_table(table)
    post = stats.posthoc_table(table)
    return _Tables(desc, anova, post, hyp.verdicts(anova, post, desc, results.phase, results.levels))


def _write_tables(out: Path, excluded: pd.DataFrame, ratings: pd.DataFrame, t: _Tables) -> dict[str, Path]:
    from rlfd_study.analysis.results import write_csv

    files = {
        "exclusions": write_csv(out / "exclusions.csv", excluded),
        "descriptives": write_csv(out / "descriptives.csv", t.desc),
        "anova": write_csv(out / "anova.csv", t.anova),
        "posthoc": write_csv(out / "posthoc.csv", t.post),
        "ratings": write_csv(out / "ratings.csv", ratings),
    }
    if t.verdicts is not None:
        files["hypotheses"] = write_csv(out / "hypotheses.csv", t.verdicts)
    return files


# ----------------------------------------------------------------------------- qualify-workers


def write_qualification(
    lists: list[Path], qualification: str, out: Path, score: int = 1, platform: Platform | None = None
) -> list[str]:
    """The platform's file (MTurk, the default: the requester site's worker-upload CSV)
    assigning ``qualification`` to every worker of ``lists`` (results exports or WorkerId
    lists); returns the workers, in first-seen order."""
    from rlfd_study.fileio import atomic_write_text

    platform = platform or get_platform("mturk")
    platform.qualification_table([], qualification, score)  # a bad name is said before any file is read
    workers: list[str] = []
    for path in lists:
        workers += [w for w in platform.read_worker_list(path) if w not in workers]
    atomic_write_text(out, platform.qualification_text(workers, qualification, score))
    return workers


# ----------------------------------------------------------------------------- simulate-responses


@dataclass(frozen=True)
class SimulationRequest:
    """What ``rlfd-study simulate-responses`` was asked (``means``/``batch``/``seed`` None:
    the paper's means, the platform's per-participant file (``mturk_batch_<phase>.csv``)
    beside the assignments if present, the study seed)."""

    study: Path
    assignments_csv: Path
    out: Path
    phase: str = "main"
    means: Path | None = None
    batch: Path | None = None
    seed: int | None = None
    bad_per_kind: int = 2


@dataclass
class SimulationSummary:
    results: Path
    planted: Path
    assignments: int
    planted_count: int


def read_means(path: Path | None) -> tuple[dict, str]:
    """The means/SDs mapping (default: the paper's) and its source name for messages; a
    user's file is read by the one guarded YAML loader (file:line errors, alias/depth caps)."""
    from rlfd_study.analysis.paper_means import paper_means
    from rlfd_study.yamlload import load_yaml

    if path is None:
        return paper_means(), "paper_means"
    return load_yaml(path, "means file")[0], str(path)


@dataclass(frozen=True)
class SimulationInputs:
    """What a simulation was asked, the spec read from its files (the study, its assignments,
    the means and the batch; None: rebuilt from the assignments, ids salted with the
    blinding secret) and notes on what was assumed."""

    req: SimulationRequest
    spec: SimulationSpec
    notes: list[str]


def simulation_inputs(req: SimulationRequest) -> SimulationInputs:
    """Read what :func:`simulate_to_files` needs; ``notes`` say what was assumed."""
    from rlfd_study.analysis.simulate import SimulationSpec
    from rlfd_study.study.assignments import read_assignments
    from rlfd_study.study.config import PHASES, load_study

    if req.phase not in PHASES:
        raise InputError(f"expected pilot or main, got {req.phase!r}", field="--phase")
    cfg = load_study(req.study)
    platform = get_platform(cfg.platform)
    table = read_assignments(req.assignments_csv)
    means, source = read_means(req.means)
    path = (
        req.batch
        if req.batch is not None
        else platform.participant_file(req.assignments_csv.parent, req.phase)
    )
    batch = platform.read_participants(path).frame if req.batch is not None or path.exists() else None
    secret, notes = None, []
    if batch is None:
        from rlfd_study.study.blinding import study_secret

        secret = study_secret(req.assignments_csv.parent, create=False)
        notes.append(f"no {path.name} beside the assignments: its rows are rebuilt from them")
    spec = SimulationSpec(
        cfg,
        table,
        req.phase,
        means=means,
        batch=batch,
        seed=req.seed,
        bad_per_kind=req.bad_per_kind,
        source=source,
        secret=secret,
    )
    return SimulationInputs(req, spec, notes)


def simulate_to_files(inputs: SimulationInputs) -> SimulationSummary:
    """Simulated results and the planted table (``<stem>.planted.csv``), written beside each other."""
    from rlfd_study.analysis.results import write_csv
    from rlfd_study.analysis.simulate import simulate_results

    req = inputs.req
    results, planted = simulate_results(inputs.spec)
    write_csv(req.out, results)
    planted_path = req.out.with_name(req.out.stem + ".planted.csv")
    write_csv(planted_path, planted)
    return SimulationSummary(req.out, planted_path, len(results), len(planted))
