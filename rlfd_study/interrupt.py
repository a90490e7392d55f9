"""Clean stops: Ctrl-C (SIGINT), SIGTERM (a scheduler, ``kill``) and SIGHUP (a closed
terminal) all raise :class:`Interrupted` in the main thread, so ``with`` blocks abort their
work (a :class:`~rlfd_study.render.video.VideoWriter` deletes its temporary file) and
the command exits with the shell's code for that signal (130, 143, 129).

Only the first signal interrupts: later ones are noted and ignored while the clean-up
runs (it is short and bounded), so a second Ctrl-C never leaves a half-cleaned state.
"""
from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator

STOP_SIGNALS = tuple(s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM", "SIGHUP")) if s is not None)


class Interrupted(KeyboardInterrupt):
    """A stop signal arrived; ``exit_code`` is what the command should exit with."""

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        super().__init__(signal.Signals(self.signum).name)

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


@contextlib.contextmanager
def stop_signals() -> Iterator[None]:
    """Turn SIGINT/SIGTERM/SIGHUP into :class:`Interrupted` (the first one) inside the block.

    A no-op outside the main thread (Python delivers signals only there)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired: list[int] = []

    def handler(signum, frame):  # noqa: ARG001
        if fired:
            return  # cleaning up after the first one
        fired.append(signum)
        raise Interrupted(signum)

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
