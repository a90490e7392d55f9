"""The per-study blinding secret that salts every stimulus id.

Ids are hashes of the study's config; without a salt, anyone holding the (often public)
study YAML could recompute which id is which condition. The secret is 128 random bits,
created on the first ``render`` or ``counterbalance`` into an output folder and kept there
as ``OUT/blinding.secret`` (mode 0600), beside ``stimuli.csv``: never in the YAML, never in
``videos/`` (the folder that is uploaded). Keep it with the study's private files; every
later run into that folder (and every shard of a job array) reads it, so ids stay stable.
Losing it only means new ids (a full re-render and a new counterbalancing).

The secret also blinds the design itself (:func:`deal_entropy`, :func:`participant_token`):
the counterbalanced sequences follow from the public YAML, so ``counterbalance`` deals them
to participants with a secret-derived seed and gives each participant (and its HIT) an HMAC
token as its id; a worker holding the YAML and a HIT's page can then not tell which
sequence, so which condition, each of its videos shows.
"""

from __future__ import annotations

import os
import re
import secrets
from pathlib import Path

from rlfd_study.errors import InputError
from rlfd_study.fileio import write_error

SECRET = "blinding.secret"


def secret_path(out: str | os.PathLike[str]) -> Path:
    return Path(out) / SECRET


def study_secret(out: str | os.PathLike[str], *, create: bool = True) -> str | None:
    """The secret of the output folder ``out``; created (race-free) when missing and
    ``create``, else None when missing."""
    path = secret_path(out)
    if not path.exists():
        if not create:
            return None
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            pass  # another run made it just now: read theirs
        except OSError as exc:
            raise write_error(path, exc, "cannot create the blinding secret") from None
        else:
            with os.fdopen(fd, "w") as fh:
                fh.write(secrets.token_hex(16) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
    import time

    for _ in range(40):  # a run that has just created it may still be writing it
        try:
            text = path.read_text(encoding="ascii").strip()
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"cannot read the blinding secret: {exc}", file=path) from None
        if text:
            break
        time.sleep(0.05)
    if not re.fullmatch(r"[0-9a-f]{32}", text):
        raise InputError(
            "the blinding secret must be 32 hex digits (delete the file to make a new one: every "
            "stimulus id then changes)",
            file=path,
        )
    return text


def _keyed(secret: str, message: str) -> str:
    import hashlib
    import hmac

    return hmac.new(bytes.fromhex(secret), message.encode("utf-8"), hashlib.sha256).hexdigest()


def deal_entropy(secret: str, phase: str) -> int:
    """The secret's share of the seed that deals sequences to participants (pure): without the
    secret, which participant (batch row, HIT) carries which counterbalanced sequence is unknown."""
    return int(_keyed(secret, f"deal/{phase}"), 16)


def participant_token(secret: str, phase: str, number: int) -> str:
    """The opaque participant id (``main_3f2a9c1b7e4d5a60``) that participant ``number`` of
    ``phase`` has in assignments.csv and in its HIT (pure): an HMAC of the secret, so a worker
    learns nothing of its place in the design; ``analyze`` resolves it through assignments.csv."""
    return f"{phase}_{_keyed(secret, f'participant/{phase}/{number}')[:16]}"
