"""`rlfd-study publish|collect`: a Prolific study's project and batch on the lab's Turkle, and its results back."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, StudyArg, example, study_dir
from rlfd_study.errors import InputError
from rlfd_study.study.config import Phase

app = App(help="Publish a Prolific study on the lab's Turkle and collect its results.")


def _prolific_study(study: Path):
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    if cfg.platform != "prolific":
        raise InputError(
            f"publish and collect are for platform: prolific (this study runs on {cfg.platform})",
            field="platform",
        )
    return cfg


@app.command(
    epilog=example(
        "export TURKLE_TOKEN=...        # a Turkle staff user's API token, never on the command line",
        "rlfd-study publish configs/study.yaml --phase main",
    )
)
def publish(
    study: StudyArg,
    phase: Annotated[Phase, typer.Option("--phase", help="the study phase to publish")] = "main",
    out: Annotated[
        Optional[Path],
        typer.Option(
            "--out",
            metavar=OUT_DIR_METAVAR,
            help="the study's output folder (prolific_batch_<phase>.csv; default: output.dir)",
        ),
    ] = None,
) -> None:
    """Create or update the phase's Turkle project and batch (token from $TURKLE_TOKEN); print the
    study URL for Prolific, the completion code and the places; write prolific_study_<phase>.json."""
    from rlfd_study.platforms import get_platform
    from rlfd_study.platforms.prolific import publish as pub
    from rlfd_study.platforms.prolific.turkle_api import TurkleApi, token_from_environment

    cfg = _prolific_study(study)
    platform = get_platform(cfg.platform)
    directory = study_dir(cfg, out)
    batch_file = platform.participant_file(directory, phase)
    if not batch_file.is_file():
        raise InputError(f"no {batch_file.name}: run `rlfd-study counterbalance` first", file=batch_file)
    layout_html = platform.task_files(cfg, phase)[platform.layout_file(phase)]
    api = TurkleApi(pub.turkle_url(cfg), token_from_environment())
    done = pub.publish(cfg, api, phase, layout_html, batch_file, directory)
    typer.echo(
        f"{'created' if done.batch_created else 'kept'} batch {done.batch_id} of project {done.project_id} on {api.url}"
    )
    typer.echo(f"study URL: {done.study_url}")
    typer.echo(f"completion code: {done.completion_code}")
    typer.echo(f"places: {done.places}")
    if done.minutes is None:
        typer.echo("estimated time: unknown until the videos are rendered (stimuli.csv)")
    else:
        typer.echo(f"estimated time: {done.minutes} minutes")
    typer.echo(f"Prolific study fields -> {done.fields_file} (paste them into Prolific; nothing was sent)")


@app.command(epilog=example("rlfd-study collect configs/study.yaml --phase main --out results"))
def collect(
    study: StudyArg,
    out: Annotated[
        Path, typer.Option("--out", metavar=OUT_DIR_METAVAR, help="folder for prolific_results_<phase>.csv")
    ],
    phase: Annotated[Phase, typer.Option("--phase", help="the study phase to collect")] = "main",
) -> None:
    """Download the phase's batch results from Turkle (token from $TURKLE_TOKEN) into the results
    CSV that `analyze` reads."""
    from rlfd_study.platforms.prolific import publish as pub
    from rlfd_study.platforms.prolific.turkle_api import TurkleApi, token_from_environment

    cfg = _prolific_study(study)
    api = TurkleApi(pub.turkle_url(cfg), token_from_environment())
    path, count = pub.collect(cfg, api, phase, out)
    typer.echo(f"{count} submissions -> {path}")
