"""A local preview of the HIT on 127.0.0.1, imitating the requester site's wrapping form.

The researcher clicks through the survey as a worker would: the layout sits in a
``<form id="mturk_form">`` with the site's own ``#submitButton``, one batch row is filled
in, the stimuli are served from disk (with byte ranges, which browsers need to seek
video), and ``/submit`` shows the fields that would reach MTurk. The same server backs
the browser tests. Bounded: at most ``max_threads`` requests at a time, request bodies up
to ``max_body`` bytes, socket timeouts.
"""

from __future__ import annotations

import html
import mimetypes
import re
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import parse_qsl, quote, unquote, urlsplit

from rlfd_study.errors import InputError
from rlfd_study.study.manifest import MANIFEST, read_stimuli_table
from rlfd_study.study.participant_files import ParticipantFiles
from rlfd_study.study.urls import url_file_name

_RANGE = re.compile(r"^bytes=(\d*)-(\d*)$")


@dataclass
class Posted:
    """One form submission the server received."""

    path: str
    fields: list[tuple[str, str]]

    def names(self) -> set[str]:
        return {name for name, _ in self.fields}

    def get(self, name: str) -> str | None:
        return next((v for n, v in self.fields if n == name), None)


@dataclass
class LocalServer:
    """Serves fixed pages and files on 127.0.0.1 in a background thread; records POSTs."""

    pages: dict[str, tuple[bytes, str]] = field(default_factory=dict)
    files: dict[str, Path] = field(default_factory=dict)
    port: int = 0
    max_threads: int = 16
    max_body: int = 1 << 20
    timeout_s: float = 30.0
    posts: list[Posted] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._httpd: _BoundedServer | None = None
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    def add_page(self, path: str, body: str | bytes, content_type: str = "text/html; charset=utf-8") -> None:
        self.pages[path] = (body.encode("utf-8") if isinstance(body, str) else body, content_type)

    @property
    def url(self) -> str:
        if self._httpd is None:
            raise RuntimeError("server not started")
        return f"http://127.0.0.1:{self._httpd.server_address[1]}"

    def start(self) -> str:
        """Start serving; returns the base URL (``http://127.0.0.1:PORT``)."""
        try:
            self._httpd = _BoundedServer(("127.0.0.1", self.port), _handler_for(self), self.max_threads)
        except OSError as exc:
            raise InputError(
                f"cannot listen on 127.0.0.1:{self.port}: {exc.strerror}", field="--port"
            ) from None
        self._thread = threading.Thread(target=self._httpd.serve_forever, name="rlfd-preview", daemon=True)
        self._thread.start()
        return self.url

    def stop(self) -> None:
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None

    def record(self, posted: Posted) -> None:
        with self._lock:
            self.posts.append(posted)

    def __enter__(self) -> LocalServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


class _BoundedServer(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address: tuple[str, int], handler: type, max_threads: int) -> None:
        self._slots = threading.BoundedSemaphore(max_threads)
        super().__init__(address, handler)

    def process_request(self, request, client_address):  # type: ignore[no-untyped-def]
        self._slots.acquire()
        try:
            super().process_request(request, client_address)
        except BaseException:
            self._slots.release()
            raise

    def process_request_thread(self, request, client_address):  # type: ignore[no-untyped-def]
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._slots.release()


def _handler_for(server: LocalServer) -> type[BaseHTTPRequestHandler]:
    """A request handler class bound to ``server`` (its pages, files, limits and POST record)."""
    return type("Handler", (_Handler,), {"site": server, "timeout": server.timeout_s})


def _byte_range(header: str, size: int) -> tuple[int, int, int]:
    """(status, first, last byte) for a ``Range`` header: 200 the whole file, 206 a part, 416 none."""
    start, end = 0, size - 1
    m = _RANGE.match(header.strip())
    if not (m and (m.group(1) or m.group(2))):
        return 200, start, end
    if m.group(1):
        start = int(m.group(1))
        end = min(int(m.group(2)), size - 1) if m.group(2) else size - 1
    else:  # suffix range: the last N bytes
        start = max(0, size - int(m.group(2)))
    if start > end or start >= size:
        return 416, start, end
    return 206, start, end


class _Handler(BaseHTTPRequestHandler):
    """Pages and files of :attr:`site` (byte ranges for video), POSTs recorded there."""

    site: LocalServer
    server_version = "rlfd-preview"

    def log_message(self, format: str, *args: object) -> None:  # quiet
        pass

    def _send(self, status: int, body: bytes, ctype: str, extra: dict[str, str] | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        for k, v in (extra or {}).items():
            self.send_header(k, v)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_GET(self) -> None:
        path = unquote(urlsplit(self.path).path)
        if path in self.site.pages:
            body, ctype = self.site.pages[path]
            self._send(200, body, ctype)
        elif path in self.site.files:
            self._file(self.site.files[path])
        else:
            self._send(404, b"not found", "text/plain; charset=utf-8")

    def _file(self, file: Path) -> None:
        try:
            size = file.stat().st_size
        except OSError:
            self._send(404, b"not found", "text/plain; charset=utf-8")
            return
        ctype = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
        status, start, end = _byte_range(self.headers.get("Range", ""), size)
        if status == 416:
            self._send(416, b"", "text/plain", {"Content-Range": f"bytes */{size}"})
            return
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Accept-Ranges", "bytes")
        self.send_header("Content-Length", str(end - start + 1))
        if status == 206:
            self.send_header("Content-Range", f"bytes {start}-{end}/{size}")
        self.end_headers()
        if self.command != "HEAD":
            self._copy(file, start, end)

    def _copy(self, file: Path, start: int, end: int) -> None:
        """Bytes ``start..end`` of ``file`` to the client (a client that hangs up ends it)."""
        with file.open("rb") as fh:
            fh.seek(start)
            left = end - start + 1
            while left > 0:
                chunk = fh.read(min(left, 1 << 16))
                if not chunk:
                    break
                try:
                    self.wfile.write(chunk)
                except (BrokenPipeError, ConnectionResetError):
                    return
                left -= len(chunk)

    def do_POST(self) -> None:
        try:
            length = int(self.headers.get("Content-Length", "0"))
        except ValueError:
            length = -1
        if length < 0 or length > self.site.max_body:
            self._send(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, b"request body too large", "text/plain")
            return
        raw = self.rfile.read(length).decode("utf-8", errors="replace")
        posted = Posted(unquote(urlsplit(self.path).path), parse_qsl(raw, keep_blank_values=True))
        self.site.record(posted)
        self._send(200, _posted_page(posted).encode("utf-8"), "text/html; charset=utf-8")


def _posted_page(posted: Posted) -> str:
    rows = "\n".join(f"<tr><th>{html.escape(n)}</th><td>{html.escape(v)}</td></tr>" for n, v in posted.fields)
    return f"""<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>Submitted</title>
<style>body{{font:15px system-ui,sans-serif;margin:2rem;}}table{{border-collapse:collapse}}
th,td{{border:1px solid #ccc;padding:.3rem .6rem;text-align:left;vertical-align:top;white-space:pre-wrap}}</style></head>
<body><h1 id="submitted">Submitted {len(posted.fields)} fields</h1>
<p>These fields would reach MTurk (results columns <code>Answer.&lt;name&gt;</code>). <a href="/">Back</a></p>
<table>{rows}</table></body></html>"""


# ------------------------------------------------------------------ batch rows and videos


def check_batch_columns(participants: ParticipantFiles, path: Path, expected: list[str]) -> None:
    """The per-participant file (read by the study's platform, ``participants``) must have
    exactly the task's variables (else the HIT shows empty videos, and Turkle refuses the batch)."""
    columns = participants.read_participants(path).columns
    if sorted(columns) != sorted(expected):
        lacking = [c for c in expected if c not in columns]
        extra = [c for c in columns if c not in expected]
        raise InputError(
            f"the batch does not match this phase's HIT (missing {lacking or 'none'}, not used {extra or 'none'}); "
            "re-run `rlfd-study counterbalance` after changing the study",
            file=path,
            line=1,
        )


def _local_videos(study_out: Path) -> list[Path]:
    """Stimulus files of the study's output dir: from stimuli.csv when present, else *.mp4."""
    manifest = study_out / MANIFEST
    if manifest.exists():
        files = [study_out / f for f in read_stimuli_table(manifest)["file"]]
        return [f for f in files if f.exists()]
    return sorted(study_out.glob("**/*.mp4"))


def preview_row(
    participants: ParticipantFiles,
    batch: Path | None,
    study_out: Path,
    n_videos: int,
    row: int = 1,
    phase: str | None = None,
) -> tuple[dict[str, str], dict[str, Path], list[str]]:
    """One batch row (read by the study's platform, ``participants``) with its videos and
    posters pointed at local files -> (row, {url path: file}, notes).

    A video or poster URL whose file name exists in the study's output dir is served locally; other
    URLs stay as they are. Without a batch file the row is made up from local videos.
    """
    notes: list[str] = []
    local = {f.name: f for f in _local_videos(study_out)}
    for video in list(local.values()):  # posters beside their MP4s (render writes <id>.poster.png)
        poster = video.with_name(video.name[: -len(".mp4")] + ".poster.png")
        if poster.exists():
            local[poster.name] = poster
    files: dict[str, Path] = {}
    if batch is not None and batch.exists():
        rows = participants.read_participants(batch, pad_short_rows=True).rows()
        if not rows:
            raise InputError("the batch file has no rows", file=batch)
        if not 1 <= row <= len(rows):
            raise InputError(f"row {row} is out of range 1..{len(rows)}", field="--row")
        values = dict(rows[row - 1])
        for column in [c for c in values if c != "participant_id"]:
            url = values.get(column, "")
            name = url_file_name(url)
            if name in local:
                files[f"/videos/{name}"] = local[name]
                values[column] = f"/videos/{quote(name)}"
            else:
                notes.append(f"{column} {url!r}: no local file {name!r} in {study_out}; using the URL as is")
        return values, files, notes
    videos = list(local.values())
    if phase is not None and (study_out / MANIFEST).exists():
        table = read_stimuli_table(study_out / MANIFEST)
        of_phase = [study_out / f for f, p in zip(table["file"], table["phase"]) if p == phase]
        videos = [v for v in of_phase if v.exists()] or videos
    if not videos:
        raise InputError(
            f"no batch file and no videos in {study_out}: run `rlfd-study render` and "
            "`rlfd-study counterbalance` first, or give --out a directory with mturk_batch_<phase>.csv",
        )
    values = {"participant_id": "PREVIEW"}
    for k in range(1, n_videos + 1):
        video = videos[(k - 1) % len(videos)]
        poster = video.with_name(video.name[: -len(".mp4")] + ".poster.png")
        files[f"/videos/{video.name}"] = video
        values[f"video_url_{k}"] = values[f"instructor_url_{k}"] = f"/videos/{quote(video.name)}"
        if poster.exists():
            files[f"/videos/{poster.name}"] = poster
        values[f"poster_url_{k}"] = values[f"instructor_poster_url_{k}"] = f"/videos/{quote(poster.name)}"
    notes.append("no batch file: the sessions show local videos in file order (not a counterbalanced row)")
    return values, files, notes


def preview_page(
    fragment: str,
    row: dict[str, str],
    *,
    title: str,
    layout_name: str,
    fill: Callable[[str, dict[str, str]], str],
) -> str:
    """The requester site's page around a layout: its ``mturk_form`` and ``#submitButton``;
    ``fill`` puts the row's values in as the platform does (``Platform.fill_variables``)."""
    from rlfd_study.survey.layout import esc, fill_slots, template

    return fill_slots(
        template("preview.html"),
        title=esc(title),
        layout_name=esc(layout_name),
        row_label=esc(row.get("participant_id", "?")),
        fragment=fill(fragment, row),
    )


def start_preview(pages: dict[str, str], files: dict[str, Path], port: int = 0) -> LocalServer:
    """Serve preview pages (path -> HTML) and files; returns the started server (``.url``, ``.stop()``)."""
    server = LocalServer(files=dict(files), port=port)
    for path, body in pages.items():
        server.add_page(path, body)
    if "/" not in server.pages:
        links = "".join(f'<li><a href="{html.escape(p)}">{html.escape(p)}</a></li>' for p in pages)
        server.add_page("/", f"<!DOCTYPE html><meta charset=utf-8><title>Preview</title><ul>{links}</ul>")
    server.start()
    return server
