"""``stimuli.csv``: one row per finished video (read, write atomically, merge shards, check).

Columns (the contract with the survey and analysis layers): :data:`COLUMNS`; ``file`` is
relative to the manifest's directory. Writes go to a temporary file in the same directory,
then ``os.replace``, so a reader never sees half a manifest.
"""
from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from rlfd_study.fileio import atomic_write_text  # noqa: F401 (re-exported)
from rlfd_study.errors import InputError, Problem

COLUMNS = ["stimulus_id", "file", "sha256", "bytes", "frames", "fps", "width", "height", "duration_s",
           "phase", "skill", "mode", "delay_s", "camera", "seed", "inputs_sha256"]
_INT = ("bytes", "frames", "width", "height", "seed")
_FLOAT = ("fps", "duration_s", "delay_s")
MANIFEST = "stimuli.csv"


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6f}".rstrip("0").rstrip(".") if value != int(value) else f"{value:.1f}"
    return str(value)


def csv_text(header: list[str], rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=header, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for row in rows:
        w.writerow({k: _fmt(row[k]) for k in header})
    return buf.getvalue()


def write_manifest(path: str | os.PathLike[str], rows: list[dict]) -> Path:
    """Write rows (sorted by phase, then id) atomically."""
    rows = sorted(rows, key=lambda r: (r["phase"] != "pilot", r["phase"], r["stimulus_id"]))
    return atomic_write_text(path, csv_text(COLUMNS, rows))


def read_manifest(path: str | os.PathLike[str]) -> list[dict]:
    """Rows of a manifest, typed; InputError with file and line for a bad one."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("manifest not found", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read the manifest: {exc.strerror}", file=path) from None
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames != COLUMNS:
        raise InputError(f"expected the header {','.join(COLUMNS)}, got {','.join(reader.fieldnames or [])}",
                         file=path, line=1)
    rows = []
    for row in reader:
        line = reader.line_num
        try:
            for k in _INT:
                row[k] = int(row[k])
            for k in _FLOAT:
                row[k] = float(row[k])
        except (TypeError, ValueError):
            raise InputError(f"expected numbers in {', '.join(_INT + _FLOAT)}", file=path, line=line) from None
        if not row["stimulus_id"] or not row["file"]:
            raise InputError("stimulus_id and file must not be empty", file=path, line=line)
        row["_line"] = line
        rows.append(row)
    return rows


def merge_rows(groups: list[list[dict]], *, sources: list[str] | None = None) -> list[dict]:
    """Union of manifests by ``stimulus_id``; the same id with different content is an error
    (two shards rendered it from different inputs)."""
    merged: dict[str, dict] = {}
    origin: dict[str, str] = {}
    problems = []
    for i, rows in enumerate(groups):
        src = sources[i] if sources else f"manifest {i + 1}"
        for row in rows:
            sid = row["stimulus_id"]
            old = merged.get(sid)
            if old is not None and (old["sha256"], old["inputs_sha256"]) != (row["sha256"], row["inputs_sha256"]):
                problems.append(Problem(f"stimulus {sid} differs from the row in {origin[sid]} (sha256 or inputs); "
                                        "render it again in one place", src, row.get("_line"), "stimulus_id"))
                continue
            merged[sid] = row
            origin.setdefault(sid, src)
    if problems:
        raise InputError(problems=problems)
    return list(merged.values())


def merge_manifests(paths: list[str | os.PathLike[str]], out: str | os.PathLike[str]) -> list[dict]:
    """Merge shard manifests into ``out``; ``file`` paths are rebased onto ``out``'s directory."""
    out = Path(out)
    groups = []
    for p in paths:
        p = Path(p)
        rows = read_manifest(p)
        for r in rows:
            target = (p.parent / r["file"]).resolve()
            r["file"] = os.path.relpath(target, out.parent.resolve())
        groups.append(rows)
    rows = merge_rows(groups, sources=[str(p) for p in paths])
    write_manifest(out, rows)
    return rows


def check_outputs(directory: str | os.PathLike[str]) -> tuple[list[str], list[Problem]]:
    """Check a study output directory: every video in ``stimuli.csv`` exists with its sha256,
    decodes as H.264 with the listed frame count; every URL of every ``mturk_batch_*.csv``
    names a listed video. Returns (lines of what was checked, problems)."""
    import av

    from rlfd_study.study.skills import file_sha256

    d = Path(directory)
    rows = read_manifest(d / MANIFEST)
    man = str(d / MANIFEST)
    done, problems = [], []
    names = set()
    for r in rows:
        path = d / r["file"]
        names.add(Path(r["file"]).name)
        where = dict(file=man, line=r["_line"], field="file")
        if not path.is_file():
            problems.append(Problem(f"video {r['file']} is missing", **where))
            continue
        if file_sha256(path) != r["sha256"]:
            problems.append(Problem(f"sha256 of {r['file']} does not match the manifest", **where))
            continue
        try:
            with av.open(str(path)) as c:
                stream = c.streams.video[0]
                codec = stream.codec_context.name
                frames = sum(1 for _ in c.decode(stream))
        except Exception as exc:  # noqa: BLE001 - any decode failure is the finding
            problems.append(Problem(f"{r['file']} does not decode: {exc}", **where))
            continue
        if codec != "h264":
            problems.append(Problem(f"{r['file']} is {codec}, expected h264", **where))
        if frames != r["frames"]:
            problems.append(Problem(f"{r['file']} decodes to {frames} frames, the manifest says {r['frames']}", **where))
        done.append(f"{r['file']}: {codec}, {frames} frames, sha256 ok")
    batches = sorted(d.glob("mturk_batch_*.csv"))
    for b in batches:
        with open(b, encoding="utf-8", newline="") as fh:
            reader = csv.DictReader(fh)
            cols = [c for c in reader.fieldnames or [] if c.startswith("video_url_")]
            if not reader.fieldnames or reader.fieldnames[0] != "participant_id" or not cols:
                problems.append(Problem("expected the header participant_id,video_url_1,...", str(b), 1))
                continue
            n = 0
            for row in reader:
                n += 1
                for c in cols:
                    url = row[c] or ""  # a short row leaves None
                    if url.rsplit("/", 1)[-1] not in names:
                        problems.append(Problem(f"URL {url or '(empty)'} names no video of {MANIFEST}",
                                                str(b), reader.line_num, c))
        done.append(f"{b.name}: {n} HITs, {len(cols)} videos each")
    if not batches:
        done.append("no mturk_batch_*.csv (run `rlfd-study counterbalance`)")
    return done, problems
