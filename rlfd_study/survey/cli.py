"""`rlfd-study survey`: write the HIT of each phase (layout + HTMLQuestion), optionally preview it."""

from __future__ import annotations

import signal
import time
from pathlib import Path
from typing import Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, example, study_dir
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


@app.command(
    epilog=example(
        "rlfd-study survey configs/smoke.yaml                     # into <output.dir>/survey",
        "rlfd-study survey configs/smoke.yaml --phase main --preview   # click through it locally",
    )
)
def survey(
    study: Path = typer.Argument(..., help="study YAML"),
    out: Optional[Path] = typer.Option(
        None,
        "--out",
        metavar=OUT_DIR_METAVAR,
        help="directory for hit_layout_<phase>.html and "
        "hit_question_<phase>.xml (default: <output.dir of the "
        "study>/survey)",
    ),
    phase: Optional[Phase] = typer.Option(None, "--phase", help="default: every phase of the study"),
    preview: bool = typer.Option(False, "--preview", help="serve the layout on 127.0.0.1 to click through"),
    port: int = typer.Option(0, "--port", min=0, max=65535, help="preview port (0: any free port)"),
    row: int = typer.Option(1, "--row", min=1, help="preview: which batch row (1-based)"),
) -> None:
    """Write the MTurk HIT of each phase; with --preview, serve it locally until Ctrl-C."""
    from rlfd_study.fileio import atomic_write_text
    from rlfd_study.study.config import load_study
    from rlfd_study.survey import layout
    from rlfd_study.survey import preview as pv

    cfg = load_study(study)
    study_out = study_dir(cfg, None)
    out = study_dir(cfg, out, "survey")
    pages: dict[str, str] = {}
    files: dict[str, Path] = {}
    for ph in _phases(cfg, phase):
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
        if preview:
            values, served, notes = pv.preview_row(
                batch, study_out, layout.session_count(cfg, ph), row, phase=ph
            )
            for note in notes:
                typer.echo(f"note ({ph}): {note}", err=True)
            pages[f"/{ph}"] = pv.preview_page(
                fragment, values, title=cfg.survey.title, layout_name=f"hit_layout_{ph}.html"
            )
            files.update(served)
    if not preview:
        return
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
