"""Render a whole study: selection (``--only``, ``--shard``), resume, worker processes.

Resume: a stimulus is skipped when some manifest in the output directory (``stimuli.csv``
or a shard's ``stimuli.shard-I-of-N.csv``) has a row with its id and ``inputs_sha256``
whose file exists with the recorded sha256; ``force`` renders again.

Jobs: ``jobs > 1`` renders in that many processes from a *spawn* context (a MuJoCo/EGL
context must never be inherited through fork). On CPU, Mesa's llvmpipe already spreads
one render over every core, so the cores are divided between the workers through
``LP_NUM_THREADS`` (set in each worker before its GL context exists) instead of being
oversubscribed; on a GPU server, where rasterising is cheap and encoding and Python
dominate, more jobs than GPUs pay.

Shards: ``--shard I/N`` takes the I-th of every N stimuli in sorted-id order, a
deterministic share for a SLURM job array; each shard writes its own manifest, and the
shard that finds every stimulus of the study done merges them into ``stimuli.csv``.
"""
from __future__ import annotations

import fnmatch
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from rlfd_study.errors import InputError
from rlfd_study.study import manifest as mf
from rlfd_study.study.plan import Stimulus, plan_study


def parse_shard(text: str | None) -> tuple[int, int] | None:
    """``"2/4"`` -> ``(2, 4)`` (1-based)."""
    if text is None:
        return None
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", text)
    if not m or not (1 <= int(m.group(1)) <= int(m.group(2))):
        raise InputError(f"expected I/N with 1 <= I <= N, such as 1/4, got {text!r}", field="--shard")
    return int(m.group(1)), int(m.group(2))


def matches(stim: Stimulus, patterns: list[str]) -> bool:
    """True when a glob matches the id, phase, skill, mode or ``phase:skill:mode:delay``."""
    fields = (stim.stimulus_id, stim.phase, stim.skill, stim.mode, stim.key)
    return any(fnmatch.fnmatchcase(f, p) for p in patterns for f in fields)


def select(plan: list[Stimulus], *, only: str | None = None, shard: tuple[int, int] | None = None) -> list[Stimulus]:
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
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, cores // max(1, jobs))


def camera_name(cfg) -> str:
    cam = cfg.render.camera
    return cam if isinstance(cam, str) else "custom:" + json.dumps(cam.model_dump(mode="json"), sort_keys=True)


def shard_manifest(out: Path, shard: tuple[int, int] | None) -> Path:
    return out / (mf.MANIFEST if shard is None else f"stimuli.shard-{shard[0]}-of-{shard[1]}.csv")


def _all_rows(out: Path) -> list[dict]:
    from rlfd_study.study.skills import file_sha256

    rows = []
    for path in [out / mf.MANIFEST, *sorted(out.glob("stimuli.shard-*-of-*.csv"))]:
        if path.is_file():
            for r in mf.read_manifest(path):
                video = out / r["file"]
                r["_valid"] = video.is_file() and file_sha256(video) == r["sha256"]
                rows.append(r)
    return rows


def finished(out: Path, plan: list[Stimulus], rows: list[dict] | None = None) -> dict[str, dict]:
    """Stimulus id -> a manifest row that is still valid for it (same inputs, file intact)."""
    rows = _all_rows(out) if rows is None else rows
    want = {s.stimulus_id: s.inputs_sha256 for s in plan}
    done = {}
    for r in rows:
        if r.get("_valid") and want.get(r["stimulus_id"]) == r["inputs_sha256"]:
            done[r["stimulus_id"]] = r
    return done


def _row(cfg, stim: Stimulus, info, out: Path) -> dict:
    return {
        "stimulus_id": stim.stimulus_id, "file": os.path.relpath(Path(info.path).resolve(), out.resolve()),
        "sha256": info.sha256, "bytes": int(info.bytes), "frames": int(info.frames), "fps": float(info.fps),
        "width": int(info.width), "height": int(info.height), "duration_s": float(info.duration_s),
        "phase": stim.phase, "skill": stim.skill, "mode": stim.mode, "delay_s": float(stim.delay_s),
        "camera": camera_name(cfg), "seed": int(stim.seed), "inputs_sha256": stim.inputs_sha256,
    }


def render_one(cfg, stim: Stimulus, out: Path, progress: Callable[[int, int], None] | None = None) -> dict:
    """Render one stimulus to ``out/videos/<id>.mp4`` and return its manifest row."""
    from rlfd_study.render import pipeline

    (out / stim.file).parent.mkdir(parents=True, exist_ok=True)
    info = pipeline.render_stimulus(cfg, stim.skill, stim.mode, stim.delay_s, out / stim.file,
                                    seed=stim.seed, progress=progress)
    return _row(cfg, stim, info, out)


# -- worker processes ----------------------------------------------------------------------

_QUEUE = None


def _init_worker(threads: int, queue) -> None:
    """Runs first in each spawned worker: before any GL context exists."""
    global _QUEUE
    os.environ["LP_NUM_THREADS"] = str(threads)
    _QUEUE = queue


def _worker(cfg, stim: Stimulus, out: str) -> dict:
    def progress(done: int, total: int) -> None:
        if _QUEUE is not None and (done == total or done % 5 == 0):
            _QUEUE.put((stim.stimulus_id, done, total))

    return render_one(cfg, stim, Path(out), progress)


@dataclass
class RunSummary:
    planned: int
    selected: list[Stimulus]
    rendered: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[tuple[str, BaseException]] = field(default_factory=list)
    manifest: Path | None = None
    merged: Path | None = None  # stimuli.csv when the whole study is done
    missing: list[str] = field(default_factory=list)  # planned stimuli with no valid video yet


def _progress(enabled: bool):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), TimeRemainingColumn(), disable=not enabled, transient=False)


def render_study(cfg, out: str | os.PathLike[str], *, jobs: int = 1, shard: tuple[int, int] | None = None,
                 only: str | None = None, force: bool = False, show_progress: bool = True,
                 log: Callable[[str], None] = print) -> RunSummary:
    """Render every selected stimulus not yet done; write this run's manifest as each video
    finishes, and ``stimuli.csv`` once the whole study is done (merging shards)."""
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}", field="--jobs")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plan = plan_study(cfg)
    chosen = select(plan, only=only, shard=shard)
    if only and not chosen:
        raise InputError(f"--only {only!r} matches no stimulus (patterns match the id, phase, skill, mode "
                         "or phase:skill:mode:delay, e.g. 'boxing', 'main:*:AI:*')", field="--only")
    summary = RunSummary(len(plan), chosen, manifest=shard_manifest(out, shard))
    done = finished(out, plan)
    own = {r["stimulus_id"]: r for r in done.values()} if shard is None else {
        sid: r for sid, r in done.items() if sid in {s.stimulus_id for s in chosen}}
    todo = []
    for s in chosen:
        if s.stimulus_id in done and not force:
            summary.skipped.append(s.stimulus_id)
        else:
            todo.append(s)
    for s in {s.skill: s for s in chosen}.values():
        if s.stand_in:
            log(f"note: skill {s.skill!r} uses a stand-in clip: {s.label}")

    def save() -> None:
        mf.write_manifest(summary.manifest, list(own.values()))

    if todo:
        _run(cfg, todo, out, jobs, own, summary, save, show_progress)
    save()
    every = finished(out, plan)
    summary.missing = [s.stimulus_id for s in plan if s.stimulus_id not in every]
    if not summary.missing:
        mf.write_manifest(out / mf.MANIFEST, [every[s.stimulus_id] for s in plan])
        summary.merged = out / mf.MANIFEST
    if summary.failed:
        keys = {s.stimulus_id: s.key for s in plan}
        text = "; ".join(f"{sid} ({keys[sid]}): {exc}" for sid, exc in summary.failed)
        if all(isinstance(exc, InputError) for _, exc in summary.failed):
            raise InputError(f"{len(summary.failed)} stimuli failed (the others are in the manifest): {text}")
        raise RuntimeError(f"{len(summary.failed)} stimuli failed: {text}") from summary.failed[0][1]
    return summary


def _run(cfg, todo, out, jobs, own, summary, save, show_progress) -> None:
    total = len(todo)
    with _progress(show_progress) as bar:
        study_task = bar.add_task(f"study ({total} videos, {jobs} job{'s' if jobs > 1 else ''})", total=total)
        tasks: dict[str, int] = {}
        fractions: dict[str, float] = {}

        def video_progress(sid: str, done_frames: int, total_frames: int) -> None:
            if sid not in tasks:
                tasks[sid] = bar.add_task(f"  {sid}.mp4", total=total_frames)
            bar.update(tasks[sid], completed=done_frames, total=total_frames)
            fractions[sid] = done_frames / max(1, total_frames)
            bar.update(study_task, completed=len(summary.rendered) + len(summary.failed) + sum(fractions.values()))

        def finish(stim, row=None, error=None) -> None:
            sid = stim.stimulus_id
            fractions.pop(sid, None)
            if sid in tasks:
                bar.remove_task(tasks.pop(sid))
            if error is not None:
                summary.failed.append((sid, error))
            else:
                own[sid] = row
                summary.rendered.append(sid)
                save()
            bar.update(study_task, completed=len(summary.rendered) + len(summary.failed) + sum(fractions.values()))

        if jobs == 1:
            for stim in todo:
                try:
                    row = render_one(cfg, stim, out, lambda d, t, sid=stim.stimulus_id: video_progress(sid, d, t))
                except InputError as exc:
                    finish(stim, error=exc)
                    continue
                finish(stim, row)
            return
        import multiprocessing as mp
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
        from queue import Empty

        ctx = mp.get_context("spawn")
        with ctx.Manager() as manager:
            queue = manager.Queue()
            threads = threads_per_job(jobs)
            with ProcessPoolExecutor(max_workers=min(jobs, total), mp_context=ctx,
                                     initializer=_init_worker, initargs=(threads, queue)) as pool:
                futures = {pool.submit(_worker, cfg, stim, str(out)): stim for stim in todo}
                pending = set(futures)
                while pending:
                    ready, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                    while True:
                        try:
                            sid, d, t = queue.get_nowait()
                        except Empty:
                            break
                        if sid not in summary.rendered:
                            video_progress(sid, d, t)
                    for fut in ready:
                        stim = futures[fut]
                        try:
                            finish(stim, fut.result())
                        except Exception as exc:  # noqa: BLE001 - reported per stimulus below
                            finish(stim, error=exc)
