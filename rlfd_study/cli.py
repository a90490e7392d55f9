"""The ``rlfd-study`` command: composes the sub-apps of each layer, nothing more.

Each layer owns its commands in its own ``cli.py`` and imports heavy modules (MuJoCo,
PyAV, pandas) inside the command bodies, so ``rlfd-study --help`` stays fast and the GL
backend is chosen before MuJoCo is imported. Bad input raises
:class:`rlfd_study.errors.InputError`; :func:`main` prints it and exits with code 2.
"""
from __future__ import annotations

import importlib
import sys

import typer

from rlfd_study.errors import InputError

from rlfd_study.cliutil import App

app = App(
    name="rlfd-study",
    help="Stimuli, counterbalanced designs, MTurk surveys and analysis for studies of "
    "robot learning-engagement cues (Instant attention, Approximate imitation).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

# (module, attribute, sub-command group name or None to merge its commands at top level)
_PARTS = [
    ("rlfd_study.mocap.cli", "app", "mocap"),
    ("rlfd_study.engagement.cli", "app", None),
    ("rlfd_study.render.cli", "app", None),
    ("rlfd_study.study.cli", "app", None),
    ("rlfd_study.study.slurm_cli", "app", None),
    ("rlfd_study.survey.cli", "app", None),
    ("rlfd_study.analysis.cli", "app", None),
    ("rlfd_study.qa.cli", "app", None),
]


def _compose() -> None:
    for module_name, attr, group in _PARTS:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:  # a layer not built yet
            if exc.name == module_name:
                continue
            raise
        sub = getattr(module, attr)
        if group:
            app.add_typer(sub, name=group)
        else:
            for command in sub.registered_commands:
                app.registered_commands.append(command)
            for group_info in sub.registered_groups:
                app.registered_groups.append(group_info)


@app.callback()
def _root() -> None:
    """rlfd-study: stimuli, designs, surveys and analysis for robot engagement-cue studies."""


@app.command()
def version() -> None:
    """Print the package version (it is part of every stimulus's input hash)."""
    from rlfd_study import __version__

    typer.echo(__version__)


_compose()


def main() -> None:
    """Entry point: run the app, turning :class:`InputError` into a message and exit 2."""
    try:
        app()
    except InputError as exc:
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":  # pragma: no cover
    main()
