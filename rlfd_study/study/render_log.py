"""The lines ``render`` prints as each video starts and ends when no terminal shows its bars
(``--no-progress``, or stdout written to a file: a SLURM task log), so a slow render can be
told from a hung one.

Each line names the condition (skill, mode, delay: the researcher's log is private; the
blinded id stands beside it), the video's frames and rate, and the study's ETA: the frames
left at the rate of the frames done so far in this run. Pure formatting and arithmetic; the
clock and the printing are the caller's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from rlfd_study.study.plan import INSTRUCTOR, Stimulus


def condition(stim: Stimulus) -> str:
    """``main wave AI delay 0.5 s`` (``main wave instructor alone`` for an instructor clip)."""
    if stim.role == INSTRUCTOR:
        return f"{stim.phase} {stim.skill} instructor alone"
    return f"{stim.phase} {stim.skill} {stim.mode} delay {stim.delay_s:g} s"


def clock(seconds: float | None) -> str:
    """``0:01:05``; ``?`` while no frame has been timed."""
    if seconds is None:
        return "?"
    s = int(round(max(0.0, seconds)))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


@dataclass
class StudyClock:
    """The frames of a run's videos, done and expected, and the ETA they give.

    ``expected``: the frames each video is planned to have (None when the study leaves the
    length to the clip: then the mean of the videos whose frames are known stands in)."""

    todo: list[Stimulus]
    fps: float
    expected: int | None
    total: dict[str, int] = field(default_factory=dict)  # a video's frames, once it reports them
    done: dict[str, int] = field(default_factory=dict)  # frames rendered of each video
    ended: list[str] = field(default_factory=list)

    def frames_of(self, sid: str) -> int | None:
        if sid in self.total:
            return self.total[sid]
        if self.expected is not None:
            return self.expected
        known = list(self.total.values())
        return round(sum(known) / len(known)) if known else None

    def eta_s(self, elapsed_s: float) -> float | None:
        """Seconds left: the frames not yet rendered at the rate of those rendered."""
        frames_done = sum(self.done.values())
        left = 0
        for s in self.todo:
            n = self.frames_of(s.stimulus_id)
            if n is None:
                return None
            left += max(0, n - self.done.get(s.stimulus_id, 0)) if s.stimulus_id not in self.ended else 0
        if left == 0:
            return 0.0
        if frames_done == 0 or elapsed_s <= 0:
            return None
        return left * elapsed_s / frames_done

    def line(self, event: str, stim: Stimulus, *, study_s: float, video_s: float | None = None) -> str:
        """``start 2/6: main wave AI delay 0.5 s, 60 frames at 30 fps; elapsed 0:00:05, ETA 0:00:25 [id]``
        (an ``end`` line adds ``in 4.1 s (14.6 frames/s)``)."""
        sid = stim.stimulus_id
        number = next(i for i, s in enumerate(self.todo, 1) if s.stimulus_id == sid)
        n = self.frames_of(sid)
        frames = f"{n} frames" if n is not None else "? frames"
        took = ""
        if video_s is not None:
            rate = self.done.get(sid, 0) / video_s if video_s > 0 else 0.0
            took = f" in {video_s:.1f} s ({rate:.1f} frames/s)"
        return (
            f"{event} {number}/{len(self.todo)}: {condition(stim)}, {frames} at {self.fps:g} fps{took}; "
            f"elapsed {clock(study_s)}, ETA {clock(self.eta_s(study_s))} [{sid}]"
        )
