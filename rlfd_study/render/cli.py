"""``rlfd-study render-one``: one study condition to one MP4, with a progress bar.

MuJoCo and PyAV are imported inside the command, after :mod:`rlfd_study.render.gl` has
chosen the GL backend. The output path is checked before anything is rendered; Ctrl-C,
SIGTERM and SIGHUP abort the encode (its temporary file is removed) and exit 130/143/129;
nothing ever appears under ``--output`` until the video is complete.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from rlfd_study.choices import CameraPreset, Mode
from rlfd_study.cliutil import (
    OUTPUT_METAVAR,
    App,
    OutAlias,
    StudyArg,
    example,
    output_file,
    parse_size,
)
from rlfd_study.errors import InputError
from rlfd_study.interrupt import stop_signals

if TYPE_CHECKING:
    from rlfd_study.study.stimulus import StimulusOverrides

app = App(help="Render stimuli.")

Mp4Output = Annotated[
    Optional[Path],
    typer.Option(
        "--output",
        "-o",
        metavar=OUTPUT_METAVAR,
        help="the MP4 to write (required; its folder is created; poster, "
        "contact sheet and scene go beside it)",
    ),
]
#: one skill of the study (required)
SkillOpt = Annotated[str, typer.Option("--skill", help="a skill defined in the study")]
#: the engagement cues of one condition (required)
ModeOpt = Annotated[Mode, typer.Option("--mode", help="the condition's engagement cues")]
#: the random seed, where the study's seed is the default
SeedOpt = Annotated[Optional[int], typer.Option("--seed", help="random seed (default: the study seed)")]
DelayOpt = Annotated[
    Optional[float], typer.Option("--delay", help="imitation delay in seconds (default: main.delay)")
]
CameraOpt = Annotated[
    Optional[CameraPreset], typer.Option("--camera", help="camera preset (default: render.camera)")
]
SizeOpt = Annotated[
    Optional[str], typer.Option("--size", help="WIDTHxHEIGHT, both even (default: render.width x height)")
]
SecondsOpt = Annotated[Optional[float], typer.Option("--seconds", help="cut the stimulus to this length")]
DebugOverlayOpt = Annotated[
    bool, typer.Option("--debug-overlay", help="draw particle clouds, attention point and gaze ray")
]


@app.command(
    "render-one",
    epilog=example(
        "rlfd-study render-one configs/smoke.yaml --skill wave --mode AI --seconds 1 --output /tmp/clip/AI.mp4"
    ),
)
def render_one(
    study: StudyArg,
    skill: SkillOpt,
    mode: ModeOpt,
    output: Mp4Output = None,
    out: OutAlias = None,
    delay: DelayOpt = None,
    camera: CameraOpt = None,
    size: SizeOpt = None,
    seconds: SecondsOpt = None,
    debug_overlay: DebugOverlayOpt = False,
    seed: SeedOpt = None,
) -> None:
    """Render one condition (skill x mode x delay) of a study to a browser-playable MP4."""
    from rlfd_study.study.stimulus import StimulusOverrides

    path = _mp4_output(output, out)
    overrides = StimulusOverrides(
        camera=camera,
        size=parse_size(size) if size is not None else None,
        seconds=seconds,
        debug_overlay=debug_overlay,
    )
    _render_with_bar(_Request(study, skill, mode, delay, seed, path, overrides))


@dataclass(frozen=True)
class _Request:
    """One condition of a study, where its MP4 goes and what the options change (``delay``
    None: the study's main.delay, else no delay; ``seed`` None: the study seed)."""

    study: Path
    skill: str
    mode: str
    delay: float | None
    seed: int | None
    out: Path
    overrides: StimulusOverrides


def _render_with_bar(job: _Request) -> None:
    """Render ``job`` with a frames progress bar, then say what was written and how fast."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.stimulus import NO_DELAY_S, render_stimulus, stimulus_request

    cfg = load_study(job.study)
    request = stimulus_request(
        cfg, job.skill, job.mode, delay_s=job.delay, seed=job.seed, delay_without_main=NO_DELAY_S
    )
    bar = _FrameBar(job.out.name)
    start = time.perf_counter()
    try:
        with stop_signals():  # Ctrl-C, SIGTERM, SIGHUP: the encode is aborted, exit 130/143/129
            info = render_stimulus(cfg, request, job.out, overrides=job.overrides, progress=bar.progress)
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
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TaskID,
            TextColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress(
            TextColumn(f"[bold]{name}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("frames"),
            TimeRemainingColumn(),
            transient=False,
        )
        self.task: TaskID | None = None

    def progress(self, done: int, total: int) -> None:
        if self.task is None:
            self.bar.start()
            self.task = self.bar.add_task("render", total=total)
        self.bar.update(self.task, completed=done, total=total)

    def stop(self) -> None:
        self.bar.stop()
