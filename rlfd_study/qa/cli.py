"""``rlfd-study qa``: the behaviour QA report of a rendered study (a thin layer over
:mod:`rlfd_study.qa.report`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, example, study_dir
from rlfd_study.errors import InputError

if TYPE_CHECKING:
    from rlfd_study.qa.metrics import StimulusRun
    from rlfd_study.study.config import StudyConfig

app = App(help="Behaviour QA of rendered stimuli.")


@app.command(
    "qa",
    epilog=example(
        "rlfd-study qa configs/smoke.yaml                # output.dir of the study",
        "rlfd-study qa configs/smoke.yaml --out /tmp/smoke --no-timelines",
    ),
)
def qa(
    study: Annotated[Path, typer.Argument(metavar="STUDY", help="study YAML the stimuli were rendered from")],
    out: Annotated[
        Optional[Path],
        typer.Option(
            "--out",
            metavar=OUT_DIR_METAVAR,
            help="output directory with stimuli.csv (default: output.dir of the study)",
        ),
    ] = None,
    stimulus: Annotated[
        Optional[list[str]],
        typer.Option("--stimulus", metavar="ID", help="only these stimulus ids (repeatable)"),
    ] = None,
    no_timelines: Annotated[bool, typer.Option("--no-timelines", help="skip the timeline PNGs")] = False,
) -> None:
    """Per stimulus: attention switches/s, fixations, head speed, frames at velocity/joint
    limits per joint group, measured imitation lag and fidelity, attention shares. Writes
    qa.csv, qa.md and qa/<id>.png beside stimuli.csv (never into videos/)."""
    from rlfd_study.qa.report import write_report
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import rescale_notes

    cfg = load_study(study)
    target = study_dir(cfg, out)
    runs = [_checked_run(cfg, row) for row in _robot_rows(target / "stimuli.csv", stimulus)]
    for note in rescale_notes(cfg, dict.fromkeys(run.row["skill"] for run in runs)):
        typer.echo(note, err=True)
    csv_path, md_path = write_report(target, runs, cfg.name, timelines=not no_timelines)
    typer.echo(f"wrote {csv_path} and {md_path} ({len(runs)} stimuli)")


def _robot_rows(manifest: Path, stimulus: list[str] | None) -> list[dict]:
    """The manifest's robot videos (``--stimulus``: only those ids, each of which must be one)."""
    from rlfd_study.study.manifest import read_manifest

    if not manifest.is_file():
        raise InputError(
            "no stimuli.csv here: render the study first (rlfd-study render STUDY.yaml) "
            "or point --out at its output directory",
            file=manifest,
        )
    rows = [r for r in read_manifest(manifest) if r.get("role", "robot") == "robot" and r.get("mode")]
    if not stimulus:
        return rows
    known = {r["stimulus_id"] for r in rows}
    missing = [s for s in stimulus if s not in known]
    if missing:
        raise InputError(
            f"not robot stimuli of {manifest.name}: {', '.join(missing)}", file=manifest, field="--stimulus"
        )
    return [r for r in rows if r["stimulus_id"] in stimulus]


def _checked_run(cfg: StudyConfig, row: dict) -> StimulusRun:
    """The stimulus recomputed from the study; a warning when its frame count is not the
    manifest's (rendered with --seconds or from another config)."""
    from rlfd_study.qa.report import stimulus_run

    run = stimulus_run(cfg, row)
    frames = run.trajectory.angles.shape[0]
    if row.get("frames") and int(row["frames"]) != frames:
        typer.echo(
            f"warning: {row['stimulus_id']}: stimuli.csv says {row['frames']} frames, the recomputed "
            f"trajectory has {frames} (was it rendered with --seconds or another config?)",
            err=True,
        )
    return run
