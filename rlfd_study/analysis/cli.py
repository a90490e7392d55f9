"""``rlfd-study analyze``, ``simulate-responses`` and ``qualify-workers``: thin commands
(options in, summary out) over :mod:`rlfd_study.analysis.pipeline`.

Heavy imports (pandas, scipy, matplotlib) happen inside the functions.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from rlfd_study import cliutil
from rlfd_study.cliutil import App, example
from rlfd_study.study.config import Phase

if TYPE_CHECKING:
    from rlfd_study.analysis.pipeline import AnalysisSummary
    from rlfd_study.study.config import StudyConfig

app = App(help="Analysis of MTurk results (QC, repeated-measures ANOVA, report).")


ANALYZE_USAGE = "rlfd-study analyze STUDY RESULTS, or analyze RESULTS --study STUDY"
SIMULATE_USAGE = "rlfd-study simulate-responses STUDY, or simulate-responses --study STUDY"


def _study_file(cfg: StudyConfig, path: Optional[Path], name: str) -> Path:
    """``path``, else the file ``name`` in the study's output.dir (where counterbalance wrote it)."""
    return Path(path) if path is not None else cliutil.study_dir(cfg, None) / name


@app.command(
    epilog=example(
        "rlfd-study analyze configs/study.yaml Batch_results.csv   # --assignments, --out: output.dir",
        "rlfd-study analyze configs/study.yaml main.csv --exclude-workers pilot.csv --out /tmp/main",
        "rlfd-study analyze Batch_results.csv --study configs/study.yaml   # the older spelling",
    )
)
def analyze(
    paths: Annotated[
        list[Path],
        typer.Argument(
            metavar="[STUDY] RESULTS",
            help="the study YAML, then the batch results CSV as downloaded (or RESULTS alone with --study)",
        ),
    ],
    study: cliutil.StudyOption = None,
    assignments: cliutil.AssignmentsOption = None,
    phase: Annotated[Optional[Phase], typer.Option("--phase", help="the phase (default: inferred)")] = None,
    out: Annotated[
        Optional[Path],
        typer.Option(
            "--out",
            metavar=cliutil.OUT_DIR_METAVAR,
            help="output directory (default: <output.dir of the study>/analysis)",
        ),
    ] = None,
    manipulation_checks: Annotated[
        Optional[bool],
        typer.Option(
            "--manipulation-checks/--no-manipulation-checks",
            help="exclude responses failing a manipulation check (default: qc.manipulation_checks)",
        ),
    ] = None,
    exclude_workers: Annotated[
        Optional[list[Path]],
        typer.Option(
            "--exclude-workers",
            metavar="FILE",
            help="exclude workers listed in FILE: an earlier batch's results CSV (e.g. the "
            "pilot's) or a text file with one WorkerId (MTurk) or Prolific id (platform: prolific) per line; may repeat",
        ),
    ] = None,
    stimuli: Annotated[
        Optional[Path],
        typer.Option("--stimuli", help="the render's stimuli.csv (default: beside the assignments)"),
    ] = None,
) -> None:
    """QC, descriptives, repeated-measures ANOVA, Bonferroni post hoc tests, hypotheses, figures, report.md."""
    from rlfd_study.analysis.pipeline import AnalysisRequest, run_analysis
    from rlfd_study.study.config import load_study

    study, results = cliutil.study_and_file(paths, study, ANALYZE_USAGE)
    cfg = load_study(study)
    request = AnalysisRequest(
        results,
        study,
        _study_file(cfg, assignments, "assignments.csv"),
        cliutil.study_dir(cfg, out, "analysis"),
        phase,
        manipulation_checks,
        exclude_workers=list(exclude_workers or []),
        stimuli_csv=stimuli,
    )
    _print_analysis(run_analysis(request))


def _print_analysis(summary: AnalysisSummary) -> None:
    """What analyze did: notes to stderr, then the counts, each measure's decision, the
    hypotheses' verdicts and where the report is."""
    from rlfd_study.analysis.apa import fmt_decision

    for note in summary.notes:
        typer.echo(f"note: {note}", err=True)
    typer.echo(f"{summary.phase}: {summary.n} responses analysed, {summary.excluded} excluded")
    for _, row in summary.anova.iterrows():
        typer.echo(f"  {row['measure']}: {fmt_decision(row)}")
    if summary.hypotheses is not None:
        h = summary.hypotheses
        tested = [f"{r.hypothesis} {r.verdict}" for r in h.itertuples() if r.verdict != "not tested"]
        untested = [str(r.hypothesis) for r in h.itertuples() if r.verdict == "not tested"]
        if untested:
            tested.append(f"{len(untested)} not testable in this design ({', '.join(untested)})")
        typer.echo("  hypotheses: " + ", ".join(tested))
    typer.echo(f"report: {summary.files['report']}")


@app.command(
    "qualify-workers",
    epilog=example(
        "rlfd-study qualify-workers pilot_results.csv --qualification 'rlfd pilot participant' "
        "--output pilot_workers.csv"
    ),
)
def qualify_workers(
    lists: Annotated[
        list[Path],
        typer.Argument(
            metavar="LIST",
            help="results CSVs of earlier batches (e.g. the pilot's) or text files with one WorkerId per line",
        ),
    ],
    qualification: Annotated[
        Optional[str],
        typer.Option(
            "--qualification",
            help="the qualification type's name on the requester site, e.g. 'rlfd pilot participant' "
            "(MTurk; a Prolific block list has none)",
        ),
    ] = None,
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output",
            "-o",
            metavar=cliutil.OUTPUT_METAVAR,
            help="worker CSV to upload (required; Manage > Workers > Upload CSV)",
        ),
    ] = None,
    out: cliutil.OutAlias = None,
    score: Annotated[
        int, typer.Option("--score", min=0, max=100, help="the qualification score to assign")
    ] = 1,
    platform: Annotated[
        str, typer.Option("--platform", help="the recruiting platform the files are from")
    ] = "mturk",
) -> None:
    """The requester site's worker-upload CSV that assigns a qualification to every listed worker,
    so the next HIT can require that the qualification "has not been granted"."""
    from rlfd_study.analysis.pipeline import write_qualification
    from rlfd_study.errors import InputError
    from rlfd_study.platforms import PLATFORMS, get_platform

    if platform not in PLATFORMS:
        raise InputError(
            f"unknown platform {platform!r}; expected one of {', '.join(sorted(PLATFORMS))}",
            field="--platform",
        )
    if platform == "prolific":
        out = cliutil.output_file(output, out, example="blocklist.txt")
        workers = write_qualification(lists, qualification or "", out, score, get_platform(platform))
        typer.echo(
            f"{len(workers)} Prolific ids -> {out} (a block list, one id a line: "
            "Prolific > Audience > Custom blocklist)"
        )
        return
    if qualification is None:
        raise InputError(
            "missing --qualification: the qualification type's name on MTurk", field="--qualification"
        )
    out = cliutil.output_file(output, out, example="pilot_workers.csv")
    workers = write_qualification(lists, qualification, out, score, get_platform(platform))
    typer.echo(f"{len(workers)} workers -> {out} (column UPDATE-{qualification} = {score})")


@app.command(
    "simulate-responses",
    epilog=example(
        "rlfd-study simulate-responses configs/smoke.yaml   # after counterbalance; into output.dir",
        "rlfd-study simulate-responses configs/smoke.yaml --phase pilot --output /tmp/sim/pilot.csv",
    ),
)
def simulate_responses(
    study_arg: cliutil.OptionalStudyArg = None,
    study: cliutil.StudyOption = None,
    assignments: cliutil.AssignmentsOption = None,
    phase: Annotated[Phase, typer.Option("--phase", help="the phase to simulate")] = "main",
    means: Annotated[
        Optional[Path], typer.Option("--means", help="YAML of means/SDs (default: the paper's)")
    ] = None,
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output",
            "-o",
            metavar=cliutil.OUTPUT_METAVAR,
            help="results CSV to write, planted rows listed in "
            "<stem>.planted.csv (default: simulated_results_<phase>.csv in "
            "output.dir of the study)",
        ),
    ] = None,
    out: cliutil.OutAlias = None,
    batch: Annotated[
        Optional[Path],
        typer.Option(
            "--batch",
            help="batch input CSV for the Input.* columns (default: mturk_batch_<phase>.csv "
            "beside the assignments if present, else rebuilt)",
        ),
    ] = None,
    seed: Annotated[Optional[int], typer.Option("--seed", help="default: the study seed")] = None,
    bad_per_kind: Annotated[
        int, typer.Option("--bad-per-kind", min=0, help="planted bad responses of each kind")
    ] = 2,
) -> None:
    """Synthetic MTurk batch results (download format) from means and SDs, with planted bad rows."""
    from rlfd_study.analysis.pipeline import SimulationRequest, simulate_to_files, simulation_inputs
    from rlfd_study.study.config import load_study

    study = cliutil.named_study(study_arg, study, SIMULATE_USAGE)
    cfg = load_study(study)
    assignments = _study_file(cfg, assignments, "assignments.csv")
    out = cliutil.output_file(output, out, default=_study_file(cfg, None, f"simulated_results_{phase}.csv"))

    inputs = simulation_inputs(
        SimulationRequest(study, assignments, out, phase, means, batch, seed, bad_per_kind)
    )
    for note in inputs.notes:
        typer.echo(f"note: {note}", err=True)
    s = simulate_to_files(inputs)
    typer.echo(
        f"{s.assignments} assignments ({s.planted_count} planted bad) -> {s.results}; planted: {s.planted}"
    )
