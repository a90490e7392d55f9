"""``rlfd-study render-one``: one study condition to one MP4, with a progress bar.

MuJoCo and PyAV are imported inside the command, after :mod:`rlfd_study.render.gl` has
chosen the GL backend. The output path is checked before anything is rendered; Ctrl-C,
SIGTERM and SIGHUP abort the encode (its temporary file is removed) and exit 130/143/129;
nothing ever appears under ``--output`` until the video is complete.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer

from rlfd_study.cliutil import OUT_ALIAS, OUTPUT_METAVAR, App, example, output_file, parse_size
from rlfd_study.errors import InputError
from rlfd_study.interrupt import stop_signals
from rlfd_study.study.config import CameraPreset, Mode

app = App(help="Render stimuli.")


@app.command(
    "render-one",
    epilog=example(
        "rlfd-study render-one configs/smoke.yaml --skill wave --mode AI --seconds 1 --output /tmp/clip/AI.mp4"
    ),
)
def render_one(
    study: Path = typer.Argument(..., help="study YAML"),
    skill: str = typer.Option(..., "--skill", help="a skill defined in the study"),
    mode: Mode = typer.Option(..., "--mode", help="the condition's engagement cues"),
    output: Optional[Path] = typer.Option(
        None,
        "--output",
        "-o",
        metavar=OUTPUT_METAVAR,
        help="the MP4 to write (required; its folder is created; poster, "
        "contact sheet and scene go beside it)",
    ),
    out: Optional[Path] = OUT_ALIAS,
    delay: Optional[float] = typer.Option(
        None, "--delay", help="imitation delay in seconds (default: main.delay)"
    ),
    camera: Optional[CameraPreset] = typer.Option(
        None, "--camera", help="camera preset (default: render.camera)"
    ),
    size: Optional[str] = typer.Option(
        None, "--size", help="WIDTHxHEIGHT, both even (default: render.width x height)"
    ),
    seconds: Optional[float] = typer.Option(None, "--seconds", help="cut the stimulus to this length"),
    debug_overlay: bool = typer.Option(
        False, "--debug-overlay", help="draw particle clouds, attention point and gaze ray"
    ),
    seed: Optional[int] = typer.Option(None, "--seed", help="random seed (default: the study seed)"),
) -> None:
    """Render one condition (skill x mode x delay) of a study to a browser-playable MP4."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from rlfd_study.fileio import check_output_dir
    from rlfd_study.study.config import load_study

    out = output_file(output, out, example="out/clip.mp4")
    if out.is_dir():
        raise InputError("this is a directory; give the .mp4 file to write (e.g. out/clip.mp4)", file=out)
    if out.suffix.lower() != ".mp4":
        raise InputError(f"the output must be an .mp4 file, got {out}", field="--output")
    check_output_dir(out.parent)  # created as render does; a full or read-only disk is found before rendering
    wh = parse_size(size) if size is not None else None
    cfg = load_study(study)
    if delay is None:
        delay = cfg.main.delay if cfg.main is not None else 0.0

    from rlfd_study.render.pipeline import render_stimulus

    bar = Progress(
        TextColumn(f"[bold]{out.name}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("frames"),
        TimeRemainingColumn(),
        transient=False,
    )
    task = None

    def progress(done: int, total: int) -> None:
        nonlocal task
        if task is None:  # shown once frames flow, so input errors print without a bar
            bar.start()
            task = bar.add_task("render", total=total)
        bar.update(task, completed=done, total=total)

    start = time.perf_counter()
    try:
        with stop_signals():  # Ctrl-C, SIGTERM, SIGHUP: the encode is aborted, exit 130/143/129
            info = render_stimulus(
                cfg,
                skill,
                mode,
                float(delay),
                out,
                camera=camera,
                size=wh,
                seconds=seconds,
                debug_overlay=debug_overlay,
                seed=seed,
                progress=progress,
            )
    finally:
        bar.stop()
    elapsed = time.perf_counter() - start
    typer.echo(
        f"wrote {info.path}: {info.frames} frames, {info.width}x{info.height} at {info.fps:g} fps "
        f"({info.duration_s:.2f} s of video) in {elapsed:.1f} s = {info.frames / elapsed:.1f} frames per second"
    )
