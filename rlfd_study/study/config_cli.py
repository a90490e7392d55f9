"""``rlfd-study init | config``: a study to start from, and the reference of every setting.

Thin commands: ``init`` writes the bundled paper study (:mod:`rlfd_study.study.starter`),
``config --schema`` prints the settings reference generated from the schema
(:mod:`rlfd_study.study.schema_doc`; ``docs/SETTINGS.md`` is the same text).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from rlfd_study.cliutil import App, example
from rlfd_study.errors import InputError

app = App(help="Start a study (init) and look up its settings (config --schema).")


@app.command(
    epilog=example(
        "rlfd-study init my-study            # writes my-study/configs/study.yaml",
        "rlfd-study init my-study --force    # replace a study.yaml written before",
    )
)
def init(
    directory: Annotated[Path, typer.Argument(metavar="DIR", help="folder of the new study (created)")],
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing configs/study.yaml")] = False,
) -> None:
    """Write the paper's study, commented, to DIR/configs/study.yaml (its clips go to DIR/mocap,
    its videos to DIR/out/study) and say what to run next."""
    from rlfd_study.study.starter import next_steps, write_study

    study = write_study(directory, force=force)
    typer.echo(f"wrote {study} (the paper's study; Section 4)")
    for line in next_steps(study):
        typer.echo(line)


@app.command(
    epilog=example(
        "rlfd-study config --schema                       # every setting: type, default, bounds, meaning",
        "rlfd-study config --schema > docs/SETTINGS.md    # regenerate the docs page",
        "rlfd-study config --schema --json                # the JSON schema of a study YAML",
    )
)
def config(
    schema: Annotated[bool, typer.Option("--schema", help="print the settings reference (Markdown)")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="with --schema: the JSON schema instead")] = False,
) -> None:
    """Print every setting of a study YAML (dotted key, type, default, bounds, description)."""
    if not schema:
        raise InputError("nothing to print: give --schema (add --json for the JSON schema)", field="--schema")
    if as_json:
        from rlfd_study.study.config import StudyConfig

        typer.echo(json.dumps(StudyConfig.model_json_schema(), indent=2))
        return
    from rlfd_study.study.schema_doc import settings_markdown

    typer.echo(settings_markdown(), nl=False)
