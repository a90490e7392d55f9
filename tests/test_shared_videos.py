"""A video two phases share is rendered once and copied to each phase's id, and the copy is the
video a render of that id gives (the frames never depend on the phase)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from test_faults import tiny_study
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.study.manifest import read_manifest
from rlfd_study.study.plan import Stimulus, plan_study
from rlfd_study.study.shared_videos import share

REPO = Path(__file__).resolve().parents[1]
runner = CliRunner()


def _study(tmp_path: Path) -> Path:
    """configs/smoke.yaml at 64x36 and 0.5 s: pilot I at 0.5 s, main I at 0.5 s (the same video)
    and the wave instructor-alone clip of each phase (the same video too)."""
    return tiny_study(
        tmp_path,
        **{
            "delays: [0.5, 1.0]": "delays: [0.5]",
            "participants: 4      # all 2 orders of 2 delays, twice": "participants: 2",
            "modes: [N, A, I, AI]": "modes: [I]",
            "participants: 8      # a 4x4 Williams square, twice": "participants: 2",
        },
    )


def _render(study: Path, out: Path, *extra: str) -> str:
    res = runner.invoke(
        app, ["render", str(study), "--out", str(out), "--no-progress", "--jobs", "1", *extra]
    )
    assert res.exit_code == 0, res.output
    return res.output


def _by_condition(out: Path) -> dict[tuple, dict]:
    rows = read_manifest(out / "stimuli.csv")
    return {(r["phase"], r["role"], r["mode"]): r for r in rows}


def test_each_shared_video_is_rendered_once_and_equals_its_own_render(tmp_path):
    study = _study(tmp_path)
    out = tmp_path / "out"
    text = _render(study, out)
    assert "rendered 2, shared 2 (the same video under each phase's id)" in text, text
    # which phase renders depends on the ids' order (the secret): the other is the copy
    assert text.count("shared: ") == 2
    assert re.search(r"shared: (pilot|main) wave I delay 0\.5 s is the (main|pilot) phase's video", text), (
        text
    )
    rows = _by_condition(out)
    assert len(rows) == 4 and len({r["stimulus_id"] for r in rows.values()}) == 4  # an id per phase
    for role, mode in (("robot", "I"), ("instructor", "")):
        pilot, main = rows[("pilot", role, mode)], rows[("main", role, mode)]
        assert pilot["sha256"] == main["sha256"] and pilot["file"] != main["file"]
        for r in (pilot, main):  # each id has its own MP4, poster, scene and contact sheet
            sid = r["stimulus_id"]
            for f in (f"videos/{sid}.mp4", f"videos/{sid}.poster.png", f"review/{sid}.sheet.png"):
                assert (out / f).is_file(), f
        assert pilot["inputs_sha256"] != main["inputs_sha256"]  # each row is its own phase's

    # the main phase alone, in a folder of its own (the same secret): rendered, not copied,
    # and byte for byte the copies above
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "blinding.secret").write_bytes((out / "blinding.secret").read_bytes())
    text = _render(study, alone, "--only", "main")
    assert "rendered 2, skipped 0" in text and "shared: " not in text
    rendered = {(r["phase"], r["role"]): r for r in _rows(alone)}
    for key in (("main", "robot"), ("main", "instructor")):
        mine = rendered[key]
        copied = rows[(key[0], key[1], "I" if key[1] == "robot" else "")]
        assert mine["stimulus_id"] == copied["stimulus_id"]
        assert (alone / mine["file"]).read_bytes() == (out / copied["file"]).read_bytes()


def _rows(out: Path) -> list[dict]:
    """Every row of the folder's manifests (stimuli.csv once the study is whole, else this run's)."""
    return [r for p in sorted(out.glob("stimuli*.csv")) for r in read_manifest(p)]


def test_a_twin_of_a_finished_video_is_copied_at_once_and_force_renders_the_source_again(tmp_path):
    study = _study(tmp_path)
    out = tmp_path / "out"
    _render(study, out, "--only", "pilot")  # the pilot first, as a lab runs it
    text = _render(study, out)  # then the main phase: its twins are copies of the pilot's videos
    assert "rendered 0, shared 2" in text and "skipped 2 finished" in text, text
    rows = _by_condition(out)
    assert rows[("main", "robot", "I")]["sha256"] == rows[("pilot", "robot", "I")]["sha256"]
    twin = out / rows[("main", "robot", "I")]["file"]
    twin.write_bytes(b"damaged")  # a damaged copy is made again from its source
    text = _render(study, out)
    assert (
        "rendered 0, shared 1 (" in text
        and "skipped 3 finished" in text
        and twin.read_bytes()[:8] != b"damaged"
    )
    text = _render(study, out, "--force")
    assert "rendered 2, shared 2 (" in text and "skipped 0 finished" in text, text


def _stim(sid: str, phase: str, content: str | None) -> Stimulus:
    return Stimulus(phase, "wave", "I", 0.5, 1, sid, "in-" + sid, content_sha256=content)


@pytest.mark.parametrize("finished", [False, True])
def test_share_renders_one_source_per_content_hash(finished):
    a, b, c, d = (
        _stim("a", "pilot", "x"),
        _stim("b", "main", "x"),
        _stim("c", "main", "y"),
        _stim("d", "main", None),
    )
    plan = [a, b, c, d]
    if finished:
        got = share([b, c, d], plan, {"a": {"stimulus_id": "a"}})
        assert got.render == [c, d] and got.twins == {} and got.from_finished == [(b, {"stimulus_id": "a"})]
    else:
        got = share(plan, plan, {})
        assert got.render == [a, c, d] and got.twins == {"a": [b]} and got.from_finished == []


def test_the_content_hash_differs_only_where_the_frames_do():
    from rlfd_study.study.config import load_study

    cfg = load_study(REPO / "configs" / "smoke.yaml")
    plan = plan_study(cfg)
    by = {(s.phase, s.role, s.mode, s.delay_s): s for s in plan}
    assert by[("pilot", "robot", "I", 0.5)].content_sha256 == by[("main", "robot", "I", 0.5)].content_sha256
    assert by[("pilot", "robot", "I", 0.5)].inputs_sha256 != by[("main", "robot", "I", 0.5)].inputs_sha256
    assert by[("pilot", "robot", "I", 1.0)].content_sha256 != by[("main", "robot", "I", 0.5)].content_sha256
    assert (
        by[("pilot", "instructor", "", 0.0)].content_sha256
        == by[("main", "instructor", "", 0.0)].content_sha256
    )
    assert len({s.content_sha256 for s in plan}) == len(plan) - 2
