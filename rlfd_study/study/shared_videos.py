"""Stimuli that are one video: render it once, give each phase its own blinded id.

The pilot's boxing I at 1.0 s and the main study's boxing I at 1.0 s have every input of their
frames in common (skill, clip, mode, delay, render and engagement settings, seed, robot, files,
version); only the phase differs, and the frames never depend on it. So do a skill's
instructor-alone clips of the two phases. Their plan rows share a ``content_sha256``
(:mod:`rlfd_study.study.plan`). ``render`` renders one of them, the *source*, and copies its
files to each *twin* under the twin's own id (:func:`rlfd_study.study.job.copy_video`): each
phase keeps its own URLs, and the bytes are the ones a render of the twin gives
(``tests/test_shared_videos.py`` renders both to check it).

A twin whose source is already finished (an earlier run, another shard, a main phase added
after the pilot with ``main.delay: from_pilot``) is copied at once; ``--force`` renders the
sources again.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from rlfd_study.study.plan import Stimulus


@dataclass
class Sharing:
    """How a run's stimuli to make are made."""

    render: list[Stimulus] = field(default_factory=list)  # rendered, in the run's order
    #: source id -> the stimuli copied from it once it is rendered
    twins: dict[str, list[Stimulus]] = field(default_factory=dict)
    #: stimuli copied at once from a finished video (the twin, the source's manifest row)
    from_finished: list[tuple[Stimulus, dict]] = field(default_factory=list)


def share(todo: list[Stimulus], plan: list[Stimulus], done: dict[str, dict]) -> Sharing:
    """Split ``todo`` (the stimuli a run makes, in its order) into videos to render, twins of
    those, and twins of a finished video of ``done`` (stimulus id -> its valid manifest row,
    for the stimuli of ``plan``; pass ``{}`` to render every source again)."""
    finished_by_content: dict[str, dict] = {}
    for s in plan:
        if s.content_sha256 is not None and s.stimulus_id in done:
            finished_by_content.setdefault(s.content_sha256, done[s.stimulus_id])
    out = Sharing()
    source_of: dict[str, Stimulus] = {}  # content hash -> the stimulus rendered for it
    for s in todo:
        key = s.content_sha256
        if key is not None and key in finished_by_content:
            out.from_finished.append((s, finished_by_content[key]))
        elif key is not None and key in source_of:
            out.twins.setdefault(source_of[key].stimulus_id, []).append(s)
        else:
            if key is not None:
                source_of[key] = s
            out.render.append(s)
    return out
