"""Download the catalog's clips from mocap.cs.cmu.edu or a mirror, verifying each sha256.

Sources: ``base_url`` (default: the catalog's, ``http://mocap.cs.cmu.edu/subjects/``)
may be ``http(s)://`` or ``file://``. For each file the server path (``13/13_17.amc``)
is tried, then the bare name (a mirror may be a flat folder of files). Files CMU does not
serve (the cgspeed BVHs) come only from a mirror; a clip still resolves through its AMC
alternative.

Each download goes to a temporary name in ``dest`` and is renamed only after its checksum
is verified (and its length, where the server gave one): a mismatch or a dropped
connection leaves nothing behind and records no checksum. Files already present and verified are
skipped. A file with no known checksum gets one recorded in the catalog's lock file on
first download; later downloads are checked against it. A source that cannot be reached
(no network, DNS, refused, timed out) is said once and not tried for the other files.
Problems are collected and raised at the end as one :class:`InputError` (exit 2 on the
CLI) that ends with :func:`status_lines`: which clips are present, which are missing
(with their files) and what to do next.
"""

from __future__ import annotations

import hashlib
import http.client
import os
import tempfile
import urllib.error
import urllib.request
import urllib.response
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from rlfd_study.errors import InputError, Problem
from rlfd_study.mocap.catalog import Catalog, FileEntry

CHUNK = 1 << 16


@dataclass
class FetchReport:
    downloaded: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)  # present and verified
    recorded: list[str] = field(default_factory=list)  # checksum newly written to the lock
    unavailable: list[str] = field(default_factory=list)  # not served; clip resolves otherwise
    problems: list[Problem] = field(default_factory=list)
    unreachable: str | None = None  # why the source could not be reached (then nothing more is tried)


class _Unreachable(Exception):
    """The source itself cannot be reached (not: this file is missing there)."""


def sha256_of(path: str | os.PathLike[str]) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(CHUNK), b""):
            h.update(chunk)
    return h.hexdigest()


def _urls(entry: FileEntry, base: str) -> list[str]:
    base = base if base.endswith("/") else base + "/"
    paths = [entry.server_path] if entry.server_path else []
    if entry.name not in paths:
        paths.append(entry.name)
    return [base + p for p in paths]


def _open(url: str, timeout: float) -> http.client.HTTPResponse | urllib.response.addinfourl | None:
    """The first response for ``url``, or None when the source has no such file."""
    try:
        return urllib.request.urlopen(url, timeout=timeout)  # http/file only, checked
    except urllib.error.HTTPError as exc:
        if exc.code == 404:
            return None
        raise
    except urllib.error.URLError as exc:
        if isinstance(exc.reason, FileNotFoundError) or "No such file" in str(exc.reason):
            return None
        if isinstance(exc.reason, OSError):  # DNS, refused, unreachable, timed out: the whole source
            raise _Unreachable(str(getattr(exc.reason, "strerror", None) or exc.reason)) from exc
        raise
    except (TimeoutError, ConnectionError) as exc:
        raise _Unreachable(str(exc) or type(exc).__name__) from exc


def fetch(
    catalog: Catalog,
    dest: str | os.PathLike[str],
    base_url: str | None = None,
    *,
    clips: list[str] | None = None,
    timeout: float = 60.0,
    progress: Callable[[str, int, int | None], None] | None = None,
) -> FetchReport:
    """Make every file of the chosen clips (default: all) present and verified in ``dest``.

    ``progress(name, bytes_done, bytes_total_or_None)`` is called while downloading.
    Raises :class:`InputError` listing every file that failed (after trying them all).
    """
    base = base_url or catalog.base_url
    if not base.startswith(("http://", "https://", "file://")):
        raise InputError(
            f"expected an http://, https:// or file:// base URL, got {base!r}", field="--base-url"
        )
    is_cmu = base_url is None or base_url.rstrip("/") == catalog.base_url.rstrip("/")
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    chosen = list(catalog.clips) if clips is None else clips
    unknown = [c for c in chosen if c not in catalog.clips]
    if unknown:
        raise InputError(
            f"unknown clip(s) {', '.join(unknown)}; the catalog lists {', '.join(catalog.clips)}",
            field="clips",
        )
    run = _Fetch(catalog, base, dest, is_cmu, timeout, progress)
    for entry in _entries(catalog, chosen).values():
        run.get(entry)
    run.report_missing(chosen)
    report = run.report
    if report.problems:
        status = status_lines(catalog, chosen, dest, offline=report.unreachable is not None)
        raise InputError(problems=report.problems + [Problem(line) for line in status])
    return report


def _entries(catalog: Catalog, chosen: list[str]) -> dict[str, FileEntry]:
    """Every file the chosen clips name (all candidates), once, in catalog order."""
    entries: dict[str, FileEntry] = {}
    for cid in chosen:
        for entry in catalog.clips[cid].files:
            entries.setdefault(entry.name, entry)
    return entries


@dataclass
class _Fetch:
    """One :func:`fetch` run: where files come from and go, and what happened to each."""

    catalog: Catalog
    base: str
    dest: Path
    is_cmu: bool  # the source is the catalog's own (CMU): files it does not serve are not tried
    timeout: float
    progress: Callable[[str, int, int | None], None] | None
    report: FetchReport = field(default_factory=FetchReport)
    missing: set[str] = field(default_factory=set)

    def get(self, entry: FileEntry) -> None:
        """Make one file present and verified: skip it, download it, or note why not."""
        name, report = entry.name, self.report
        target = self.dest / name
        expected = self.catalog.expected_sha256(name)
        if target.is_file() and self.verified(name, target, expected):
            return
        if self.is_cmu and entry.server_path is None:
            self.missing.add(name)
            return
        if report.unreachable is not None:
            return
        try:
            ok = _download(entry, self.base, target, expected, self)
        except _Unreachable as exc:
            report.unreachable = str(exc)
            return
        except (urllib.error.URLError, http.client.HTTPException, OSError, ValueError) as exc:
            report.problems.append(Problem(f"download failed: {exc}", str(target)))
            return
        if not ok:
            self.missing.add(name)

    def verified(self, name: str, target: Path, expected: str | None) -> bool:
        """A present file that matches its checksum (or records it, when none is known) is
        skipped; one that does not is downloaded again (a verified copy replaces it)."""
        have = sha256_of(target)
        if expected is None:
            self.catalog.record(name, have)
            self.report.recorded.append(name)
            self.report.skipped.append(name)
            return True
        if have == expected:
            self.report.skipped.append(name)
            return True
        return False

    def report_missing(self, chosen: list[str]) -> None:
        """A file no source had is a problem when a chosen clip cannot resolve without it."""
        catalog, report = self.catalog, self.report
        for name in sorted(self.missing):
            needed = [
                cid
                for cid in chosen
                if name in {n for c in catalog.clips[cid].candidates for n in (c.motion, c.skeleton)}
                and not _resolvable(catalog, cid, self.dest)
            ]
            if needed and report.unreachable is None:  # unreachable: the status lines list what is missing
                where = (
                    "not served by mocap.cs.cmu.edu (use a mirror: --base-url)"
                    if self.is_cmu
                    else f"not found under {self.base}"
                )
                report.problems.append(
                    Problem(
                        f"{name} is {where}; needed by clip(s) {', '.join(needed)}", str(self.dest / name)
                    )
                )
            else:
                report.unavailable.append(name)
        if report.unreachable is not None:
            report.problems.append(
                Problem(f"cannot reach {self.base} ({report.unreachable}); nothing was downloaded from it")
            )


def clip_status(catalog: Catalog, clips: list[str], dest: Path) -> tuple[list[str], dict[str, str]]:
    """``(present, missing)``: the clips that resolve in ``dest``, and for each other clip
    the files it needs, e.g. ``"126_10.bvh or 126_10.amc + 126.asf"``."""
    present = [cid for cid in clips if _resolvable(catalog, cid, dest)]
    missing = {
        cid: " or ".join(
            " + ".join(n for n in (c.motion, c.skeleton) if n) for c in catalog.clips[cid].candidates
        )
        for cid in clips
        if cid not in present
    }
    return present, missing


def status_lines(catalog: Catalog, clips: list[str], dest: Path, *, offline: bool = False) -> list[str]:
    """What a fetch leaves: present clips, missing clips with their files, and what to do next."""
    present, missing = clip_status(catalog, clips, dest)
    lines = [f"present in {dest}: " + (", ".join(present) or f"none of the {len(clips)} clip(s)")]
    if not missing:
        return lines
    lines.append(
        "missing: "
        + "; ".join(f"{cid} ({catalog.clips[cid].skill}): {files}" for cid, files in missing.items())
    )
    first = "run it again with a network, or " if offline else ""
    lines.append(
        f"next: {first}copy the files from a mirror or another machine: `rlfd-study mocap fetch "
        f"--base-url file:///path/to/folder/ --dest {dest}` checks each sha256 (a flat folder works); "
        "or set RLFD_MOCAP_DIR to a folder that holds them. `rlfd-study validate STUDY.yaml` says which "
        "clips a study needs; a skill may use a clip present as a labelled stand-in "
        "(configs/study-offline.yaml does)"
    )
    return lines


def _resolvable(catalog: Catalog, cid: str, dest: Path) -> bool:
    try:
        catalog.clips[cid].resolve(dest)
    except InputError:
        return False
    return True


def _download(entry: FileEntry, base: str, target: Path, expected: str | None, run: _Fetch) -> bool:
    """Download to a temporary file, verify, rename. False when no source has the file."""
    for url in _urls(entry, base):
        resp = _open(url, run.timeout)
        if resp is None:
            continue
        fd, tmp_name = tempfile.mkstemp(prefix=f".{entry.name}.", suffix=".part", dir=target.parent)
        tmp = Path(tmp_name)
        try:
            got = _write_verified(resp, fd, entry.name, run.progress)
            if expected is not None and got != expected:
                tmp.unlink()
                run.report.problems.append(
                    Problem(
                        f"checksum mismatch for {url}: expected sha256 {expected}, got {got}; the file was not kept",
                        str(target),
                    )
                )
                return True
            os.chmod(tmp, 0o644)  # mkstemp makes it private; clips are shared data
            os.replace(tmp, target)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        run.report.downloaded.append(entry.name)
        if expected is None:
            run.catalog.record(entry.name, got)
            run.report.recorded.append(entry.name)
        return True
    return False


def _write_verified(resp, fd: int, name: str, progress: Callable[[str, int, int | None], None] | None) -> str:
    """Copy the response into ``fd`` (closed after); its sha256. A response shorter than
    its Content-Length is an IncompleteRead (urllib returns short data when a server hangs up)."""
    h = hashlib.sha256()
    total = resp.headers.get("Content-Length") if getattr(resp, "headers", None) else None
    total_n = int(total) if total and str(total).isdigit() else None
    done = 0
    with resp, os.fdopen(fd, "wb") as out:
        for chunk in iter(lambda: resp.read(CHUNK), b""):
            out.write(chunk)
            h.update(chunk)
            done += len(chunk)
            if progress:
                progress(name, done, total_n)
    if total_n is not None and done < total_n:
        raise http.client.IncompleteRead(b"", total_n - done)
    return h.hexdigest()
