"""`rlfd-study survey`: write the task files of each phase through the study's platform
(MTurk: HIT layout + HTMLQuestion), optionally preview it."""

from __future__ import annotations

import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, StudyArg, example, study_dir
from rlfd_study.errors import InputError
from rlfd_study.platforms import Platform, get_platform
from rlfd_study.study.config import Phase

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig

app = App(help="MTurk survey (HIT layout and HTMLQuestion).")


def _phases(cfg: StudyConfig, phase: Optional[str]) -> list[str]:  # type: ignore[no-untyped-def]
    from rlfd_study.study.config import PHASES

    if phase is None:
        phases = [p for p in PHASES if getattr(cfg, p) is not None]
        if not phases:
            raise InputError("the study has neither a pilot nor a main phase", field="pilot")
        return phases
    return [phase]


def _batch_for(platform: Platform, out: Path, study_out: Path, phase: str) -> Path | None:
    """The phase's per-participant file beside the task files, else in the study's output folder."""
    for candidate in (platform.participant_file(out, phase), platform.participant_file(study_out, phase)):
        if candidate.exists():
            return candidate
    return None


#: ``--out DIR`` of the survey: where the HIT files go
_SurveyOut = Annotated[
    Optional[Path],
    typer.Option(
        "--out",
        metavar=OUT_DIR_METAVAR,
        help="directory for hit_layout_<phase>.html and "
        "hit_question_<phase>.xml (default: <output.dir of the "
        "study>/survey)",
    ),
]


@dataclass(frozen=True)
class _Hit:
    """One phase's HIT as written: its layout fragment (task file ``layout_name``) and the
    batch file found for it (None: none yet)."""

    phase: str
    layout_name: str
    fragment: str
    batch: Path | None


@app.command(
    epilog=example(
        "rlfd-study survey configs/smoke.yaml                     # into <output.dir>/survey",
        "rlfd-study survey configs/smoke.yaml --phase main --preview   # click through it locally",
    )
)
def survey(
    study: StudyArg,
    out: _SurveyOut = None,
    phase: Annotated[
        Optional[Phase], typer.Option("--phase", help="default: every phase of the study")
    ] = None,
    preview: Annotated[
        bool, typer.Option("--preview", help="serve the layout on 127.0.0.1 to click through")
    ] = False,
    port: Annotated[
        int, typer.Option("--port", min=0, max=65535, help="preview port (0: any free port)")
    ] = 0,
    row: Annotated[int, typer.Option("--row", min=1, help="preview: which batch row (1-based)")] = 1,
) -> None:
    """Write the MTurk HIT of each phase; with --preview, serve it locally until Ctrl-C."""
    from rlfd_study.fileio import check_output_dir
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    platform = get_platform(cfg.platform)
    study_out, out = study_dir(cfg, None), study_dir(cfg, out, "survey")
    pages: dict[str, str] = {}
    files: dict[str, Path] = {}
    phases = _phases(cfg, phase)
    built = {ph: platform.task_files(cfg, ph) for ph in phases}  # every phase's refusals before any file
    check_output_dir(out, field="--out")
    for ph in phases:
        hit = _write_hit(cfg, platform, ph, built[ph], out, study_out)
        if preview:  # each phase's notes right after its files, as the phases are written
            pages[f"/{ph}"], served = _preview_page(cfg, platform, hit, study_out, row)
            files.update(served)
    if preview:
        _serve(pages, files, port)


def _write_hit(
    cfg: StudyConfig, platform: Platform, ph: str, task_files: dict[str, str], out: Path, study_out: Path
) -> _Hit:
    """Write the phase's task files (a per-participant file already made must fit the task's
    variables); the platform's notes on them (e.g. a size limit) go to stderr."""
    from rlfd_study.fileio import atomic_write_text
    from rlfd_study.survey import preview as pv

    batch = _batch_for(platform, out, study_out, ph)
    if batch is not None:
        pv.check_batch_columns(platform, batch, platform.participant_variables(cfg, ph))
    for name, text in task_files.items():
        atomic_write_text(out / name, text, newline="\n")
        typer.echo(f"wrote {out / name}")
    for note in platform.task_notes(task_files, ph):
        typer.echo(f"note ({ph}): {note}", err=True)
    layout_name = platform.layout_file(ph)
    return _Hit(ph, layout_name, task_files[layout_name], batch)


def _preview_page(
    cfg: StudyConfig, platform: Platform, hit: _Hit, study_out: Path, row: int
) -> tuple[str, dict[str, Path]]:
    """The requester-site page of one HIT with batch row ``row`` (or local videos) filled
    in, and the local files it shows; notes on what is not local go to stderr."""
    from rlfd_study.survey import layout
    from rlfd_study.survey import preview as pv

    values, served, notes = pv.preview_row(
        platform, hit.batch, study_out, layout.session_count(cfg, hit.phase), row, phase=hit.phase
    )
    for note in notes:
        typer.echo(f"note ({hit.phase}): {note}", err=True)
    page = pv.preview_page(
        hit.fragment,
        values,
        title=cfg.survey.title,
        layout_name=hit.layout_name,
        fill=platform.fill_variables,
    )
    return page, served


def _serve(pages: dict[str, str], files: dict[str, Path], port: int) -> None:
    """Serve the preview pages until Ctrl-C (or SIGTERM)."""
    from rlfd_study.survey import preview as pv

    server = pv.start_preview(pages, files, port=port)

    def _stop(signum, frame):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _stop)
    try:
        for path in pages:
            typer.echo(f"preview: {server.url}{path}")
        typer.echo("press Ctrl-C to stop")
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        typer.echo("stopped")
    finally:
        server.stop()
