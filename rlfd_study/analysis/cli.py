"""``rlfd-study analyze`` and ``rlfd-study simulate-responses``: thin commands.

Heavy imports (pandas, scipy, matplotlib) happen inside the functions. Every output is
written to a temporary file in the output directory and renamed.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from rlfd_study.cliutil import App
from rlfd_study.errors import InputError

app = App(help="Analysis of MTurk results (QC, repeated-measures ANOVA, report).")


def _study_id_check(cfg, assignments, assignments_csv: Path, study: Path) -> list[str]:
    """The assignments' stimulus ids must be ids this study YAML plans (with the blinding
    secret beside the assignments): another study's YAML or assignments is an error. Returns
    notes where it cannot be checked."""
    from rlfd_study.study.blinding import study_secret
    from rlfd_study.study.plan import plan_study

    secret = study_secret(assignments_csv.parent, create=False)
    try:
        planned = {s.stimulus_id for s in plan_study(cfg, hash_inputs=False, secret=secret)}
    except InputError as exc:
        return [f"the stimulus ids were not checked against the study YAML (it cannot be planned here: "
                f"{exc.problems[0].message})"]
    ids = list(dict.fromkeys(assignments["stimulus_id"]))
    foreign = [i for i in ids if i not in planned]
    if not foreign:
        return []
    if secret is None:
        return [f"no blinding.secret beside {assignments_csv.name}: cannot check that the assignments were made "
                f"from {study.name} (study {cfg.name!r})"]
    raise InputError(f"{len(foreign)} of the {len(ids)} stimulus ids in {assignments_csv.name} (e.g. {foreign[0]!r}) "
                     f"are not ones that {study.name} (study {cfg.name!r}) plans with the blinding secret beside "
                     "them: the assignments belong to another study YAML, or the YAML changed since "
                     "`rlfd-study counterbalance`", file=study)


def run_analysis(results_csv: Path, study: Path, assignments_csv: Path, out: Path,
                 phase: str | None = None, manipulation_checks: bool | None = None,
                 exclude_workers: list[Path] | None = None, stimuli_csv: Path | None = None) -> dict:
    """Results CSV -> exclusions, descriptives, ANOVA, post hoc, hypotheses, figures and
    report.md in ``out``.

    ``exclude_workers``: files listing workers to exclude (see ``read_worker_list``).
    ``stimuli_csv``: the render's ``stimuli.csv`` (default: beside the assignments, if
    there): the assignments are checked against it, and its ``clip``/``stand_in``
    columns go into the report. Returns a summary: ``phase, n, excluded, anova`` (the
    ANOVA table), ``notes`` and ``files``.
    """
    from rlfd_study.analysis import qc as qc_mod
    from rlfd_study.analysis import report, stats
    from rlfd_study.analysis.paper_means import paper_means
    from rlfd_study.analysis import hypotheses as hyp
    from rlfd_study.analysis.results import (
        check_against_stimuli, load_results, read_assignments, read_stimuli_table, read_worker_list,
        write_csv,
    )
    from rlfd_study.fileio import atomic_write_text
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    assignments = read_assignments(assignments_csv)
    notes: list[str] = []
    stimuli = None
    stimuli_path = stimuli_csv if stimuli_csv is not None else assignments_csv.parent / "stimuli.csv"
    if stimuli_path.exists():
        stimuli = read_stimuli_table(stimuli_path)
    elif stimuli_csv is not None:
        raise InputError("file not found", file=stimuli_csv)
    else:
        notes.append(f"no stimuli.csv beside {assignments_csv.name}: the assignments are not checked against the "
                     "rendered stimuli and the report cannot name the clips (pass --stimuli)")
    notes += _study_id_check(cfg, assignments, assignments_csv, study)
    results = load_results(results_csv, cfg, assignments, phase, assignments_file=str(assignments_csv))
    if stimuli is not None:
        robot = stimuli[stimuli["role"].isin(["", "robot"])]
        check_against_stimuli(assignments[assignments["phase"] == results.phase], robot, stimuli_path.name,
                              str(assignments_csv))
    notes = results.notes + notes
    listed: dict[str, str] = {}
    for path in exclude_workers or []:
        for worker in read_worker_list(path):
            listed.setdefault(worker, path.name)
    qc = cfg.qc if manipulation_checks is None else cfg.qc.model_copy(
        update={"manipulation_checks": manipulation_checks})
    excluded = qc_mod.exclusions(results, qc, cfg.survey, listed)
    kept = qc_mod.kept_assignments(results, excluded)
    measures = [i.id for i in results.analysed_items]
    if not measures:
        raise InputError(f"the {results.phase} survey has no Likert item to analyse", file=study)
    ratings = results.ratings[results.ratings["AssignmentId"].isin(kept)
                              & results.ratings["item"].isin(measures)].rename(columns={"item": "measure"})
    order = {m: i for i, m in enumerate(measures)}
    ratings = ratings.sort_values(["measure", "AssignmentId", "session"], kind="stable",
                                  key=lambda c: c.map(order) if c.name == "measure" else c)
    if ratings["AssignmentId"].nunique() < 2:
        raise InputError(f"only {ratings['AssignmentId'].nunique()} responses pass quality control; "
                         "the ANOVA needs at least two (see exclusions.csv)", file=results_csv)
    factor, levels = results.factor, results.levels
    out.mkdir(parents=True, exist_ok=True)
    desc = stats.descriptives_table(ratings, "rating", factor, "measure", levels)
    anova = stats.anova_table(ratings, "rating", factor, "AssignmentId", "measure", levels)
    post = stats.posthoc_table(ratings, "rating", factor, "AssignmentId", "measure", levels)
    verdicts = hyp.verdicts(anova, post, desc, results.phase, levels)
    files = {
        "exclusions": write_csv(out / "exclusions.csv", excluded),
        "descriptives": write_csv(out / "descriptives.csv", desc),
        "anova": write_csv(out / "anova.csv", anova),
        "posthoc": write_csv(out / "posthoc.csv", post),
        "ratings": write_csv(out / "ratings.csv", ratings),
    }
    if verdicts is not None:
        files["hypotheses"] = write_csv(out / "hypotheses.csv", verdicts)
    figures = report.write_figures(out, results, ratings, desc)
    text = report.markdown_report(results, cfg, excluded, kept, anova, desc, post, figures,
                                  paper=paper_means(), manipulation_checks=qc.manipulation_checks,
                                  ratings=ratings, notes=notes, hypotheses=verdicts, stimuli=stimuli,
                                  excluded_workers=sorted({p.name for p in exclude_workers or []}))
    files["report"] = atomic_write_text(out / "report.md", text)
    return {"phase": results.phase, "n": len(kept), "excluded": excluded["AssignmentId"].nunique(),
            "anova": anova, "files": files, "figures": figures, "notes": notes, "hypotheses": verdicts}


@app.command()
def analyze(
    results: Path = typer.Argument(..., help="MTurk batch results CSV as downloaded"),
    study: Path = typer.Option(..., "--study", help="study YAML"),
    assignments: Path = typer.Option(..., "--assignments", help="assignments.csv of the study"),
    phase: Optional[str] = typer.Option(None, "--phase", help="pilot or main (default: inferred)"),
    out: Path = typer.Option(..., "--out", help="output directory"),
    manipulation_checks: Optional[bool] = typer.Option(
        None, "--manipulation-checks/--no-manipulation-checks",
        help="exclude responses failing a manipulation check (default: qc.manipulation_checks)"),
    exclude_workers: Optional[list[Path]] = typer.Option(
        None, "--exclude-workers", help="exclude workers listed in FILE: an earlier batch's results CSV (e.g. the "
        "pilot's) or a text file with one WorkerId per line; may repeat"),
    stimuli: Optional[Path] = typer.Option(
        None, "--stimuli", help="the render's stimuli.csv (default: beside the assignments)"),
) -> None:
    """QC, descriptives, repeated-measures ANOVA, Bonferroni post hoc tests, hypotheses, figures, report.md."""
    from rlfd_study.analysis.report import fmt_decision
    from rlfd_study.study.config import PHASES

    if phase is not None and phase not in PHASES:
        raise InputError(f"expected pilot or main, got {phase!r}", field="--phase")
    summary = run_analysis(results, study, assignments, out, phase, manipulation_checks,
                           exclude_workers=list(exclude_workers or []), stimuli_csv=stimuli)
    for note in summary["notes"]:
        typer.echo(f"note: {note}", err=True)
    typer.echo(f"{summary['phase']}: {summary['n']} responses analysed, {summary['excluded']} excluded")
    for _, row in summary["anova"].iterrows():
        typer.echo(f"  {row['measure']}: {fmt_decision(row)}")
    if summary["hypotheses"] is not None:
        h = summary["hypotheses"]
        typer.echo("  hypotheses: " + ", ".join(f"{r.hypothesis} {r.verdict}" for r in h.itertuples()))
    typer.echo(f"report: {summary['files']['report']}")


@app.command("qualify-workers")
def qualify_workers(
    lists: list[Path] = typer.Argument(..., help="results CSVs of earlier batches (e.g. the pilot's) or text files "
                                                 "with one WorkerId per line"),
    qualification: str = typer.Option(..., "--qualification", help="the qualification type's name on the "
                                                                   "requester site, e.g. 'rlfd pilot participant'"),
    out: Path = typer.Option(..., "--out", help="worker CSV to upload (Manage > Workers > Upload CSV)"),
    score: int = typer.Option(1, "--score", min=0, max=100, help="the qualification score to assign"),
) -> None:
    """The requester site's worker-upload CSV that assigns a qualification to every listed worker,
    so the next HIT can require that the qualification "has not been granted"."""
    import re

    from rlfd_study.analysis.results import qualification_upload, read_worker_list, write_csv

    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9 _.-]{0,99}", qualification):
        raise InputError("expected a qualification name of letters, digits, spaces, '_', '.', '-' "
                         f"(as created on the requester site), got {qualification!r}", field="--qualification")
    workers: list[str] = []
    for path in lists:
        workers += [w for w in read_worker_list(path) if w not in workers]
    write_csv(out, qualification_upload(workers, qualification, score))
    typer.echo(f"{len(workers)} workers -> {out} (column UPDATE-{qualification} = {score})")


@app.command("simulate-responses")
def simulate_responses(
    study: Path = typer.Option(..., "--study", help="study YAML"),
    assignments: Path = typer.Option(..., "--assignments", help="assignments.csv of the study"),
    phase: str = typer.Option("main", "--phase", help="pilot or main"),
    means: Optional[Path] = typer.Option(None, "--means", help="YAML of means/SDs (default: the paper's)"),
    out: Path = typer.Option(..., "--out", help="results CSV to write (planted rows: <stem>.planted.csv)"),
    batch: Optional[Path] = typer.Option(
        None, "--batch", help="batch input CSV for the Input.* columns (default: mturk_batch_<phase>.csv "
                              "beside the assignments if present, else rebuilt)"),
    seed: Optional[int] = typer.Option(None, "--seed", help="default: the study seed"),
    bad_per_kind: int = typer.Option(2, "--bad-per-kind", min=0, help="planted bad responses of each kind"),
) -> None:
    """Synthetic MTurk batch results (download format) from means and SDs, with planted bad rows."""
    import yaml

    from rlfd_study.analysis.paper_means import paper_means
    from rlfd_study.analysis.results import read_assignments, read_csv_records, write_csv
    from rlfd_study.analysis.simulate import simulate_results
    from rlfd_study.study.config import PHASES, load_study

    if phase not in PHASES:
        raise InputError(f"expected pilot or main, got {phase!r}", field="--phase")
    cfg = load_study(study)
    table = read_assignments(assignments)
    if means is None:
        spec, source = paper_means(), "paper_means"
    else:
        try:
            spec = yaml.safe_load(means.read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError(f"cannot read the means file: {exc.strerror}", file=means) from None
        except yaml.YAMLError as exc:
            raise InputError(f"not valid YAML: {exc}", file=means) from None
        source = str(means)
    batch_path = batch if batch is not None else assignments.parent / f"mturk_batch_{phase}.csv"
    batch_rows = None
    if batch is not None or batch_path.exists():
        batch_rows, _ = read_csv_records(batch_path)
        if "participant_id" not in batch_rows.columns:
            raise InputError("expected a participant_id column", file=batch_path, line=1)
    secret = None
    if batch_rows is None:
        from rlfd_study.study.blinding import study_secret

        secret = study_secret(assignments.parent, create=False)
        typer.echo(f"note: no {batch_path.name} beside the assignments: the Input.* columns are rebuilt from them",
                   err=True)
    results, planted = simulate_results(cfg, table, phase, means=spec, batch=batch_rows, seed=seed,
                                        bad_per_kind=bad_per_kind, source=source, secret=secret)
    write_csv(out, results)
    planted_path = out.with_name(out.stem + ".planted.csv")
    write_csv(planted_path, planted)
    typer.echo(f"{len(results)} assignments ({len(planted)} planted bad) -> {out}; planted: {planted_path}")
