"""``rlfd-study mocap info|positions|fetch``: inspect a clip, export its position form, download clips."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal, Optional, cast

import numpy as np
import typer

from rlfd_study.choices import UpAxis
from rlfd_study.cliutil import OUTPUT_METAVAR, App, OutAlias, example, output_file
from rlfd_study.errors import InputError

if TYPE_CHECKING:
    from rlfd_study.mocap.motion import Motion, Skeleton

app = App(
    help="MoCap clips: inspect (info), export joint positions (positions), download (fetch).",
    epilog=example("rlfd-study mocap info 13_17", "rlfd-study mocap fetch --clip 13_17"),
)

FirstFrame = Literal["auto", "keep", "drop"]
_ASF = Annotated[
    Optional[Path],
    typer.Option("--asf", help="ASF skeleton of an AMC file (default: <subject>.asf beside it)"),
]
_SCALE = Annotated[
    Optional[str],
    typer.Option(
        "--scale",
        help="BVH length unit: meters per file unit or m|dm|cm|mm|in|cmu (default: from the stature)",
    ),
]
_UP = Annotated[
    Optional[UpAxis],
    typer.Option(
        "--up", case_sensitive=False, help="BVH up axis (default: detected, head above hips, feet below)"
    ),
]
_FIRST = Annotated[
    FirstFrame,
    typer.Option(
        "--first-frame",
        case_sensitive=False,
        help="BVH first frame: auto (dropped only when a rest pose far from the motion), keep, drop",
    ),
]
#: --first-frame -> load_motion(drop_tpose=...): None = decide from the file
_DROP_TPOSE: dict[str, bool | None] = {"auto": None, "keep": False, "drop": True}


def _scale(text: str | None) -> float | str | None:
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return text


def _mocap_dir() -> Path:
    """Where ``mocap fetch`` puts clips by default: $RLFD_MOCAP_DIR, else ``mocap/``."""
    return Path(os.environ.get("RLFD_MOCAP_DIR") or "mocap")


def _find(file: Path, what: str) -> Path:
    """``file``, or the file of that name in the MoCap directory when ``file`` is not
    there (a fetched clip: ``mocap/13_17.amc`` with RLFD_MOCAP_DIR set); says so on stderr.
    A catalog trial id (``13_17``) names its clip's motion file."""
    if file.is_file():
        return file
    d = _mocap_dir()
    cand = d / file.name
    if not file.suffix and file.name == str(file):
        try:
            from rlfd_study.data import CATALOG
            from rlfd_study.mocap.catalog import load_catalog

            cat = load_catalog(CATALOG)
        except (InputError, OSError):
            cat = None
        if cat is not None and file.name in cat.clips:
            motion, _ = cat.clips[file.name].resolve(d)
            typer.echo(f"note: trial {file.name} -> {motion}", err=True)
            return motion
    if cand.is_file() and cand.resolve() != file.resolve():
        typer.echo(f"note: {what} {file} not found; using {cand} (the MoCap directory)", err=True)
        return cand
    return file


def _load(
    file: Path,
    asf: Path | None,
    scale: str | None,
    up: UpAxis | None = None,
    first: FirstFrame = "auto",
):
    from rlfd_study.mocap.load import load_motion

    file = _find(file, "motion file")
    if asf is not None:
        asf = _find(asf, "ASF")
    return load_motion(file, asf, scale=_scale(scale), up=up, drop_tpose=_DROP_TPOSE[first])


@app.command(
    epilog=example(
        "rlfd-study mocap info 13_17                 # a catalog trial, found in the MoCap directory",
        "rlfd-study mocap info my_clip.bvh --json    # your own BVH",
    )
)
def info(
    file: Annotated[
        Path, typer.Argument(metavar="FILE", help="motion file: .amc (with its ASF), .asf or .bvh")
    ],
    asf: _ASF = None,
    scale: _SCALE = None,
    up: _UP = None,
    first_frame: _FIRST = "auto",
    as_json: Annotated[bool, typer.Option("--json", help="print JSON instead of a table")] = False,
) -> None:
    """Joints, frame count, frame rate, duration, bounding box and bone lengths of a clip,
    and how the reader decided naming, unit, up axis, rest pose and first frame."""
    motion = _load(file, asf, scale, up, first_frame)
    out = _info(motion, file)
    if as_json:
        typer.echo(json.dumps(out, indent=2))
        return
    _print_info(out, motion)


def _joint_rows(sk: Skeleton) -> list[dict]:
    """Each file joint with its CMU bone (if any) and the nearest ancestor that is a joint."""
    canonical_of = {j: n for n, j in sorted(sk.canonical_points.items(), key=lambda kv: -kv[1])}
    point_of = {j: n for n, j in sk.points.items()}

    def same_point(p: int) -> int | None:
        """``p`` or a sibling at the same place (ASF: bones starting at one point)."""
        if p in point_of:
            return p
        for q in np.flatnonzero(sk.parents == sk.parents[p]):
            if int(q) in point_of and np.allclose(sk.offsets[q], sk.offsets[p]):
                return int(q)
        return None

    def parent_point(j: int) -> str | None:
        p = int(sk.parents[j])
        while p >= 0 and same_point(p) is None:
            p = int(sk.parents[p])
        return None if p < 0 else point_of[cast(int, same_point(p))]  # the loop stopped at a point

    return [
        {"name": n, "canonical": canonical_of.get(j), "parent": parent_point(j)}
        for n, j in sorted(sk.points.items(), key=lambda kv: kv[1])
    ]


def _info(motion: Motion, file: Path) -> dict:
    """What ``mocap info --json`` prints."""
    from rlfd_study.mocap.motion import ReadNotes

    sk = motion.skeleton
    pos, _ = motion.forward_kinematics()
    lo, hi = pos.reshape(-1, 3).min(axis=0), pos.reshape(-1, 3).max(axis=0)
    notes = motion.notes or ReadNotes()
    return {
        "file": motion.source or str(file),
        "naming": notes.naming,
        "reading": notes.as_dict(),
        "name_collisions": sk.collisions(),
        "frames": motion.n_frames,
        "fps": motion.fps,
        "duration_s": motion.duration,
        "joints": _joint_rows(sk),
        "bounding_box_m": {"min": [round(float(v), 4) for v in lo], "max": [round(float(v), 4) for v in hi]},
        "bone_lengths_m": {k: round(v, 4) for k, v in sk.bone_lengths().items()},
    }


def _print_info(out: dict, motion: Motion) -> None:
    """``mocap info`` as text: the reader's decisions, then the joint table."""
    from rich.console import Console
    from rich.table import Table

    from rlfd_study.mocap.motion import ReadNotes

    notes = motion.notes or ReadNotes()
    console = Console(highlight=False)
    detail = f" ({notes.naming_detail})" if notes.naming_detail else ""
    console.print(f"[bold]{out['file']}[/bold]  naming: {out['naming']}" + detail)
    console.print(f"unit: {notes.unit} ({notes.scale_m:.6g} m per file unit): {notes.unit_reason}")
    console.print(f"axes: {notes.axes_reason}")
    console.print(f"rest pose: {notes.rest}: {notes.rest_reason}")
    console.print(f"first frame: {notes.first_frame}")
    console.print(f"first-frame height: {notes.height_m:.3f} m (z up)")
    unmapped = ", ".join(notes.unmapped) or "none"
    console.print(
        f"canonical joints with no joint of their own (placed at the nearest mapped joint): {unmapped}"
    )
    if out["name_collisions"]:
        console.print(
            f"file names that are also CMU names of another point (file view keeps the file's joint, "
            f"configs get the CMU point): {', '.join(out['name_collisions'])}"
        )
    console.print(f"frames: {motion.n_frames}  fps: {motion.fps:g}  duration: {motion.duration:.3f} s")
    console.print(
        f"bounding box (m, z up): min {out['bounding_box_m']['min']}  max {out['bounding_box_m']['max']}"
    )
    table = Table("joint", "canonical (CMU bone)", "parent", "bone length (m)")
    for jt in out["joints"]:
        table.add_row(
            jt["name"], jt["canonical"] or "", jt["parent"] or "", f"{out['bone_lengths_m'][jt['name']]:.4f}"
        )
    console.print(table)


@app.command(
    epilog=example("rlfd-study mocap positions 13_17 --fps 30 --start 2 --end 12 --output positions.csv")
)
def positions(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="motion file: .amc (with its ASF) or .bvh")],
    output: Annotated[
        Optional[Path],
        typer.Option("--output", "-o", metavar=OUTPUT_METAVAR, help="CSV to write (required; atomically)"),
    ] = None,
    out: OutAlias = None,
    asf: _ASF = None,
    fps: Annotated[
        str, typer.Option("--fps", help="output frame rate, or 'source' for the file's own rate")
    ] = "30",
    start: Annotated[Optional[float], typer.Option("--start", help="first second (inclusive)")] = None,
    end: Annotated[Optional[float], typer.Option("--end", help="last second (exclusive)")] = None,
    canonical: Annotated[
        bool, typer.Option("--canonical", help="name columns by CMU bone instead of the file's names")
    ] = False,
    scale: _SCALE = None,
    up: _UP = None,
    first_frame: _FIRST = "auto",
) -> None:
    """The position form as CSV: frame,time_s,<joint>_x,<joint>_y,<joint>_z,... (meters, z up)."""
    out = output_file(output, out, example="positions.csv")
    motion = _load(file, asf, scale, up, first_frame)
    if motion.rescale_note:
        typer.echo(motion.rescale_note, err=True)
    motion, t0 = _cut_and_resample(motion, start, end, fps)
    names, pos = _joint_positions(motion, canonical)
    times = t0 + np.arange(motion.n_frames) / motion.fps
    header = ["frame", "time_s"] + [f"{n}_{a}" for n in names for a in "xyz"]
    data = np.column_stack([np.arange(motion.n_frames), times, pos.reshape(motion.n_frames, -1)])
    _write_csv(out, header, data)
    typer.echo(f"wrote {out}: {motion.n_frames} frames at {motion.fps:g} fps, {len(names)} joints")


def _cut_and_resample(motion, start: float | None, end: float | None, fps: str):
    """The clip between ``--start`` and ``--end`` at ``--fps``, and the source time of its
    first frame: the clip starts at its first kept frame (at or after --start), not at
    --start itself."""
    if start is not None and start < 0:
        raise InputError(f"--start must be >= 0, got {start}", field="--start")
    t0 = 0.0 if start is None else max(motion.frame_at(start), 0) / motion.fps
    if start is not None or end is not None:
        motion = motion.clip_seconds(start, end)
    if fps.strip().lower() != "source":
        try:
            rate = float(fps)
        except ValueError:
            raise InputError(f"expected a frame rate or 'source', got {fps!r}", field="--fps") from None
        motion = motion.resample(rate)
    return motion, t0


def _joint_positions(motion: Motion, canonical: bool) -> tuple[list[str], np.ndarray]:
    """Every joint's name (the file's, or its CMU bone with ``canonical``) in node order
    and its positions (T, J, 3)."""
    sk = motion.skeleton
    table = sk.canonical_points if canonical else sk.points
    names = sorted(table, key=lambda n: table[n])
    return motion.positions(names, view="canonical" if canonical else "file")


def _write_csv(out: Path, header: list[str], data: np.ndarray) -> None:
    """The table as CSV (frame as an integer, the rest to 6 decimals), written atomically."""
    from rlfd_study.fileio import atomic_path

    with atomic_path(out) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(header) + "\n")
        fmt = ["%d", "%.6f"] + ["%.6f"] * (data.shape[1] - 2)
        np.savetxt(fh, data, fmt=fmt, delimiter=",")


@app.command(
    epilog=example(
        "rlfd-study mocap fetch                      # every clip of the bundled catalog, into $RLFD_MOCAP_DIR",
        "rlfd-study mocap fetch --clip 13_17 --dest /tmp/mocap",
    )
)
def fetch(
    catalog: Annotated[
        Optional[Path],
        typer.Option(
            "--catalog", help="clip catalog (default: the bundled catalog of the paper's CMU trials)"
        ),
    ] = None,
    base_url: Annotated[
        Optional[str],
        typer.Option("--base-url", help="mirror (http:// or file://); default: mocap.cs.cmu.edu"),
    ] = None,
    dest: Annotated[
        Optional[Path],
        typer.Option(
            "--dest",
            help="where to put the files (default: $RLFD_MOCAP_DIR, else "
            "the catalog's folder; for the bundled catalog mocap/)",
        ),
    ] = None,
    clip: Annotated[
        Optional[list[str]],
        typer.Option("--clip", metavar="TRIAL", help="only this trial (repeatable), e.g. 13_17"),
    ] = None,
) -> None:
    """Download the catalog's clips, verify each sha256, skip what is already there; end with
    the clips present, those missing and what to do next (also offline)."""
    from rich.console import Console
    from rich.progress import BarColumn, DownloadColumn, Progress, TaskID, TextColumn, TransferSpeedColumn

    from rlfd_study.data import CATALOG
    from rlfd_study.mocap.catalog import LOCK_NAME, load_catalog
    from rlfd_study.mocap.fetch import fetch as do_fetch
    from rlfd_study.mocap.fetch import status_lines

    target = dest or (_mocap_dir() if catalog is None or os.environ.get("RLFD_MOCAP_DIR") else catalog.parent)
    # the bundled catalog sits in the installed package: its lock goes beside the clips
    cat = load_catalog(CATALOG, lock=target / LOCK_NAME) if catalog is None else load_catalog(catalog)
    console = Console(stderr=True)
    tasks: dict[str, TaskID] = {}
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        DownloadColumn(),
        TransferSpeedColumn(),
        console=console,
        transient=True,
    ) as bar:

        def progress(name: str, done: int, total: int | None) -> None:
            if name not in tasks:
                tasks[name] = bar.add_task(name, total=total)
            bar.update(tasks[name], completed=done)

        report = do_fetch(cat, target, base_url, clips=clip or None, progress=progress)
    for name in report.downloaded:
        typer.echo(f"downloaded {name}")
    for name in report.skipped:
        typer.echo(f"present   {name} (verified)")
    for name in report.recorded:
        typer.echo(f"recorded  {name} checksum in {cat.lock_path}")
    for name in report.unavailable:
        typer.echo(f"skipped   {name} (not available from this source; its clip uses an alternative)")
    typer.echo(f"{len(report.downloaded)} downloaded, {len(report.skipped)} already present, into {target}")
    for line in status_lines(cat, clip or list(cat.clips), target):
        typer.echo(line)
    typer.echo(cat.attribution)
