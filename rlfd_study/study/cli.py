"""``rlfd-study validate | render | counterbalance | manifest merge | manifest check``.

Thin commands: parse options, call the study modules, print. Paths in the study YAML
resolve against its directory; ``--out`` defaults to the study's ``output.dir``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from rlfd_study.cliutil import (
    OUTPUT_METAVAR,
    App,
    OutAlias,
    StudyArg,
    StudyOutDir,
    example,
    output_file,
    request_from,
    study_dir,
)
from rlfd_study.errors import InputError, Problem

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig

app = App(help="Study pipeline: validate, render, counterbalance, manifests.")
manifest_app = App(
    help="stimuli.csv: merge shard manifests, check a study output directory.",
    epilog=example("rlfd-study manifest check out/smoke"),
)
app.add_typer(manifest_app, name="manifest")


@app.command(epilog=example("rlfd-study validate configs/smoke.yaml"))
def validate(study: StudyArg) -> None:
    """Check a study YAML and its clips; print every problem (file:line: field: ...), exit 2 if any."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.counterbalance import design_for_phase
    from rlfd_study.study.plan import conditions, instructor_conditions
    from rlfd_study.study.validation import assumed_lines, validate_study

    problems = validate_study(study)
    if problems:
        raise InputError(problems=problems)
    cfg = load_study(study)
    stimuli = conditions(cfg)
    inst = instructor_conditions(cfg)
    typer.echo(
        f"{study}: ok: {len(stimuli)} stimuli "
        f"(pilot {sum(p == 'pilot' for p, *_ in stimuli)}, main {sum(p == 'main' for p, *_ in stimuli)})"
        + (f" + {len(inst)} instructor-alone clips (survey.instructor_first)" if inst else "")
    )
    from rlfd_study.study.pilot_delay import pilot_pending

    pending = pilot_pending(cfg)
    if pending:
        typer.echo(f"  main: not planned yet: main.delay: {pending}")
    for line in assumed_lines(cfg):
        typer.echo(f"  note: {line}")
    for phase in ("pilot", "main"):
        sec = getattr(cfg, phase)
        if sec is not None:
            d = design_for_phase(cfg, phase)
            typer.echo(
                f"  {phase}: {sec.participants} participants = {sec.participants // d.block} x a block of "
                f"{d.block} ({d.how})"
            )
    from rlfd_study.study.skills import duration_lines  # (stimuli #12) each skill's length as rendered

    typer.echo("  skills, as rendered (after range, repeat or loop, and the cut to render.seconds):")
    for line in duration_lines(cfg):
        typer.echo("  " + line)


@app.command(
    epilog=example(
        "rlfd-study render configs/smoke.yaml --out out/smoke",
        "rlfd-study render configs/study.yaml --jobs 2 --only 'main:*:AI:*'   # output.dir of the study",
    )
)
def render(
    ctx: typer.Context,
    study: StudyArg,
    out: StudyOutDir = None,
    jobs: Annotated[
        Optional[int],
        typer.Option(
            "--jobs",
            help="worker processes (default: the usable cores, fewer when the available memory "
            "or the videos to render are fewer); on CPU the cores are shared out (LP_NUM_THREADS)",
        ),
    ] = None,
    shard: Annotated[
        Optional[str],
        typer.Option("--shard", help="I/N: render only the I-th of every N stimuli (sorted ids)"),
    ] = None,
    only: Annotated[
        Optional[str],
        typer.Option(
            "--only",
            help="comma-separated globs on id, phase, skill, mode or "
            "phase:skill:mode:delay (e.g. 'boxing', 'main:*:AI:*', 'pilot')",
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="render again even when finished")] = False,
    progress: Annotated[
        bool,
        typer.Option(
            "--progress/--no-progress",
            help="rich progress bars on a terminal; without them (or with stdout to a file) a line "
            "per video as it starts and ends: condition, frames, fps, elapsed, the study's ETA",
        ),
    ] = True,
    wait: Annotated[
        bool,
        typer.Option(
            "--wait/--no-wait", help="when another run writes to the folder: wait for it, or refuse at once"
        ),
    ] = True,
    prune: Annotated[
        bool, typer.Option("--prune", help="remove videos in videos/ that the study no longer has")
    ] = False,
) -> None:
    """Render every stimulus of the study (skipping finished ones) and write stimuli.csv.

    Ctrl-C, SIGTERM or SIGHUP stop every job within seconds, keep every finished video in
    the manifest and exit 130/143/129; the same command then renders only the rest."""
    from rlfd_study.fileio import check_output_dir
    from rlfd_study.platforms import get_platform
    from rlfd_study.study.plan import conditions
    from rlfd_study.study.run import RunRequest, parse_shard, render_study
    from rlfd_study.study.skills import rescale_notes

    cfg = _renderable_study(study)
    _main_delay_known(cfg, only, prune)
    target = check_output_dir(study_dir(cfg, out), field=None if out is None else "--out")
    for note in rescale_notes(cfg, dict.fromkeys(skill for _, skill, _, _ in conditions(cfg))):
        typer.echo(note, err=True)
    request = request_from(
        ctx, RunRequest, shard=parse_shard(shard), log=typer.echo, participants=get_platform(cfg.platform)
    )
    for line in render_study(cfg, target, request).result_lines():
        typer.echo(line)


def _main_delay_known(cfg: StudyConfig, only: str | None, prune: bool) -> None:
    """``main.delay: from_pilot`` before the pilot is analysed: ``--only`` may render the pilot
    (the main phase is not planned yet, a note says why); the whole study or ``--prune`` stop
    with what to run first."""
    from rlfd_study.study.pilot_delay import pilot_pending

    pending = pilot_pending(cfg)
    if pending is None:
        return
    if only is None or prune:
        raise InputError(pending, **cfg.where("main", "delay"))
    typer.echo(f"note: the main phase is not rendered: main.delay: {pending}", err=True)


def _renderable_study(study: Path) -> StudyConfig:
    """The study, loaded; an InputError listing every missing input or out-of-range value
    (before any output folder is touched)."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.validation import input_problems, range_problems

    cfg = load_study(study)
    problems = input_problems(cfg)
    problems = problems or range_problems(cfg)
    if problems:
        raise InputError(problems=problems)
    return cfg


def _print_reports(reports) -> bool:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    ok = True
    for rep in reports:
        console.print(f"[bold]{rep.phase}[/bold]: {rep.participants} participants")
        for name, frame in rep.tables.items():
            console.print(f"{rep.phase}: {name}", style="bold", soft_wrap=True)
            table = Table()
            table.add_column(str(frame.index.name or ""))
            for c in frame.columns:
                table.add_column(str(c), justify="right")
            for idx, values in frame.iterrows():
                table.add_row(str(idx), *(str(v) for v in values))
            console.print(table)
        for f in rep.failures:
            console.print(f"[red]FAIL[/red] {rep.phase}: {f}", soft_wrap=True)  # one line each, however long
        if rep.ok:
            console.print(f"[green]ok[/green] {rep.phase}: every balance property holds")
        ok &= rep.ok
    return ok


@app.command(
    epilog=example(
        "rlfd-study counterbalance configs/smoke.yaml --out out/smoke",
        "rlfd-study counterbalance configs/smoke.yaml --check out/smoke/assignments.csv",
    )
)
def counterbalance(
    study: StudyArg,
    out: StudyOutDir = None,
    check: Annotated[
        Optional[Path], typer.Option("--check", help="verify this assignments.csv instead of writing one")
    ] = None,
    allow_imbalance: Annotated[
        bool, typer.Option("--allow-imbalance", help="accept counts that cannot be balanced")
    ] = False,
) -> None:
    """Write assignments.csv and each phase's per-participant file of the study's platform
    (MTurk: mturk_batch_<phase>.csv; no videos needed), or --check a file."""
    if check is not None:
        _check_assignments_file(check)
        return
    from rlfd_study.fileio import check_output_dir
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    _write_design(_known_phases(cfg), check_output_dir(study_dir(cfg, out)), allow_imbalance)


def _known_phases(cfg):
    """The study without its main phase while ``main.delay: from_pilot`` waits for the pilot's
    analysis (a note says what to run, and to run counterbalance again after it)."""
    from rlfd_study.study.pilot_delay import pilot_pending

    pending = pilot_pending(cfg)
    if pending is None:
        return cfg
    typer.echo(
        f"note: the pilot phase only; run counterbalance again once the pilot is analysed: main.delay: {pending}",
        err=True,
    )
    return cfg.model_copy(update={"main": None})


def _check_assignments_file(check: Path) -> None:
    """``counterbalance --check``: print the balance tables of a written assignments.csv;
    an InputError (at the file) when a cell is not a number or a property fails."""
    from rlfd_study.csvfile import read_csv_records
    from rlfd_study.study.counterbalance import check_assignments

    df, _ = read_csv_records(check)  # as text: check_assignments says which cell is not a number
    try:
        reports = check_assignments(df)
    except InputError as exc:
        raise InputError(
            problems=[
                Problem(p.message, str(check), 1 if p.field is None else None, p.field) for p in exc.problems
            ]
        ) from None
    if not _print_reports(reports):
        raise InputError("the assignments fail the balance properties listed above", file=check)


def _write_design(cfg: StudyConfig, target: Path, allow_imbalance: bool) -> None:
    """assignments.csv and each phase's per-participant file in ``target``; with
    ``allow_imbalance`` an imbalanced design is written too, with warnings and its tables."""
    import pandas as pd

    from rlfd_study.study.assignments import COLUMNS as ASSIGNMENT_COLUMNS
    from rlfd_study.study.assignments import FILE, write_assignments
    from rlfd_study.study.blinding import study_secret
    from rlfd_study.study.counterbalance import check_assignments, study_assignments
    from rlfd_study.study.plan import plan_study, stimulus_index

    secret = study_secret(target)
    plan = plan_study(cfg, hash_inputs=False, secret=secret)
    ids = {condition: s.stimulus_id for condition, s in stimulus_index(plan).items()}
    rows, imbalance = study_assignments(cfg, ids, allow_imbalance=allow_imbalance, secret=secret)
    for p in imbalance:
        typer.echo(f"warning (--allow-imbalance): {p}", err=True)
    path = write_assignments(target / FILE, rows)
    typer.echo(f"wrote {path} ({len(rows)} rows)")
    _write_batches(cfg, target, rows, plan)
    if imbalance and not _print_reports(check_assignments(pd.DataFrame(rows, columns=ASSIGNMENT_COLUMNS))):
        typer.echo(
            "the design is imbalanced (accepted with --allow-imbalance): see the tables above", err=True
        )


def _write_batches(cfg: StudyConfig, target: Path, rows: list[dict], plan) -> None:
    """The platform's per-participant file of each phase the study has (MTurk:
    ``mturk_batch_<phase>.csv``; survey: + posters, instructor clips)."""
    from rlfd_study.platforms import get_platform
    from rlfd_study.study.plan import instructor_ids

    platform = get_platform(cfg.platform)
    instructors = instructor_ids(plan) if cfg.survey.instructor_first else None
    for phase in ("pilot", "main"):
        if getattr(cfg, phase) is None:
            continue
        header, batch = platform.participant_rows(rows, cfg.output.stimuli_base_url, phase, instructors)
        bpath = platform.write_participants(platform.participant_file(target, phase), header, batch)
        typer.echo(
            f"wrote {bpath} ({len(batch)} HITs x {sum(c.startswith('video_url_') for c in header)} sessions)"
        )


@manifest_app.command(
    "merge",
    epilog=example(
        "rlfd-study manifest merge out/study/stimuli.shard-*-of-8.csv --output out/study/stimuli.csv"
    ),
)
def manifest_merge(
    manifests: Annotated[
        list[Path], typer.Argument(metavar="MANIFEST", help="shard manifests (stimuli.shard-I-of-N.csv)")
    ],
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output",
            "-o",
            metavar=OUTPUT_METAVAR,
            help="merged manifest to write (required), e.g. out/study/stimuli.csv",
        ),
    ] = None,
    out: OutAlias = None,
) -> None:
    """Merge shard manifests into one stimuli.csv (file paths rebased onto its directory)."""
    from rlfd_study.study.manifest import merge_manifests

    out = output_file(output, out, example="out/study/stimuli.csv")
    rows = merge_manifests(manifests, out)
    typer.echo(f"wrote {out} ({len(rows)} stimuli from {len(manifests)} manifests)")


@manifest_app.command("check", epilog=example("rlfd-study manifest check out/smoke"))
def manifest_check(
    directory: Annotated[Path, typer.Argument(metavar="DIR", help="a study output directory")],
) -> None:
    """Every video of stimuli.csv exists, matches its sha256 and decodes as H.264 with its
    frame count; every URL of the per-participant files (MTurk's batch files) names a listed video."""
    from rlfd_study.platforms import PLATFORMS
    from rlfd_study.study.manifest import check_outputs

    done, problems = check_outputs(directory, list(PLATFORMS.values()))
    for line in done:
        typer.echo(line)
    if problems:
        raise InputError(problems=problems)
    typer.echo(f"{directory}: ok")


@app.command(
    "upload-list",
    epilog=example(
        "rlfd-study upload-list out/study                       # print the files",
        "rlfd-study upload-list out/study --copy /tmp/to-host    # or copy them",
    ),
)
def upload_list(
    directory: Annotated[
        Path, typer.Argument(metavar="DIR", help="a study output directory (with stimuli.csv)")
    ],
    copy_to: Annotated[
        Optional[Path], typer.Option("--copy", help="copy exactly these files into this folder")
    ] = None,
) -> None:
    """Print (or --copy) exactly the files to host at stimuli_base_url: each video of
    stimuli.csv and its poster. Nothing else of the output folder may be uploaded: the
    manifest, assignments, contact sheets, scene files and blinding.secret reveal the conditions."""
    import shutil

    from rlfd_study.fileio import atomic_path, check_output_dir
    from rlfd_study.study.upload import upload_files

    files = upload_files(directory)
    if copy_to is None:
        for f in files:
            typer.echo(str(f))
        return
    dest = check_output_dir(copy_to)
    for f in files:
        with atomic_path(dest / f.name) as tmp:  # a full disk: an error, no half-copied video
            shutil.copyfile(f, tmp)
    typer.echo(f"copied {len(files)} files ({len(files) // 2} videos and their posters) to {dest}")
