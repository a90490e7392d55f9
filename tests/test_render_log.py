"""What ``render`` prints to a log (stdout to a file, as in a SLURM task): one line as each
video starts and one as it ends, naming the condition, its frames and rate, the elapsed time
and the study's ETA, written as it happens."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from test_faults import REPO, tiny_study

from rlfd_study.study.plan import Stimulus
from rlfd_study.study.render_log import StudyClock, clock, condition

LINE = re.compile(
    r"^(?P<event>start|end) (?P<n>\d+)/(?P<of>\d+): (?P<phase>\w+) (?P<skill>\w+) "
    r"(?:(?P<mode>N|A|I|AI) delay (?P<delay>[\d.]+) s|instructor alone), (?P<frames>\d+) frames at "
    r"(?P<fps>\d+) fps(?: in (?P<took>[\d.]+) s \((?P<rate>[\d.]+) frames/s\))?; "
    r"elapsed (?P<elapsed>\d+:\d\d:\d\d), ETA (?P<eta>\d+:\d\d:\d\d|\?) \[(?P<id>\w+)\]$"
)


def _stim(sid: str, mode: str = "AI") -> Stimulus:
    return Stimulus("main", "wave", mode, 0.5, 1, sid)


def test_eta_is_the_frames_left_at_the_rate_of_the_frames_done():
    todo = [_stim("a"), _stim("b"), _stim("c")]
    c = StudyClock(todo, 30.0, expected=60)
    assert c.eta_s(5.0) is None  # nothing timed yet
    c.done["a"] = 30  # 30 frames in 10 s: 150 frames left take 50 s
    assert c.eta_s(10.0) == pytest.approx(50.0)
    c.done["a"], c.ended = 60, ["a"]
    assert c.eta_s(20.0) == pytest.approx(40.0)
    c.ended += ["b", "c"]
    assert c.eta_s(60.0) == 0.0
    assert clock(3725.4) == "1:02:05" and clock(None) == "?"


def test_without_a_fixed_length_the_known_videos_stand_in():
    c = StudyClock([_stim("a"), _stim("b")], 30.0, expected=None)
    assert c.frames_of("b") is None and c.eta_s(1.0) is None
    c.total["a"], c.done["a"] = 90, 45
    assert c.frames_of("b") == 90 and c.eta_s(9.0) == pytest.approx((45 + 90) * 9.0 / 45)


def test_condition_names_phase_skill_mode_and_delay():
    assert condition(_stim("x", "I")) == "main wave I delay 0.5 s"
    instructor = Stimulus("pilot", "wave", "", 0.0, 1, "y", role="instructor")
    assert condition(instructor) == "pilot wave instructor alone"


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_render_to_a_file_logs_each_video_start_and_end(tmp_path, jobs):
    study = tiny_study(tmp_path)
    log = tmp_path / "render.log"
    with open(log, "w") as fh:
        res = subprocess.run(
            [sys.executable, "-m", "rlfd_study.cli", "render", str(study), "--jobs", jobs, "--only", "pilot"],
            stdout=fh,
            stderr=subprocess.STDOUT,
            cwd=REPO,
            timeout=600,
        )
    text = log.read_text()
    assert res.returncode == 0, text
    lines = [m for m in map(LINE.match, text.splitlines()) if m]
    starts = [m for m in lines if m["event"] == "start"]
    ends = [m for m in lines if m["event"] == "end"]
    # the pilot: wave I at 0.5 s and 1 s, and the instructor alone
    assert len(starts) == len(ends) == 3, text
    assert {m["id"] for m in starts} == {m["id"] for m in ends} and len({m["id"] for m in ends}) == 3
    assert {(m["mode"], m["delay"]) for m in ends} == {("I", "0.5"), ("I", "1"), (None, None)}
    for m in lines:
        assert m["phase"] == "pilot" and m["skill"] == "wave" and m["of"] == "3"
        assert m["frames"] == "15" and m["fps"] == "30"
    for m in ends:
        assert float(m["took"]) > 0 and float(m["rate"]) > 0
    for m in starts:  # every start comes before its end
        assert lines.index(m) < next(lines.index(e) for e in ends if e["id"] == m["id"])
    etas = [m["eta"] for m in ends]
    seconds = [sum(int(p) * f for p, f in zip(e.split(":"), (3600, 60, 1))) for e in etas]
    assert seconds[-1] == 0 and all(s > 0 for s in seconds[:-1]), etas
    if jobs == "1":  # one video at a time: each end leaves fewer frames at about the same rate
        assert seconds == sorted(seconds, reverse=True), etas
    assert "rendered 3, skipped 0 finished" in text
    # the upload folder holds only what is uploaded; the review files sit apart
    out = tmp_path / "out"
    ids = {m["id"] for m in ends}
    assert sorted(p.name for p in (out / "videos").iterdir()) == sorted(
        f"{i}{suf}" for i in ids for suf in (".mp4", ".poster.png")
    )
    assert sorted(p.name for p in (out / "review").iterdir()) == sorted(
        f"{i}{suf}" for i in ids for suf in (".scene.xml", ".sheet.png")
    )
