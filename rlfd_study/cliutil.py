"""Shared CLI plumbing: a Typer app whose commands turn :class:`InputError` into exit 2.

Every layer builds its commands on :class:`App`, so the same behaviour holds under
``rlfd-study`` and under ``typer.testing.CliRunner``: the problem is printed to stderr
(file, line, field, what was expected) and the exit code is 2, never a traceback. A stop
signal (:class:`rlfd_study.interrupt.Interrupted`) prints one line (what was kept, how to
resume, when the command says) and exits 130 (SIGINT), 143 (SIGTERM) or 129 (SIGHUP).

Help: ``-h`` and ``--help``; plain (Click-style) help pages, since Typer's rich panels
print a ``<bool>`` placeholder after every flag, ``--help`` included.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Optional, Protocol, TypeVar

import typer

from rlfd_study.errors import InputError


def _guard(func: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from rlfd_study.interrupt import Interrupted

        try:
            return func(*args, **kwargs)
        except InputError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None
        except Interrupted as exc:  # SIGINT/SIGTERM/SIGHUP: one line, the shell's exit code
            summary = getattr(exc, "summary", None)
            typer.echo(summary.stop_line(exc) if summary is not None else f"stopped by {exc.name}", err=True)
            raise typer.Exit(code=exc.exit_code) from None

    return wrapper


#: -h as well as --help; help pages up to 100 columns wide
_CONTEXT = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


class App(typer.Typer):
    """``typer.Typer`` with input errors mapped to exit code 2 for every command."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("pretty_exceptions_enable", False)
        kwargs.setdefault("add_completion", False)
        kwargs.setdefault("no_args_is_help", True)
        kwargs.setdefault("rich_markup_mode", None)
        kwargs.setdefault("context_settings", dict(_CONTEXT))
        super().__init__(**kwargs)

    def command(self, *args: Any, **kwargs: Any) -> Callable[[Callable[..., Any]], Any]:
        register = super().command(*args, **kwargs)

        def decorator(func: Callable[..., Any]) -> Any:
            register(_guard(func))
            return func

        return decorator


def parse_size(text: str) -> tuple[int, int]:
    """``"1280x720"`` -> ``(1280, 720)``; both even and positive (H.264 yuv420p needs even sizes)."""
    try:
        w_text, h_text = text.lower().split("x")
        width, height = int(w_text), int(h_text)
    except ValueError:
        raise InputError(f"expected WIDTHxHEIGHT such as 1280x720, got {text!r}", field="--size") from None
    if width <= 0 or height <= 0 or width % 2 or height % 2:
        raise InputError(f"width and height must be positive even numbers, got {text!r}", field="--size")
    return width, height


# --out is always a folder (DIR); a command that writes one file takes --output FILE (-o).
# --out FILE, the spelling of 0.1, still works on those commands as a hidden alias.
OUT_DIR_METAVAR = "DIR"
OUTPUT_METAVAR = "FILE"


def output_file(
    output: Path | None, alias: Path | None, *, default: Path | None = None, example: str = "out/file"
) -> Path:
    """The file of ``--output`` (or its old spelling ``--out``), else ``default``; a missing
    one is an InputError that shows how to give it."""
    if output is not None and alias is not None and output != alias:
        raise InputError(
            f"--output {output} and --out {alias} name different files; give --output once", field="--output"
        )
    path = output if output is not None else alias if alias is not None else default
    if path is None:
        raise InputError(
            f"missing the file to write: give --output FILE, e.g. --output {example}", field="--output"
        )
    return path


class _StudyOutput(Protocol):
    """What :func:`study_dir` reads of a ``StudyConfig`` (the study layer sits above this module)."""

    @property
    def output(self) -> Any: ...

    def resolve(self, path: str | os.PathLike[str]) -> Path: ...


def study_dir(cfg: _StudyOutput, out: Path | None, sub: str | None = None) -> Path:
    """``--out DIR``, else the study's ``output.dir`` (resolved against the YAML's folder),
    with ``sub`` below it when given (``survey``, ``analysis``)."""
    if out is not None:
        return Path(out)
    base = cfg.resolve(cfg.output.dir)
    return base / sub if sub else base


def example(*lines: str) -> str:
    """A command's epilog: the example command lines, kept as written (``\\b`` stops Click rewrapping)."""
    return "\b\nExample" + ("s" if len(lines) > 1 else "") + ":\n" + "\n".join(f"  {line}" for line in lines)


# -- shared typer declarations (Annotated aliases) ------------------------------------------
#: the study YAML that every study command takes first
StudyArg = Annotated[Path, typer.Argument(metavar="STUDY", help="study YAML (e.g. configs/study.yaml)")]
#: ``--out DIR`` of the commands that write into the study's output folder
StudyOutDir = Annotated[
    Optional[Path],
    typer.Option(
        "--out",
        metavar=OUT_DIR_METAVAR,
        help="output directory, created when missing (default: output.dir of the study)",
    ),
]
#: the hidden old spelling of --output on the one-file commands (``out: OutAlias = None``)
OutAlias = Annotated[Optional[Path], typer.Option("--out", hidden=True, help="old spelling of --output")]
#: the ASF skeleton of an AMC motion file
AsfOption = Annotated[
    Optional[Path], typer.Option("--asf", help="ASF skeleton of an AMC (default: <subject>.asf beside it)")
]
#: ``--study``: the study YAML as an option, the older spelling of STUDY (analyze, simulate-responses)
StudyOption = Annotated[
    Optional[Path], typer.Option("--study", help="study YAML (the older spelling of the STUDY argument)")
]
#: the study YAML as an optional first argument (where ``--study`` still names it)
OptionalStudyArg = Annotated[
    Optional[Path], typer.Argument(metavar="STUDY", help="study YAML (e.g. configs/study.yaml)")
]

STUDY_SUFFIXES = (".yaml", ".yml")


def named_study(positional: Path | None, option: Path | None, usage: str) -> Path:
    """The study named as the first argument (as every command takes it) or by ``--study``
    (kept for older scripts): one of them, or both the same file."""
    if positional is not None and option is not None and Path(positional) != Path(option):
        raise InputError(
            f"two studies named: {positional} and --study {option}; name one (usage: {usage})",
            field="--study",
        )
    study = positional if positional is not None else option
    if study is None:
        raise InputError(f"name the study YAML (usage: {usage})", field="STUDY")
    return Path(study)


def study_and_file(paths: list[Path], option: Path | None, usage: str) -> tuple[Path, Path]:
    """``STUDY FILE`` in either order (the YAML is the study), or ``FILE`` with ``--study``
    -> (study, file)."""
    yamls = [p for p in paths if Path(p).suffix.lower() in STUDY_SUFFIXES]
    if len(paths) == 1:
        if yamls and option is None:
            raise InputError(f"{paths[0]} is a study YAML; name the results file too (usage: {usage})")
        return named_study(None, option, usage), Path(paths[0])
    if len(paths) != 2:
        raise InputError(f"expected STUDY and one file, got {len(paths)} arguments (usage: {usage})")
    if len(yamls) != 1:
        what = "both are" if yamls else "neither is"
        raise InputError(
            f"{what} a study YAML (.yaml or .yml): {paths[0]}, {paths[1]} (usage: {usage})", field="STUDY"
        )
    study = named_study(yamls[0], option, usage)
    other = paths[1] if paths[0] is yamls[0] else paths[0]
    return study, Path(other)


#: ``--assignments``: counterbalance's table (None: the one in the study's output.dir)
AssignmentsOption = Annotated[
    Optional[Path],
    typer.Option(
        "--assignments", help="assignments.csv of the study (default: the one in output.dir of the study)"
    ),
]

_Request = TypeVar("_Request")


def request_from(ctx: typer.Context, cls: type[_Request], **given: Any) -> _Request:
    """The frozen dataclass ``cls`` built from a command's options: each field from the
    option of its name, ``given`` for the fields that are parsed or named otherwise. The
    command then hands one request object to its pipeline instead of copying every option.
    The values are ``ctx.params`` as typer leaves them (an Enum option is its str value, a
    repeatable option a list): pass such fields in ``given`` when the dataclass wants an
    Enum or a tuple."""
    names = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    return cls(**{**{k: v for k, v in ctx.params.items() if k in names}, **given})
