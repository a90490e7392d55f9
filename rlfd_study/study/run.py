"""Render a whole study: selection (``--only``, ``--shard``), resume, worker processes.

Resume: a stimulus is skipped when some manifest in the output directory (``stimuli.csv``
or a shard's ``stimuli.shard-I-of-N.csv``) has a row with its id and ``inputs_sha256``
whose file exists with the recorded sha256; ``force`` renders again.

Jobs: ``jobs > 1`` renders in that many processes from a *spawn* context (a MuJoCo/EGL
context must never be inherited through fork; :mod:`rlfd_study.study.workers`). On CPU, Mesa's llvmpipe already spreads
one render over every core, so the cores are divided between the workers through
``LP_NUM_THREADS`` (set in each worker before its GL context exists) instead of being
oversubscribed; on a GPU server, where rasterising is cheap and encoding and Python
dominate, more jobs than GPUs pay. ``jobs=None`` (``render`` without ``--jobs``) lets
:mod:`rlfd_study.study.job_count` choose: the usable cores, fewer when the available memory or
the videos to render are fewer.

Shards: ``--shard I/N`` takes the I-th of every N stimuli in sorted-id order, a
deterministic share for a SLURM job array; each shard writes its own manifest, and the
shard that finds every stimulus of the study done merges them into ``stimuli.csv``.

Faults: the output folder is proved writable first; one run per manifest at a time
(:mod:`rlfd_study.study.lock`; a second waits); the manifest is rewritten after every
finished video, merged with what is on disk; Ctrl-C, SIGTERM and SIGHUP stop every job
within seconds (:class:`~rlfd_study.interrupt.Interrupted` carries the run's summary) and
the next run renders only what was not finished; a killed run's temporary files are
removed by the next run that renders those stimuli and finds no other render live in the
folder (every render, sharded or not, holds the folder's temporary-files lock shared).

Shared videos: stimuli of two phases with the same content hash (the pilot's boxing I at 1.0 s
and the main study's) are rendered once and copied to each id (:mod:`rlfd_study.study.shared_videos`).

Progress: rich bars (each video's names its condition) on a terminal; with ``--no-progress``
or stdout to a file, a line as each video starts and ends (:mod:`rlfd_study.study.render_log`).
"""

from __future__ import annotations

import fnmatch
import functools
import os
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, cast

from rlfd_study.errors import InputError, UnwritableDiskError
from rlfd_study.fileio import check_output_dir
from rlfd_study.interrupt import Interrupted, raise_pending, stop_signals
from rlfd_study.study import manifest as mf
from rlfd_study.study import outputs
from rlfd_study.study.blinding import study_secret
from rlfd_study.study.job import copy_video, render_one
from rlfd_study.study.job_count import choose_jobs, usable_cores
from rlfd_study.study.lock import LOCK, output_lock, temporary_files_lock
from rlfd_study.study.participant_files import ParticipantFiles
from rlfd_study.study.plan import REVIEW_DIR, Stimulus, plan_study
from rlfd_study.study.render_log import StudyClock, condition
from rlfd_study.study.shared_videos import Sharing, share

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig


def parse_shard(text: str | None) -> tuple[int, int] | None:
    """``"2/4"`` -> ``(2, 4)`` (1-based)."""
    if text is None:
        return None
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", text)
    if not m or not (1 <= int(m.group(1)) <= int(m.group(2))):
        raise InputError(f"expected I/N with 1 <= I <= N, such as 1/4, got {text!r}", field="--shard")
    return int(m.group(1)), int(m.group(2))


def matches(stim: Stimulus, patterns: list[str]) -> bool:
    """True when a glob matches the id, phase, skill, mode, role or ``phase:skill:mode:delay``."""
    fields = (stim.stimulus_id, stim.phase, stim.skill, stim.mode, stim.role, stim.key)
    return any(fnmatch.fnmatchcase(f, p) for p in patterns for f in fields if f)


def select(
    plan: list[Stimulus], *, only: str | None = None, shard: tuple[int, int] | None = None
) -> list[Stimulus]:
    """The stimuli this run renders, in sorted-id order."""
    chosen = sorted(plan, key=lambda s: s.stimulus_id)
    if shard is not None:
        i, n = shard
        chosen = chosen[i - 1 :: n]
    if only:
        patterns = [p.strip() for p in only.split(",") if p.strip()]
        chosen = [s for s in chosen if matches(s, patterns)]
    return chosen


def threads_per_job(jobs: int, cores: int | None = None) -> int:
    """llvmpipe threads for each of ``jobs`` workers: the cores shared out, at least 1."""
    if cores is None:
        cores = usable_cores()
    return max(1, cores // max(1, jobs))


def shard_manifest(out: Path, shard: tuple[int, int] | None) -> Path:
    return out / (mf.MANIFEST if shard is None else f"stimuli.shard-{shard[0]}-of-{shard[1]}.csv")


def _manifests(out: Path) -> list[Path]:
    return [out / mf.MANIFEST, *sorted(out.glob("stimuli.shard-*-of-*.csv"))]


def _rows_of(path: Path, out: Path) -> list[dict]:
    from rlfd_study.study.skills import file_sha256

    rows = []
    if path.is_file():
        for r in mf.read_manifest(path):
            video = out / r["file"]
            r["_valid"] = video.is_file() and file_sha256(video) == r["sha256"]
            rows.append(r)
    return rows


def _all_rows(out: Path) -> list[dict]:
    return [r for path in _manifests(out) for r in _rows_of(path, out)]


def finished(out: Path, plan: list[Stimulus], rows: list[dict] | None = None) -> dict[str, dict]:
    """Stimulus id -> a manifest row that is still valid for it (same inputs, file intact)."""
    rows = _all_rows(out) if rows is None else rows
    want = {s.stimulus_id: s.inputs_sha256 for s in plan}
    done = {}
    for r in rows:
        if r.get("_valid") and want.get(r["stimulus_id"]) == r["inputs_sha256"]:
            done[r["stimulus_id"]] = r
    return done


@dataclass
class RunSummary:
    planned: int
    selected: list[Stimulus]
    rendered: list[str] = field(default_factory=list)
    #: (id, source id): made in this run as a copy of the same video under another phase's id
    shared: list[tuple[str, str]] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[tuple[str, BaseException]] = field(default_factory=list)
    manifest: Path | None = None
    merged: Path | None = None  # stimuli.csv when the whole study is done
    missing: list[str] = field(default_factory=list)  # planned stimuli with no valid video yet
    removed: list[Path] = field(default_factory=list)  # a killed run's temporary files, cleaned up
    orphans: dict[str, list[Path]] = field(default_factory=dict)  # videos the plan no longer has
    pruned: bool = False
    notes: list[str] = field(default_factory=list)

    @property
    def made(self) -> int:
        """Videos finished in this run: rendered, or copied from another phase's."""
        return len(self.rendered) + len(self.shared)

    def result_lines(self) -> list[str]:
        """What ``render`` prints when the run ends: counts, the manifest, what is left."""
        done = (
            f"all {self.planned} stimuli done: {self.merged}"
            if self.merged
            else f"{len(self.missing)} stimuli of the study are not rendered yet"
        )
        shared = f"shared {len(self.shared)} (the same video under each phase's id), " if self.shared else ""
        counts = (
            f"rendered {len(self.rendered)}, {shared}skipped {len(self.skipped)} finished, "
            f"of {len(self.selected)} selected ({self.planned} in the study); manifest {self.manifest}"
        )
        return [counts, done]

    def stop_line(self, exc: Interrupted) -> str:
        """The one line printed when a stop signal ended the run."""
        done = self.planned - len(self.missing)
        return (
            f"stopped by {exc.name}: kept {self.made} video(s) finished in this run "
            f"({done} of {self.planned} done, in {self.manifest}); nothing partial is left. "
            f"Run the same command again to render only the {len(self.missing)} not finished."
        )


def _progress(enabled: bool):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        disable=not enabled,
        transient=False,
    )


@dataclass(frozen=True)
class RunRequest:
    """The options of one ``render`` run (the ``render`` command's, by the same names)."""

    jobs: int | None = 1  # None: as many as the cores, the memory and the videos allow (job_count.py)
    shard: tuple[int, int] | None = None  # (I, N) of ``--shard I/N``
    only: str | None = None  # ``--only`` globs, comma-separated
    force: bool = False
    progress: bool = (
        True  # rich progress bars on a terminal (else, or when False: a line per video start and end)
    )
    log: Callable[[str], None] = print
    prune: bool = False
    wait: bool = True  # for another run that writes to the folder, else refuse at once
    #: the study's platform, whose per-participant files are checked for stale URLs (None: not checked)
    participants: ParticipantFiles | None = None


def render_study(
    cfg: StudyConfig, out: str | os.PathLike[str], request: RunRequest = RunRequest()
) -> RunSummary:
    """Render every selected stimulus not yet done; write this run's manifest as each video
    finishes, and ``stimuli.csv`` once the whole study is done (merging shards).

    Raises :class:`Interrupted` (with ``.summary``) on SIGINT/SIGTERM/SIGHUP, after
    every worker has stopped and every finished video is in the manifest."""
    req = request
    if req.jobs is not None and req.jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {req.jobs}", field="--jobs")
    out = check_output_dir(out)
    lock = LOCK if req.shard is None else f".rlfd-study.shard-{req.shard[0]}-of-{req.shard[1]}.lock"
    with stop_signals(), output_lock(out, name=lock, wait=req.wait, log=req.log, command="render"):
        return _render_locked(cfg, out, req)


def _render_locked(cfg: StudyConfig, out: Path, req: RunRequest) -> RunSummary:
    plan = plan_study(cfg, secret=study_secret(out))
    chosen = _chosen(plan, req)
    summary = RunSummary(len(plan), chosen, manifest=shard_manifest(out, req.shard))
    chosen_ids = {s.stimulus_id for s in chosen}
    with temporary_files_lock(out, lambda: _remove_leftovers(out, chosen_ids, summary, req.log)):
        return _render_chosen(cfg, out, req, plan, chosen, summary)


def _render_chosen(
    cfg: StudyConfig,
    out: Path,
    req: RunRequest,
    plan: list[Stimulus],
    chosen: list[Stimulus],
    summary: RunSummary,
) -> RunSummary:
    chosen_ids = {s.stimulus_id for s in chosen}
    moved = outputs.move_review_files(out)
    if moved:
        req.log(
            f"moved {outputs.summarize(moved, 'review file(s) (contact sheets, scenes)')} "
            f"from videos/ to {REVIEW_DIR}/: videos/ keeps only what is uploaded"
        )
    _report_stale(cfg, out, plan, summary, req.prune, req.log, req.participants)
    done = finished(out, plan)
    own = (
        {r["stimulus_id"]: r for r in done.values()}
        if req.shard is None
        else {sid: r for sid, r in done.items() if sid in chosen_ids}
    )
    todo = _todo(chosen, done, req.force, summary)
    _note_stand_ins(chosen, req.log)
    save = _Saver(out, plan, summary, own)
    sharing = share(todo, plan, {} if req.force else done)
    try:
        if todo:
            _run(cfg, sharing, out, _RunState(own, summary, save, sharing.twins), req)
    except Interrupted as exc:
        save()
        every = finished(out, plan)
        summary.missing = [s.stimulus_id for s in plan if s.stimulus_id not in every]
        exc.summary = summary
        raise
    except InputError as exc:
        if not isinstance(exc, UnwritableDiskError):
            raise
        save()
        raise InputError(
            f"{exc}\n(stopped: {summary.made} video(s) finished in this run are kept in "
            f"{summary.manifest}; run the same command again to render the rest)"
        ) from None
    save()
    _merge_when_complete(out, plan, summary, req)
    _raise_failures(plan, summary)
    return summary


def _chosen(plan: list[Stimulus], req: RunRequest) -> list[Stimulus]:
    """The stimuli ``--only`` and ``--shard`` select; a pattern that matches nothing is an error."""
    chosen = select(plan, only=req.only, shard=req.shard)
    if req.only and not chosen:
        raise InputError(
            f"--only {req.only!r} matches no stimulus (patterns match the id, phase, skill, mode, role "
            "or phase:skill:mode:delay, e.g. 'boxing', 'main:*:AI:*', 'instructor')",
            field="--only",
        )
    return chosen


def _remove_leftovers(out: Path, chosen_ids: set[str], summary: RunSummary, log) -> None:
    """Delete a killed run's temporary files of the chosen stimuli and of this manifest
    (called only while no other render into ``out`` is live: :func:`temporary_files_lock`)."""
    own_tmp = [
        p for p in out.glob(f".{cast(Path, summary.manifest).name}.*.tmp")
    ]  # this manifest's, under our lock
    for p in outputs.leftovers(out, chosen_ids) + own_tmp:  # a killed run's; we hold the lock for these ids
        p.unlink(missing_ok=True)
        summary.removed.append(p)
    if summary.removed:
        log(f"removed {outputs.summarize(summary.removed, 'temporary file(s) left by an interrupted run')}")


def _todo(chosen: list[Stimulus], done: dict[str, dict], force: bool, summary: RunSummary) -> list[Stimulus]:
    """The chosen stimuli still to render (all of them with ``force``); the rest count as skipped."""
    todo = []
    for s in chosen:
        if s.stimulus_id in done and not force:
            summary.skipped.append(s.stimulus_id)
        else:
            todo.append(s)
    return todo


def _note_stand_ins(chosen: list[Stimulus], log) -> None:
    for s in {s.skill: s for s in chosen}.values():
        if s.stand_in:
            log(f"note: skill {s.skill!r} uses a stand-in clip: {s.label}")


class _Saver:
    """Rewrites this run's manifest, merged with the rows on disk (still valid for this plan):
    never drop another run's work."""

    def __init__(self, out: Path, plan: list[Stimulus], summary: RunSummary, own: dict[str, dict]) -> None:
        self.out, self.plan, self.summary, self.own = out, plan, summary, own
        self.want = {s.stimulus_id: s.inputs_sha256 for s in plan}

    def __call__(self) -> None:
        manifest = cast(Path, self.summary.manifest)  # render_study names it before any save
        disk = finished(self.out, self.plan, _rows_of(manifest, self.out))
        rows = {**disk, **self.own}
        mf.write_manifest(
            manifest, [r for sid, r in rows.items() if self.want.get(sid) == r["inputs_sha256"]]
        )


def _merge_when_complete(out: Path, plan: list[Stimulus], summary: RunSummary, req: RunRequest) -> None:
    """Write ``stimuli.csv`` once every stimulus of the study is done (a shard merges under the lock)."""
    every = finished(out, plan)
    summary.missing = [s.stimulus_id for s in plan if s.stimulus_id not in every]
    if summary.missing:
        return
    rows = [every[s.stimulus_id] for s in plan]
    if req.shard is None:
        mf.write_manifest(out / mf.MANIFEST, rows)
    else:
        shard = req.shard
        with output_lock(
            out, wait=True, log=req.log, command=f"render --shard {shard[0]}/{shard[1]} (merge)"
        ):
            mf.write_manifest(out / mf.MANIFEST, rows)
    summary.merged = out / mf.MANIFEST


def _raise_failures(plan: list[Stimulus], summary: RunSummary) -> None:
    if not summary.failed:
        return
    keys = {s.stimulus_id: s.key for s in plan}
    text = "; ".join(f"{sid} ({keys[sid]}): {exc}" for sid, exc in summary.failed)
    if all(isinstance(exc, InputError) for _, exc in summary.failed):
        raise InputError(f"{len(summary.failed)} stimuli failed (the others are in the manifest): {text}")
    raise RuntimeError(f"{len(summary.failed)} stimuli failed: {text}") from summary.failed[0][1]


def _report_stale(
    cfg: StudyConfig,
    out: Path,
    plan: list[Stimulus],
    summary: RunSummary,
    prune: bool,
    log,
    participants: ParticipantFiles | None,
) -> None:
    """List (or with ``prune`` remove) videos the plan no longer has; warn about stale batches."""
    ids = {s.stimulus_id for s in plan}
    found = outputs.orphans(out, ids)
    summary.orphans = found
    if found:
        files = [p for ps in found.values() for p in ps]
        videos, lone = outputs.split_orphans(found)
        names = videos + [p.name for p in lone]  # an id with no MP4: its leftover files by name
        if prune:
            for p in files:
                p.unlink(missing_ok=True)
            summary.pruned = True
            log(
                f"removed {outputs.summarize(names, 'video(s) the study no longer has')} (with their posters)"
            )
        else:
            log(
                f"warning: videos/ holds {outputs.summarize(names, 'video(s) the study no longer has')}; "
                "they would be uploaded with the rest: remove them with `render --prune`"
            )
    if participants is None:
        return
    for line in outputs.batch_problems(out, ids, participants, cfg.source):
        summary.notes.append(line)
        log(f"warning: {line}")


@dataclass
class _RunState:
    """What a run updates as videos finish: its own manifest rows, the summary, the saver."""

    own: dict[str, dict]
    summary: RunSummary
    save: Callable[[], None]
    #: source id -> the stimuli copied from it when it is rendered (shared_videos.Sharing.twins)
    twins: dict[str, list[Stimulus]] = field(default_factory=dict)


def _bars_shown(req: RunRequest) -> bool:
    """Rich bars only on a terminal: a log file gets a line as each video starts and ends."""
    return req.progress and sys.stdout.isatty()


def _expected_frames(cfg: StudyConfig) -> int | None:
    """Every video's frames when the study fixes the length (``render.seconds``), else None."""
    seconds = cfg.render.seconds
    if seconds is None:
        return None
    return int(round(seconds * float(cfg.render.fps)))


def _copy(cfg: StudyConfig, out: Path, state: _RunState, source_row: dict, twin: Stimulus, log) -> None:
    """Make ``twin`` as a copy of the finished video of ``source_row`` and record it."""
    summary = state.summary
    try:
        row = copy_video(cfg, source_row, twin, out)
    except InputError as exc:
        summary.failed.append((twin.stimulus_id, exc))
        if isinstance(exc, UnwritableDiskError):
            raise
        return
    state.own[twin.stimulus_id] = row
    summary.shared.append((twin.stimulus_id, source_row["stimulus_id"]))
    state.save()
    log(
        f"shared: {condition(twin)} is the {source_row['phase']} phase's video (every input the same "
        f"but the phase): {twin.stimulus_id}.mp4 copied from {source_row['stimulus_id']}.mp4"
    )
    sys.stdout.flush()


def _run(cfg: StudyConfig, sharing: Sharing, out: Path, state: _RunState, req: RunRequest) -> None:
    for twin, row in sharing.from_finished:
        _copy(cfg, out, state, row, twin, req.log)
    todo = sharing.render
    if not todo:
        return
    jobs = req.jobs
    if jobs is None:
        choice = choose_jobs(len(todo))
        req.log(choice.reason)
        jobs = choice.jobs
    shown = _bars_shown(req)
    clock = StudyClock(todo, float(cfg.render.fps), _expected_frames(cfg))
    with _progress(shown) as bar:
        bars = _Bars(
            bar,
            state,
            jobs,
            clock,
            None if shown else req.log,
            lambda row, twin: _copy(cfg, out, state, row, twin, req.log),
        )
        if jobs == 1:
            for stim in todo:
                bars.start(stim)
                try:
                    row = render_one(cfg, stim, out, functools.partial(bars.video_progress, stim.stimulus_id))
                except InputError as exc:
                    bars.finish(stim, error=exc)
                    continue
                bars.finish(stim, row)
                raise_pending()  # a stop that came while the video was being finished
            return
        from rlfd_study.study.workers import Callbacks, run_parallel

        callbacks = Callbacks(
            on_progress=bars.video_progress,
            on_done=lambda s, row: bars.finish(s, row),
            on_error=lambda s, exc: bars.finish(s, error=exc),
            on_start=bars.start,
        )
        run_parallel(
            cfg, todo, out, jobs=min(jobs, len(todo)), threads=threads_per_job(jobs), callbacks=callbacks
        )


def _bar_label(stim: Stimulus) -> str:
    """A video's bar: its condition, then its blinded id (the researcher's terminal is private)."""
    return f"  {condition(stim)}  {stim.stimulus_id}.mp4"


class _Bars:
    """The study's progress bar and one bar per video being rendered; without bars, a line
    per video start and end through ``lines`` (flushed at once)."""

    def __init__(self, bar, state: _RunState, jobs: int, clock: StudyClock, lines, copy) -> None:
        self.bar, self.state, self.clock, self.lines, self.copy = bar, state, clock, lines, copy
        total = len(clock.todo)
        self.study_task = bar.add_task(
            f"study ({total} videos, {jobs} job{'s' if jobs > 1 else ''})", total=total
        )
        self.by_id = {s.stimulus_id: s for s in clock.todo}
        self.tasks: dict[str, int] = {}
        self.fractions: dict[str, float] = {}
        self.t0 = time.monotonic()
        self.started: dict[str, float] = {}

    def _say(self, event: str, stim: Stimulus, video_s: float | None = None) -> None:
        if self.lines is None:
            return
        self.lines(self.clock.line(event, stim, study_s=time.monotonic() - self.t0, video_s=video_s))
        sys.stdout.flush()

    def _update_study(self) -> None:
        summary = self.state.summary
        self.bar.update(
            self.study_task,
            completed=len(summary.rendered) + len(summary.failed) + sum(self.fractions.values()),
        )

    def start(self, stim: Stimulus) -> None:
        self.started[stim.stimulus_id] = time.monotonic()
        self._say("start", stim)

    def video_progress(self, sid: str, done_frames: int, total_frames: int) -> None:
        if sid in self.state.summary.rendered:
            return
        self.clock.total[sid] = total_frames
        self.clock.done[sid] = done_frames
        if sid not in self.tasks:
            self.tasks[sid] = self.bar.add_task(_bar_label(self.by_id[sid]), total=total_frames)
        self.bar.update(self.tasks[sid], completed=done_frames, total=total_frames)
        self.fractions[sid] = done_frames / max(1, total_frames)
        self._update_study()

    def finish(self, stim, row=None, error=None) -> None:
        sid = stim.stimulus_id
        self.fractions.pop(sid, None)
        if sid in self.tasks:
            self.bar.remove_task(self.tasks.pop(sid))
        summary = self.state.summary
        self.clock.ended.append(sid)
        video_s = time.monotonic() - self.started.get(sid, self.t0)
        if error is not None:
            summary.failed.append((sid, error))
            self._say("failed", stim, video_s)
            if isinstance(error, UnwritableDiskError):  # a full or read-only disk: every next video fails too
                raise error
        else:
            self.clock.total[sid] = self.clock.done[sid] = int(row["frames"])
            self.state.own[sid] = row
            summary.rendered.append(sid)
            self.state.save()
            self._say("end", stim, video_s)
            for twin in self.state.twins.get(sid, []):
                self.copy(row, twin)
        self._update_study()
