"""Worker processes for ``render --jobs N`` that stop when told and die with their parent.

Each worker is a *spawned* process (a MuJoCo/EGL context must never be inherited through
fork) talking to the parent over its own pipe: the parent hands it one stimulus at a time
and it answers with progress, then the finished manifest row (or the error). Because a
row is sent whole before the worker takes the next task, the parent knows at every moment
which stimuli are finished and which worker renders what.

Stopping: workers ignore SIGINT and SIGHUP (a Ctrl-C reaches the whole process group; the
parent decides), and on SIGTERM abort the video being encoded (its temporary file is
deleted) and exit. The parent sends SIGTERM on its own interruption and kills a worker
that has not exited after :data:`GRACE_S`. A worker also stops when the parent dies: the
kernel sends it SIGTERM (``prctl(PR_SET_PDEATHSIG)`` on Linux), a watcher thread notices
the change of parent elsewhere, and an idle worker sees its pipe close.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig

GRACE_S = 3.0  # how long a worker may take to abort its video before it is killed

# -- inside a worker -----------------------------------------------------------------------

_STATE = {"busy": False, "sending": False, "stop": False, "aborting": False}


def _die_with_parent(parent_pid: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before the death signal was armed
        os._exit(143)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent_pid:
                os.kill(os.getpid(), signal.SIGTERM)
                return

    threading.Thread(target=watch, name="parent watch", daemon=True).start()


def _on_sigterm(signum, frame) -> None:
    from rlfd_study import interrupt
    from rlfd_study.interrupt import Interrupted

    if _STATE["aborting"]:
        return  # a second SIGTERM (the death signal, then the parent watch) waits for the clean-up
    if _STATE["sending"] or interrupt.holding():
        _STATE["stop"] = True  # finish the message (or the video's last step) first
        return
    if _STATE["busy"]:
        _STATE["busy"] = False
        _STATE["aborting"] = True
        raise Interrupted(signum)  # aborts the render: VideoWriter deletes its temporary file
    os._exit(128 + signum)


def _send(conn, msg) -> None:
    from rlfd_study.interrupt import Interrupted

    _STATE["sending"] = True
    try:
        conn.send(msg)
    finally:
        _STATE["sending"] = False
    if _STATE["stop"]:
        if _STATE["busy"]:
            _STATE["busy"] = False
            _STATE["aborting"] = True
            raise Interrupted(signal.SIGTERM)
        os._exit(143)


def worker_main(conn, threads: int, parent_pid: int) -> None:
    """Entry point of a spawned worker: set up, then render tasks until told to stop."""
    os.environ["LP_NUM_THREADS"] = str(threads)  # before any GL context exists
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)
    _die_with_parent(parent_pid)
    from rlfd_study.errors import InputError, UnwritableDiskError
    from rlfd_study.interrupt import Interrupted
    from rlfd_study.study.job import render_one

    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            os._exit(0)
        if task is None:
            os._exit(0)
        cfg, stim, out = task
        sid = stim.stimulus_id

        def progress(done: int, total: int, sid: str = sid) -> None:
            if done == total or done % 5 == 0:
                _send(conn, ("progress", sid, done, total))

        _STATE["busy"] = True
        try:
            row = render_one(cfg, stim, Path(out), progress)
        except Interrupted:
            os._exit(143)
        except InputError as exc:
            _STATE["busy"] = False
            _send(conn, ("error", sid, "stop" if isinstance(exc, UnwritableDiskError) else "input", str(exc)))
            continue
        except Exception as exc:  # reported to the parent for this stimulus
            _STATE["busy"] = False
            _send(conn, ("error", sid, "crash", f"{exc!r}\n{traceback.format_exc()}"))
            continue
        _STATE["busy"] = False
        _send(conn, ("done", sid, row))  # exits here when a stop came during the video's last step


# -- in the parent -------------------------------------------------------------------------


class WorkerFailed(RuntimeError):
    """A stimulus failed in a worker with an unexpected error (its traceback is the message)."""


@dataclass
class _Worker:
    proc: Any
    conn: Any
    task: Any = None  # the Stimulus it renders, None when idle


def part_files(out: Path, stimulus_id: str, pid: int | None = None) -> list[Path]:
    """Temporary files of a stimulus beside its video (of one process when ``pid`` is given)."""
    videos = out / "videos"
    if not videos.is_dir():
        return []
    pattern = f".{stimulus_id}.{pid}.part.mp4" if pid is not None else f".{stimulus_id}.*.part.mp4"
    found = list(videos.glob(pattern))
    if pid is None:
        found += list(videos.glob(f".{stimulus_id}.*.tmp"))
    return sorted(found)


@dataclass(frozen=True)
class Callbacks:
    """What the parent does with a worker's messages (all run in the parent)."""

    on_progress: Callable[[str, int, int], None]
    on_done: Callable[[Any, dict], None]
    on_error: Callable[[Any, BaseException], None]
    on_start: Callable[[Any], None] | None = None  # a worker was handed the stimulus


def run_parallel(
    cfg: StudyConfig, todo: list, out: Path, *, jobs: int, threads: int, callbacks: Callbacks
) -> None:
    """Render ``todo`` in ``jobs`` workers; the callbacks run in the parent. Whatever ends
    this (finished, an exception, :class:`Interrupted`), no worker outlives it and no
    temporary file of an aborted video is left."""
    pool = _Pool(cfg, todo, out, threads, callbacks)
    try:
        for _ in range(min(jobs, len(pool.queue))):
            pool.give(pool.start())
        while pool.busy():
            pool.serve_once()
    finally:
        _stop(pool.workers, out, pool.drain)


class _Pool:
    """The parent's side: which worker renders what, and what each message means."""

    def __init__(self, cfg: StudyConfig, todo: list, out: Path, threads: int, callbacks: Callbacks) -> None:
        import multiprocessing as mp

        self.ctx = mp.get_context("spawn")
        self.cfg, self.out, self.threads, self.callbacks = cfg, out, threads, callbacks
        self.queue = list(todo)
        self.workers: list[_Worker] = []
        self.by_id = {s.stimulus_id: s for s in todo}

    def start(self) -> _Worker:
        parent, child = self.ctx.Pipe(duplex=True)
        proc = self.ctx.Process(
            target=worker_main,
            args=(child, self.threads, os.getpid()),
            daemon=True,
            name="rlfd-study render worker",
        )
        proc.start()
        child.close()
        w = _Worker(proc, parent)
        self.workers.append(w)
        return w

    def give(self, w: _Worker) -> None:
        if self.queue:
            w.task = self.queue.pop(0)
            w.conn.send((self.cfg, w.task, str(self.out)))
            if self.callbacks.on_start is not None:
                self.callbacks.on_start(w.task)
        else:
            w.task = None

    def busy(self) -> bool:
        return any(w.task is not None for w in self.workers)

    def handle(self, w: _Worker, msg) -> None:
        from rlfd_study.errors import InputError, UnwritableDiskError

        kind, sid = msg[0], msg[1]
        if kind == "progress":
            self.callbacks.on_progress(sid, msg[2], msg[3])
            return
        stim = self.by_id[sid]
        w.task = None
        if kind == "done":
            self.callbacks.on_done(stim, msg[2])
        else:
            error = {"input": InputError, "stop": UnwritableDiskError}.get(msg[2], WorkerFailed)
            exc = error(msg[3])
            self.callbacks.on_error(stim, exc)

    def drain(self, w: _Worker) -> None:
        """Read every whole message still in the pipe (a row sent just before a stop counts)."""
        try:
            while w.conn.poll():
                self.handle(w, w.conn.recv())
        except (EOFError, OSError):
            pass

    def serve_once(self) -> None:
        """Wait up to half a second, then answer every busy worker that spoke or died."""
        from multiprocessing.connection import wait

        busy = [w for w in self.workers if w.task is not None]
        ready = wait([w.conn for w in busy] + [w.proc.sentinel for w in busy], timeout=0.5)
        for w in list(self.workers):
            if w.task is None:
                continue
            if w.conn in ready and self._receive(w):
                continue
            if w.proc.sentinel in ready or not w.proc.is_alive():
                self._reap(w)

    def _receive(self, w: _Worker) -> bool:
        """Handle one message; False when the pipe was closed (or gave nothing) instead."""
        try:
            msg = w.conn.recv()
        except (EOFError, OSError):
            msg = None
        if msg is None:
            return False
        self.handle(w, msg)
        if w.task is None:
            self.give(w)
        return True

    def _reap(self, w: _Worker) -> None:
        """A worker died: its stimulus fails, its temporary files go, a fresh worker takes over."""
        self.drain(w)
        if w.task is None:
            return
        w.proc.join(1.0)
        stim, w.task = w.task, None
        for p in part_files(self.out, stim.stimulus_id, w.proc.pid):
            p.unlink(missing_ok=True)
        self.callbacks.on_error(
            stim,
            WorkerFailed(
                f"the worker process died (exit code {w.proc.exitcode}); it may have run out of memory"
            ),
        )
        self.workers.remove(w)
        if self.queue:
            self.give(self.start())


def _stop(workers: list[_Worker], out: Path, drain) -> None:
    """Tell idle workers to exit, SIGTERM busy ones, kill what is left after the grace."""
    for w in workers:
        try:
            if w.task is None:
                w.conn.send(None)
            elif w.proc.is_alive():
                os.kill(w.proc.pid, signal.SIGTERM)
        except (OSError, ValueError):
            pass
    deadline = time.monotonic() + GRACE_S
    for w in workers:
        w.proc.join(max(0.0, deadline - time.monotonic()))
        if w.proc.is_alive():
            w.proc.kill()
            w.proc.join(1.0)
        drain(w)
        if w.task is not None:
            for p in part_files(out, w.task.stimulus_id, w.proc.pid):
                p.unlink(missing_ok=True)
        try:
            w.conn.close()
        except OSError:
            pass
    _stop_tracker()


def _stop_tracker() -> None:
    """Reap multiprocessing's resource tracker (started with the first spawned worker): left
    running it only exits with this process, as a zombie where init does not reap quickly."""
    try:
        from multiprocessing import resource_tracker

        stop = getattr(resource_tracker._resource_tracker, "_stop", None)
        if stop is not None:
            stop()
    except Exception:  # best effort, private API
        pass
