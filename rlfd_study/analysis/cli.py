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


def run_analysis(results_csv: Path, study: Path, assignments_csv: Path, out: Path,
                 phase: str | None = None, manipulation_checks: bool | None = None) -> dict:
    """Results CSV -> exclusions, descriptives, ANOVA, post hoc, figures and report.md in ``out``.

    Returns a summary: ``phase, n, excluded, anova`` (the ANOVA table) and ``files``.
    """
    from rlfd_study.analysis import qc as qc_mod
    from rlfd_study.analysis import report, stats
    from rlfd_study.analysis.paper_means import paper_means
    from rlfd_study.analysis.results import load_results, read_assignments, write_csv, write_text
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    assignments = read_assignments(assignments_csv)
    results = load_results(results_csv, cfg, assignments, phase, assignments_file=str(assignments_csv))
    qc = cfg.qc if manipulation_checks is None else cfg.qc.model_copy(
        update={"manipulation_checks": manipulation_checks})
    excluded = qc_mod.exclusions(results, qc, cfg.survey)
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
    files = {
        "exclusions": write_csv(out / "exclusions.csv", excluded),
        "descriptives": write_csv(out / "descriptives.csv", desc),
        "anova": write_csv(out / "anova.csv", anova),
        "posthoc": write_csv(out / "posthoc.csv", post),
        "ratings": write_csv(out / "ratings.csv", ratings),
    }
    figures = report.write_figures(out, results, ratings, desc)
    text = report.markdown_report(results, cfg, excluded, kept, anova, desc, post, figures,
                                  paper=paper_means(), manipulation_checks=qc.manipulation_checks,
                                  ratings=ratings)
    files["report"] = write_text(out / "report.md", text)
    return {"phase": results.phase, "n": len(kept), "excluded": excluded["AssignmentId"].nunique(),
            "anova": anova, "files": files, "figures": figures}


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
) -> None:
    """QC, descriptives, repeated-measures ANOVA, Bonferroni post hoc tests, figures, report.md."""
    from rlfd_study.analysis.report import fmt_anova

    if phase is not None and phase not in ("pilot", "main"):
        raise InputError(f"expected pilot or main, got {phase!r}", field="--phase")
    summary = run_analysis(results, study, assignments, out, phase, manipulation_checks)
    typer.echo(f"{summary['phase']}: {summary['n']} responses analysed, {summary['excluded']} excluded")
    for _, row in summary["anova"].iterrows():
        typer.echo(f"  {row['measure']}: {fmt_anova(row)}")
    typer.echo(f"report: {summary['files']['report']}")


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
    from rlfd_study.study.config import load_study

    if phase not in ("pilot", "main"):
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
    results, planted = simulate_results(cfg, table, phase, means=spec, batch=batch_rows, seed=seed,
                                        bad_per_kind=bad_per_kind, source=source)
    write_csv(out, results)
    planted_path = out.with_name(out.stem + ".planted.csv")
    write_csv(planted_path, planted)
    typer.echo(f"{len(results)} assignments ({len(planted)} planted bad) -> {out}; planted: {planted_path}")
