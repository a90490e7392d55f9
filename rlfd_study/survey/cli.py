"""`rlfd-study survey`: write the HIT of each phase (layout + HTMLQuestion), optionally preview it."""

from __future__ import annotations

import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, StudyArg, example, study_dir
from rlfd_study.errors import InputError
from rlfd_study.study.config import Phase

app = App(help="MTurk survey (HIT layout and HTMLQuestion).")
#: Turkle's default TURKLE_TEMPLATE_LIMIT (KB): larger layouts are refused by a stock Turkle site
TURKLE_TEMPLATE_KB = 64


def _phases(cfg, phase: Optional[str]) -> list[str]:  # type: ignore[no-untyped-def]
    from rlfd_study.study.config import PHASES

    if phase is None:
        phases = [p for p in PHASES if getattr(cfg, p) is not None]
        if not phases:
            raise InputError("the study has neither a pilot nor a main phase", field="pilot")
        return phases
    return [phase]


def _batch_for(out: Path, study_out: Path, phase: str) -> Path | None:
    from rlfd_study.study.batch import batch_path

    for candidate in (batch_path(out, phase), batch_path(study_out, phase)):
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
    """One phase's HIT as written: its layout fragment and the batch file found for it (None: none yet)."""

    phase: str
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
    phase: Optional[Phase] = typer.Option(None, "--phase", help="default: every phase of the study"),
    preview: bool = typer.Option(False, "--preview", help="serve the layout on 127.0.0.1 to click through"),
    port: int = typer.Option(0, "--port", min=0, max=65535, help="preview port (0: any free port)"),
    row: int = typer.Option(1, "--row", min=1, help="preview: which batch row (1-based)"),
) -> None:
    """Write the MTurk HIT of each phase; with --preview, serve it locally until Ctrl-C."""
    from rlfd_study.study.config import load_study

    cfg = load_study(study)
    study_out, out = study_dir(cfg, None), study_dir(cfg, out, "survey")
    pages: dict[str, str] = {}
    files: dict[str, Path] = {}
    for ph in _phases(cfg, phase):
        hit = _write_hit(cfg, ph, out, study_out)
        if preview:  # each phase's notes right after its files, as the phases are written
            pages[f"/{ph}"], served = _preview_page(cfg, hit, study_out, row)
            files.update(served)
    if preview:
        _serve(pages, files, port)


def _write_hit(cfg, ph: str, out: Path, study_out: Path) -> _Hit:  # noqa: ANN001 - a StudyConfig
    """Write the phase's layout and HTMLQuestion (a batch already made must fit the HIT's
    variables); a layout over Turkle's default template limit is said in a note."""
    from rlfd_study.fileio import atomic_write_text
    from rlfd_study.survey import layout
    from rlfd_study.survey import preview as pv

    fragment = layout.build_layout(cfg, ph)
    question = layout.build_question_xml(cfg, ph)
    batch = _batch_for(out, study_out, ph)
    if batch is not None:
        pv.check_batch_columns(batch, layout.batch_variables(cfg, ph))
    for name, text in ((f"hit_layout_{ph}.html", fragment), (f"hit_question_{ph}.xml", question)):
        atomic_write_text(out / name, text, newline="\n")
        typer.echo(f"wrote {out / name}")
    size_kb = len(fragment.encode("utf-8")) / 1024
    if size_kb > TURKLE_TEMPLATE_KB:
        typer.echo(
            f"note ({ph}): hit_layout_{ph}.html is {size_kb:.0f} KB, above Turkle's default template limit "
            f"of {TURKLE_TEMPLATE_KB} KB (raise TURKLE_TEMPLATE_LIMIT in its settings to use it there)",
            err=True,
        )
    return _Hit(ph, fragment, batch)


def _preview_page(cfg, hit: _Hit, study_out: Path, row: int) -> tuple[str, dict[str, Path]]:  # noqa: ANN001
    """The requester-site page of one HIT with batch row ``row`` (or local videos) filled
    in, and the local files it shows; notes on what is not local go to stderr."""
    from rlfd_study.survey import layout
    from rlfd_study.survey import preview as pv

    values, served, notes = pv.preview_row(
        hit.batch, study_out, layout.session_count(cfg, hit.phase), row, phase=hit.phase
    )
    for note in notes:
        typer.echo(f"note ({hit.phase}): {note}", err=True)
    page = pv.preview_page(
        hit.fragment, values, title=cfg.survey.title, layout_name=f"hit_layout_{hit.phase}.html"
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
