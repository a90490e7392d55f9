"""Stimulus URLs from ``output.stimuli_base_url``, built with :mod:`urllib.parse`.

``stimuli_base_url`` is either a folder URL (``https://host/stimuli/``; a missing final
slash is added) that the file name is appended to, or a template holding ``{name}`` (the
file name with its suffix, e.g. ``3f2a9c1b7e4d.mp4`` and its poster ``3f2a9c1b7e4d.poster.png``)
and optionally ``{id}`` (the stimulus id), for hosts that need a query after the name, such
as signed URLs: ``https://bucket.example.org/study/{name}?sig=abc&exp=1700000000``. A
template must hold ``{name}``: ``{id}`` alone would give a video and its poster one URL
(every poster would point at an MP4).

:func:`url_problem` says what is wrong with a base (a query or fragment outside a
template, characters that need escaping in an HTML attribute or a CSV cell); the schema
refuses those, so every URL written into a batch file or a HIT is one the browser loads
as it reads.
"""

from __future__ import annotations

import os
from typing import Any, Protocol
from urllib.parse import quote, unquote, urlsplit

#: characters that never appear in a usable base URL unescaped (HTML/CSV/shell hazards)
_UNSAFE = set(" \"'<>`\\{}|^\t\r\n")


def is_template(base: str) -> bool:
    return "{name}" in base or "{id}" in base


def url_problem(base: str) -> str | None:
    """Why ``base`` cannot serve as ``stimuli_base_url``, or None when it can."""
    templ = is_template(base)
    probe = base.replace("{name}", "x.mp4").replace("{id}", "x") if templ else base
    try:
        parts = urlsplit(probe)
    except ValueError as exc:
        return f"not a URL ({exc})"
    if parts.scheme not in ("http", "https") or not parts.netloc:
        return "expected an http(s) URL such as https://example.org/stimuli/"
    bad = sorted({c for c in probe if c in _UNSAFE or ord(c) < 32 or ord(c) > 126})
    if bad:
        return (
            f"contains characters that must be escaped in a URL ({' '.join(repr(c) for c in bad)}); "
            "percent-encode them (e.g. %20 for a space)"
        )
    if not templ and (parts.query or parts.fragment or "?" in base or "#" in base):
        return (
            "has a query string or fragment, which would end up before the file name; for signed URLs "
            "use a template with {name} where the file name goes, e.g. https://host/stimuli/{name}?sig=..."
        )
    if templ and "{name}" not in base:
        return (
            "a template must hold {name}, the file name with its suffix (<id>.mp4, <id>.poster.png): "
            "with {id} alone a video and its poster get one URL, e.g. https://host/s/{name}"
        )
    return None


def join_url(base: str, name: str) -> str:
    """The URL of the hosted file ``name`` (a bare file name such as ``<id>.mp4``)."""
    name = os.path.basename(str(name))
    quoted = quote(name, safe="")
    if is_template(base):
        stem = quoted.split(".", 1)[0]
        return base.replace("{name}", quoted).replace("{id}", stem)
    return (base if base.endswith("/") else base + "/") + quoted


class _StudyOutput(Protocol):
    """What :func:`stimulus_url` reads of a ``StudyConfig`` (study.config imports this module)."""

    @property
    def output(self) -> Any: ...


def stimulus_url(cfg: _StudyOutput, file: str) -> str:
    """The URL workers load for ``file`` (a manifest/plan path such as ``videos/<id>.mp4``
    or ``videos/<id>.poster.png``, or a bare name), from ``cfg.output.stimuli_base_url``."""
    return join_url(cfg.output.stimuli_base_url, file)


#: a stimulus's poster beside its MP4 (render/pipeline.py output_paths: X.mp4 -> X.poster.png), hosted with it
POSTER_SUFFIX = ".poster.png"


def hosted_url(base_url: str, stimulus_id: str, suffix: str = ".mp4") -> str:
    """Where a hosted stimulus file is: ``<stimuli_base_url><id>.mp4`` (its poster: ``.poster.png``),
    or the base's template filled in (:func:`join_url`: quoted name, signed-URL templates)."""
    return join_url(base_url, f"{stimulus_id}{suffix}")


def url_file_name(url: str) -> str:
    """The file a hosted URL names: the last path segment, unquoted (query and fragment dropped)."""
    return unquote(urlsplit(url).path.rsplit("/", 1)[-1])
