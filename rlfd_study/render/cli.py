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
    from rlfd_study.study.config import load_study

    out = _mp4_output(output, out)
    wh = parse_size(size) if size is not None else None
    cfg = load_study(study)
    if delay is None:
        delay = cfg.main.delay if cfg.main is not None else 0.0

    from rlfd_study.render.pipeline import render_stimulus

    bar = _FrameBar(out.name)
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
                progress=bar.progress,
            )
    finally:
        bar.stop()
    elapsed = time.perf_counter() - start
    typer.echo(
        f"wrote {info.path}: {info.frames} frames, {info.width}x{info.height} at {info.fps:g} fps "
        f"({info.duration_s:.2f} s of video) in {elapsed:.1f} s = {info.frames / elapsed:.1f} frames per second"
    )


def _mp4_output(output: Optional[Path], out: Optional[Path]) -> Path:
    """The ``--output`` MP4, checked before anything is rendered; its folder is created as
    ``render`` does, so a full or read-only disk is found first."""
    from rlfd_study.fileio import check_output_dir

    path = output_file(output, out, example="out/clip.mp4")
    if path.is_dir():
        raise InputError("this is a directory; give the .mp4 file to write (e.g. out/clip.mp4)", file=path)
    if path.suffix.lower() != ".mp4":
        raise InputError(f"the output must be an .mp4 file, got {path}", field="--output")
    check_output_dir(path.parent)
    return path


class _FrameBar:
    """A frames progress bar shown once frames flow, so input errors print without a bar."""

    def __init__(self, name: str) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.bar = Progress(
            TextColumn(f"[bold]{name}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("frames"),
            TimeRemainingColumn(),
            transient=False,
        )
        self.task = None

    def progress(self, done: int, total: int) -> None:
        if self.task is None:
            self.bar.start()
            self.task = self.bar.add_task("render", total=total)
        self.bar.update(self.task, completed=done, total=total)

    def stop(self) -> None:
        self.bar.stop()
