"""``rlfd-study qa``: the behaviour QA report of a rendered study (a thin layer over
:mod:`rlfd_study.qa.report`)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, example, study_dir
from rlfd_study.errors import InputError

app = App(help="Behaviour QA of rendered stimuli.")


@app.command(
    "qa",
    epilog=example(
        "rlfd-study qa configs/smoke.yaml                # output.dir of the study",
        "rlfd-study qa configs/smoke.yaml --out /tmp/smoke --no-timelines",
    ),
)
def qa(
    study: Path = typer.Argument(..., help="study YAML the stimuli were rendered from"),
    out: Optional[Path] = typer.Option(
        None,
        "--out",
        metavar=OUT_DIR_METAVAR,
        help="output directory with stimuli.csv (default: output.dir of the study)",
    ),
    stimulus: Optional[list[str]] = typer.Option(
        None, "--stimulus", metavar="ID", help="only these stimulus ids (repeatable)"
    ),
    no_timelines: bool = typer.Option(False, "--no-timelines", help="skip the timeline PNGs"),
) -> None:
    """Per stimulus: attention switches/s, fixations, head speed, frames at velocity/joint
    limits per joint group, measured imitation lag and fidelity, attention shares. Writes
    qa.csv, qa.md and qa/<id>.png beside stimuli.csv (never into videos/)."""
    from rlfd_study.qa.report import stimulus_run, write_report
    from rlfd_study.study.config import load_study
    from rlfd_study.study.manifest import read_manifest

    cfg = load_study(study)
    target = study_dir(cfg, out)
    manifest = target / "stimuli.csv"
    if not manifest.is_file():
        raise InputError(
            "no stimuli.csv here: render the study first (rlfd-study render STUDY.yaml) "
            "or point --out at its output directory",
            file=manifest,
        )
    rows = [r for r in read_manifest(manifest) if r.get("role", "robot") == "robot" and r.get("mode")]
    if stimulus:
        known = {r["stimulus_id"] for r in rows}
        missing = [s for s in stimulus if s not in known]
        if missing:
            raise InputError(
                f"not robot stimuli of {manifest.name}: {', '.join(missing)}",
                file=manifest,
                field="--stimulus",
            )
        rows = [r for r in rows if r["stimulus_id"] in stimulus]
    runs = []
    for row in rows:
        run = stimulus_run(cfg, row)
        frames = run.trajectory.angles.shape[0]
        if row.get("frames") and int(row["frames"]) != frames:
            typer.echo(
                f"warning: {row['stimulus_id']}: stimuli.csv says {row['frames']} frames, the recomputed "
                f"trajectory has {frames} (was it rendered with --seconds or another config?)",
                err=True,
            )
        runs.append(run)
    csv_path, md_path = write_report(target, runs, cfg.name, timelines=not no_timelines)
    typer.echo(f"wrote {csv_path} and {md_path} ({len(runs)} stimuli)")
