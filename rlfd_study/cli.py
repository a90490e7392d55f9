"""The ``rlfd-study`` command: composes the sub-apps of each layer, nothing more.

Each layer owns its commands in its own ``cli.py`` and imports heavy modules (MuJoCo,
PyAV, pandas) inside the command bodies, so ``rlfd-study --help`` stays fast and the GL
backend is chosen before MuJoCo is imported. The layers are added with
``app.add_typer``: without a name their commands merge into the top level (``render``,
``trace``, ...), with a name they form a group (``mocap info``). A layer that fails to
import is an ImportError, never a command that silently disappears. Bad input raises
:class:`rlfd_study.errors.InputError`; :func:`main` prints it and exits with code 2.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from rlfd_study.analysis.cli import app as analysis_app
from rlfd_study.cliutil import App, example
from rlfd_study.engagement.cli import app as engagement_app
from rlfd_study.errors import InputError
from rlfd_study.mocap.cli import app as mocap_app
from rlfd_study.platforms.cli import app as platforms_app
from rlfd_study.qa.cli import app as qa_app
from rlfd_study.render.cli import app as render_app
from rlfd_study.study.cli import app as study_app
from rlfd_study.study.config_cli import app as config_app
from rlfd_study.study.slurm_cli import app as slurm_app
from rlfd_study.survey.cli import app as survey_app

app = App(
    name="rlfd-study",
    help="Stimuli, counterbalanced designs, MTurk surveys and analysis for studies of "
    "robot learning-engagement cues (Instant attention, Approximate imitation).",
    epilog=example(
        "rlfd-study init my-study      # the paper's study to start from: my-study/configs/study.yaml",
        "rlfd-study validate configs/smoke.yaml",
        "rlfd-study render configs/smoke.yaml --out out/smoke",
        "rlfd-study render -h          # every command: its options and an example",
    ),
)


def _print_version(value: bool) -> None:
    if value:
        from rlfd_study import __version__

        typer.echo(f"rlfd-study {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_print_version, is_eager=True, help="Print the package version and exit."
        ),
    ] = False,
) -> None:
    """rlfd-study: stimuli, designs, surveys and analysis for robot engagement-cue studies."""


@app.command(epilog="\b\nExample:\n  rlfd-study version")
def version() -> None:
    """Print the package version (it is part of every stimulus's input hash)."""
    from rlfd_study import __version__

    typer.echo(__version__)


for _layer in (
    config_app,
    engagement_app,
    render_app,
    study_app,
    slurm_app,
    survey_app,
    analysis_app,
    qa_app,
    platforms_app,
):
    app.add_typer(_layer)  # no name: the layer's commands join the top level
app.add_typer(mocap_app, name="mocap")


def main() -> None:
    """Entry point: run the app, turning :class:`InputError` into a message and exit 2."""
    try:
        app()
    except InputError as exc:
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":  # pragma: no cover
    main()
