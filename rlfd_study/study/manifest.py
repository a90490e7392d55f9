"""``stimuli.csv``: one row per finished video (read, write atomically, merge shards, check).

Columns (the contract with the survey and analysis layers): :data:`COLUMNS`; ``file`` is
relative to the manifest's directory. Writes go to a temporary file in the same directory,
then ``os.replace``, so a reader never sees half a manifest.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Sequence
from pathlib import Path

from rlfd_study.csvfile import csv_text
from rlfd_study.errors import InputError, Problem
from rlfd_study.fileio import atomic_write_text
from rlfd_study.study.participant_files import ParticipantFiles
from rlfd_study.study.urls import url_file_name

#: the columns before ``role``/``clip``/``stand_in`` existed (such files still read, as robot rows)
COLUMNS_V1 = [
    "stimulus_id",
    "file",
    "sha256",
    "bytes",
    "frames",
    "fps",
    "width",
    "height",
    "duration_s",
    "phase",
    "skill",
    "mode",
    "delay_s",
    "camera",
    "seed",
    "inputs_sha256",
]
#: ``role``: robot | instructor (the instructor alone: ``mode`` and ``delay_s`` empty); ``clip``:
#: catalog trial id or motion file rendered; ``stand_in``: the stand-in label, empty for the real skill
COLUMNS_V2 = COLUMNS_V1 + ["role", "clip", "stand_in"]
#: ``preset``: the ``engagement.preset`` the robot ran with (empty for the instructor alone and in
#: older files); ``pilot_sha256``: with ``main.delay: from_pilot``, the sha256 of the pilot's
#: posthoc.csv the main row's ``delay_s`` was chosen from (empty otherwise)
COLUMNS = COLUMNS_V2 + ["preset", "pilot_sha256"]
#: cells a file without the newer trailing columns reads as
_OPTIONAL = {"role": "robot", "clip": "", "stand_in": "", "preset": "", "pilot_sha256": ""}
_INT = ("bytes", "frames", "width", "height", "seed")
_FLOAT = ("fps", "duration_s")
MANIFEST = "stimuli.csv"


def write_manifest(path: str | os.PathLike[str], rows: list[dict]) -> Path:
    """Write rows (sorted by phase, then id) atomically."""
    rows = [{**_OPTIONAL, **r} for r in rows]
    rows = sorted(rows, key=lambda r: (r["phase"] != "pilot", r["phase"], r["stimulus_id"]))
    return atomic_write_text(path, csv_text(COLUMNS, rows))


def read_manifest(path: str | os.PathLike[str]) -> list[dict]:
    """Rows of a manifest, typed; InputError with file and line for a bad one."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (a spreadsheet's save) dropped
    except FileNotFoundError:
        raise InputError("manifest not found", file=path) from None
    except UnicodeDecodeError as exc:
        line = path.read_bytes()[: exc.start].count(b"\n") + 1
        raise InputError(
            f"not UTF-8 (byte {exc.start}); stimuli.csv is written by `rlfd-study render`: render again",
            file=path,
            line=line,
        ) from None
    except OSError as exc:
        raise InputError(f"cannot read the manifest: {exc.strerror}", file=path) from None
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames not in (COLUMNS, COLUMNS_V2, COLUMNS_V1):
        raise InputError(
            f"expected the header {','.join(COLUMNS)}, got {','.join(reader.fieldnames or [])}",
            file=path,
            line=1,
        )
    rows = []
    for row in reader:
        line = reader.line_num
        if None in row:  # DictReader puts cells beyond the header under the key None
            raise InputError(
                f"{len(row[None])} more cell(s) than the header's {len(reader.fieldnames)} columns",
                file=path,
                line=line,
            )
        for k, v in _OPTIONAL.items():
            row.setdefault(k, v)
        row["role"] = row["role"] or "robot"
        try:
            for k in _INT:
                row[k] = int(row[k])
            for k in _FLOAT:
                row[k] = float(row[k])
            robot = row["role"] == "robot"
            row["delay_s"] = float(row["delay_s"]) if robot or row["delay_s"] else None
        except (TypeError, ValueError):
            raise InputError(
                f"expected numbers in {', '.join(_INT + _FLOAT + ('delay_s',))}", file=path, line=line
            ) from None
        if row["role"] not in ("robot", "instructor"):
            raise InputError(f"role must be robot or instructor, got {row['role']!r}", file=path, line=line)
        if not row["stimulus_id"] or not row["file"]:
            raise InputError("stimulus_id and file must not be empty", file=path, line=line)
        row["_line"] = line
        rows.append(row)
    return rows


def read_stimuli_table(path: str | os.PathLike[str]):
    """``stimuli.csv`` as a table, for the layers that only look things up in it (analysis,
    survey preview): the rows of :func:`read_manifest` (the one reader, its rules) through
    :func:`stimuli_frame`."""
    return stimuli_frame(read_manifest(path))


def stimuli_frame(rows: list[dict]):
    """Manifest rows as a table of strings (:data:`COLUMNS`: numbers as text, None empty)
    with each row's ``line``: the cells the lookups compare and print."""
    import pandas as pd

    table = [{**{c: "" if r[c] is None else str(r[c]) for c in COLUMNS}, "line": r["_line"]} for r in rows]
    return pd.DataFrame(table, columns=[*COLUMNS, "line"])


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
            if old is not None and (old["sha256"], old["inputs_sha256"]) != (
                row["sha256"],
                row["inputs_sha256"],
            ):
                problems.append(
                    Problem(
                        f"stimulus {sid} differs from the row in {origin[sid]} (sha256 or inputs); "
                        "render it again in one place",
                        src,
                        row.get("_line"),
                        "stimulus_id",
                    )
                )
                continue
            merged[sid] = row
            origin.setdefault(sid, src)
    if problems:
        raise InputError(problems=problems)
    return list(merged.values())


def merge_manifests(paths: Sequence[str | os.PathLike[str]], out: str | os.PathLike[str]) -> list[dict]:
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


def _check_batch(
    path: Path, names: set[str], posters: set[str], participants: ParticipantFiles
) -> tuple[str | None, list[Problem]]:
    """Every URL of a per-participant file names a video of the manifest (poster columns: its
    poster); a short row's missing URL is empty, a finding like any other. Returns (line, problems)."""
    try:
        batch = participants.read_participants(path, pad_short_rows=True)
    except InputError:
        batch = None
    cols = batch.url_columns if batch is not None else []
    if batch is None or batch.columns[0] != "participant_id" or not cols:
        return None, [Problem("expected the header participant_id,video_url_1,...", str(path), 1)]
    bad, first = 0, None
    for row, line in zip(batch.rows(), batch.lines):
        for c in cols:
            name = url_file_name(row[c])
            if name not in (posters if "poster" in c else names):
                bad += 1
                first = first or (line, c, row[c] or "(empty)")
    problems = []
    if bad:
        assert first is not None  # set with the first bad URL
        problems.append(
            Problem(
                f"{bad} URL(s) name no video of {MANIFEST} (first: {first[2]}); the batch is "
                "stale: re-run `rlfd-study counterbalance`",
                str(path),
                first[0],
                first[1],
            )
        )
    return f"{path.name}: {len(batch.lines)} HITs, {len(cols)} URLs each" + (
        f", {bad} stale" if bad else ""
    ), problems


def _check_video(d: Path, r: dict) -> tuple[int, Problem | None]:
    """One manifest row's video: there, its sha256, H.264 with the listed frame count.
    Returns (frames when it passes else 0, the problem or None)."""
    import av

    from rlfd_study.study.skills import file_sha256

    path = d / r["file"]
    where = dict(file=str(d / MANIFEST), line=r["_line"], field="file")
    if not path.is_file():
        return 0, Problem(f"video {r['file']} is missing", **where)
    if file_sha256(path) != r["sha256"]:
        return 0, Problem(f"sha256 of {r['file']} does not match the manifest", **where)
    try:
        with av.open(str(path)) as c:
            stream = c.streams.video[0]
            codec = stream.codec_context.name
            frames = sum(1 for _ in c.decode(stream))
    except Exception as exc:  # any decode failure is the finding
        return 0, Problem(f"{r['file']} does not decode: {exc}", **where)
    if codec != "h264":
        return 0, Problem(f"{r['file']} is {codec}, expected h264", **where)
    if frames != r["frames"]:
        return 0, Problem(f"{r['file']} decodes to {frames} frames, the manifest says {r['frames']}", **where)
    return frames, None


def check_outputs(
    directory: str | os.PathLike[str], platforms: Sequence[ParticipantFiles] = ()
) -> tuple[list[str], list[Problem]]:
    """Check a study output directory: every video in ``stimuli.csv`` exists with its sha256,
    decodes as H.264 with the listed frame count; every URL of every per-participant file of
    ``platforms`` (MTurk's ``mturk_batch_*.csv``; none given: not checked) names a listed
    video (or its poster). Also reports, in a few lines, videos the manifest
    does not list (orphans, which would be uploaded with the rest), the lone poster, sheet
    or scene of a video never finished, and temporary files a killed run left. Returns (lines of what was checked, problems)."""
    from rlfd_study.study import outputs

    d = Path(directory)
    rows = read_manifest(d / MANIFEST)
    done, problems = [], []
    names = {Path(r["file"]).name for r in rows}
    ids = {r["stimulus_id"] for r in rows}
    ok_frames = 0
    for r in rows:
        frames, problem = _check_video(d, r)
        ok_frames += frames
        problems += [problem] if problem else []
    n_ok = len(rows) - len(problems)
    roles: dict[str, int] = {}
    for r in rows:
        roles[r["role"]] = roles.get(r["role"], 0) + 1
    done.append(
        f"{MANIFEST}: {len(rows)} videos ({', '.join(f'{n} {k}' for k, n in sorted(roles.items()))}); "
        f"{n_ok} exist, match their sha256 and decode as H.264 with their frame counts ({ok_frames} frames)"
    )
    posters = {n[: -len(".mp4")] + ".poster.png" for n in names}
    batches = [(b, p) for p in platforms for b in p.participant_files(d)]
    for b, platform in batches:
        line, found = _check_batch(b, names, posters, platform)
        done += [line] if line else []
        problems += found
    if platforms and not batches:
        globs = " or ".join(p.participant_glob for p in platforms)
        done.append(f"no {globs} (run `rlfd-study counterbalance`)")
    orphan_videos, lone = outputs.split_orphans(outputs.orphans(d, ids))
    # what videos/ holds beside the manifest's videos: (files, what they are, what to do)
    extra: list[tuple[Sequence[str | Path], str, str]] = [
        (
            orphan_videos,
            f"video(s) in videos/ that {MANIFEST} does not list",
            "; they would be uploaded with the rest: remove them with `rlfd-study render STUDY --prune`",
        ),
        (
            lone,
            "file(s) in videos/ of a video never finished (no MP4)",
            ", left by an interrupted run; the next `render` makes them again with the video "
            "(or `rlfd-study render STUDY --prune` removes them)",
        ),
        (
            outputs.review_files_in_videos(d),
            "review file(s) (contact sheets, scenes) in videos/",
            "; they show the condition and would be uploaded with the rest: "
            "`rlfd-study render STUDY` moves them to review/ (or move them there)",
        ),
        (
            outputs.leftovers(d),
            "temporary file(s) left by an interrupted run",
            "; the next `render` removes them (or delete them)",
        ),
    ]
    for files, what, advice in extra:
        if files:
            problems.append(Problem(outputs.summarize(files, what) + advice, str(d / "videos")))
    return done, problems
