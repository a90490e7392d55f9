"""Clean stops: Ctrl-C (SIGINT), SIGTERM (a scheduler, ``kill``) and SIGHUP (a closed
terminal) all raise :class:`Interrupted` in the main thread, so ``with`` blocks abort their
work (a :class:`~rlfd_study.render.video.VideoWriter` deletes its temporary file) and
the command exits with the shell's code for that signal (130, 143, 129).

Only the first signal interrupts: later ones are noted and ignored while the clean-up
runs (it is short and bounded), so a second Ctrl-C never leaves a half-cleaned state.

:func:`deferred` marks a short step that must finish whole (a video's poster, contact
sheet and final rename): a signal arriving inside is held, and :func:`raise_pending`
raises it where the finished work has been recorded.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from typing import Any

STOP_SIGNALS = tuple(
    s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM", "SIGHUP")) if s is not None
)


class Interrupted(KeyboardInterrupt):
    """A stop signal arrived; ``exit_code`` is what the command should exit with."""

    summary: Any = None  # what a stopped render run had done (set by rlfd_study.study.run)

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        super().__init__(signal.Signals(self.signum).name)

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


_critical = [0]
_pending: list[int] = []


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold stop signals for the block (keep it short: the clean-up waits for it)."""
    _critical[0] += 1
    try:
        yield
    finally:
        _critical[0] -= 1


def holding() -> bool:
    """True inside :func:`deferred` (signal handlers then call :func:`hold`)."""
    return _critical[0] > 0


def hold(signum: int) -> None:
    _pending.append(int(signum))


def pending() -> int | None:
    return _pending[0] if _pending else None


def raise_pending() -> None:
    """Raise the signal held by :func:`deferred`, if one was (outside any deferred block)."""
    if _pending and not holding():
        signum = _pending[0]
        _pending.clear()
        raise Interrupted(signum)


@contextlib.contextmanager
def stop_signals() -> Iterator[None]:
    """Turn SIGINT/SIGTERM/SIGHUP into :class:`Interrupted` (the first one) inside the block.

    A no-op outside the main thread (Python delivers signals only there)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired: list[int] = []

    def handler(signum, frame):
        if fired:
            return  # cleaning up after the first one
        fired.append(signum)
        if holding():
            hold(signum)  # raised by raise_pending once the step is recorded
            return
        raise Interrupted(signum)

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
        raise_pending()
    finally:
        _pending.clear()
        # after a stop the command is on its way out: a second Ctrl-C must not kill it with
        # Python's default handler (exit -2 instead of 130, half-printed output), so the
        # stop signals stay ignored; without a stop the previous handlers come back
        for s, h in previous.items():
            signal.signal(s, signal.SIG_IGN if fired else h)
