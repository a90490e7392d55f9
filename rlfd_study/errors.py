"""One exception type for bad user input, so the CLI can print it and exit with code 2.

Every parser and validator raises :class:`InputError` with the file, the line (1-based)
and the field it is about, and a sentence saying what was expected. Programming errors
stay ordinary exceptions.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass
class Problem:
    """One thing wrong with an input: where, and what was expected."""

    message: str
    file: str | None = None
    line: int | None = None
    field: str | None = None

    def __str__(self) -> str:
        where = ""
        if self.file is not None:
            where = str(self.file)
            if self.line is not None:
                where += f":{self.line}"
            where += ": "
        elif self.line is not None:
            where = f"line {self.line}: "
        what = f"{self.field}: " if self.field else ""
        return f"{where}{what}{self.message}"


class InputError(Exception):
    """Bad input (file, config, CSV, option). Carries one or more :class:`Problem`s."""

    def __init__(
        self,
        message: str | None = None,
        *,
        file: str | os.PathLike[str] | None = None,
        line: int | None = None,
        field: str | None = None,
        problems: list[Problem] | None = None,
    ) -> None:
        self.problems: list[Problem] = list(problems or [])
        if message is not None:
            self.problems.insert(0, Problem(message, None if file is None else str(file), line, field))
        super().__init__(str(self))

    def __str__(self) -> str:
        return "\n".join(str(p) for p in self.problems)

    @property
    def file(self) -> str | None:
        return self.problems[0].file if self.problems else None

    @property
    def line(self) -> int | None:
        return self.problems[0].line if self.problems else None


class UnwritableDiskError(InputError):
    """A write failed the way every next write will (a full disk, an exceeded quota, a
    read-only file system): a ``render`` run stops at once instead of failing video after video."""


def did_you_mean(name: str, known: Iterable[object]) -> str:
    """``"did you mean 'wave'? "`` for the known name closest to a misspelt ``name``, else ``""``
    (difflib's ratio >= 0.6, its default threshold for a typo)."""
    import difflib

    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=1)
    return f"did you mean {close[0]!r}? " if close else ""


def unknown_name(
    what: str,
    name: str,
    known,
    *,
    where: str = "the study defines",
    field: str | None = None,
    file: str | os.PathLike[str] | None = None,
) -> InputError:
    """The error for a name that is not one of ``known`` (a skill, a stimulus id, ...): the
    closest known name when ``name`` looks like a typo, then every known name."""
    names = [str(k) for k in known]
    listed = ", ".join(names) or "(none)"
    return InputError(
        f"unknown {what} {name!r}; {did_you_mean(name, names)}{where}: {listed}", field=field, file=file
    )
