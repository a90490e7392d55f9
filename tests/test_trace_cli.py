"""``rlfd-study trace`` through typer's CliRunner: the CSV researchers report, and exit 2 on bad input."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.robot.registry import load_robot

PEPPER = load_robot("pepper")
JOINT_NAMES, STAND_INIT = PEPPER.joint_names, PEPPER.rest_pose

runner = CliRunner()
TRACKED = "lwrist,rwrist,head,root"


def run(*args):
    return runner.invoke(app, ["trace", *map(str, args)])


def read(path):
    """The CSV rows after the comment line naming the preset."""
    with open(path, newline="") as fh:
        first = fh.readline()
        assert first.startswith("# rlfd-study trace: engagement.preset="), first
        return list(csv.reader(fh))


@pytest.fixture()
def clip(cmu_dir):
    return cmu_dir / "13_17.amc"


def test_trace_ai_header_rows_and_summary(clip, tmp_path):
    out = tmp_path / "sub" / "trace.csv"
    res = run(
        "--mocap",
        clip,
        "--tracked",
        TRACKED,
        "--mode",
        "AI",
        "--delay",
        "0.5",
        "--start",
        "1",
        "--end",
        "4",
        "--seed",
        "5",
        "--out",
        out,
    )
    assert res.exit_code == 0, res.output
    rows = read(out)
    assert rows[0] == (
        [
            "frame",
            "time_s",
            "mode",
            "attention_joint",
            "attention_x",
            "attention_y",
            "attention_z",
            "filter_joint",
        ]
        + [f"sigma_{j}" for j in TRACKED.split(",")]
        + list(JOINT_NAMES)
    )
    body = rows[1:]
    assert len(body) == 90  # 3 s at 30 fps
    assert [r[0] for r in body[:3]] == ["0", "1", "2"] and float(body[30][1]) == pytest.approx(1.0)
    assert all(r[2] == "AI" and r[3] in TRACKED.split(",") and r[7] in TRACKED.split(",") for r in body)
    attended, chosen = [r[3] for r in body], [r[7] for r in body]
    assert attended != chosen  # the gaze controller fixates; the filter's argmax flickers
    switches = lambda seq: sum(a != b for a, b in zip(seq, seq[1:]))  # noqa: E731
    assert switches(attended) < switches(chosen)
    ang = np.array([[float(x) for x in r[-15:]] for r in body])
    np.testing.assert_allclose(ang[:15, 2:], np.tile(STAND_INIT[2:], (15, 1)), atol=1e-6)  # delay: 15 frames
    assert "switches" in res.output and "fidelity" in res.output
    assert not list(out.parent.glob(".*tmp"))  # no temporary file left behind
    assert out.read_text().splitlines()[0] == "# rlfd-study trace: engagement.preset=natural"


def test_trace_preset_paper_attends_the_filter_choice_on_every_frame(clip, tmp_path):
    """--preset paper: the header says so, and attention_joint is filter_joint on every row."""
    out = tmp_path / "paper.csv"
    res = run(
        "--mocap", clip, "--tracked", TRACKED, "--mode", "A", "--end", "3", "--preset", "paper", "-o", out
    )
    assert res.exit_code == 0, res.output
    assert out.read_text().splitlines()[0] == "# rlfd-study trace: engagement.preset=paper"
    body = read(out)[1:]
    assert len(body) == 90 and all(r[3] == r[7] and r[3] for r in body)
    assert len({r[3] for r in body}) > 1  # the filter's choice moves


def test_trace_without_attention_has_empty_attention_columns(clip, tmp_path):
    out = tmp_path / "i.csv"
    res = run("--mocap", clip, "--mode", "I", "--end", "2", "--out", out)
    assert res.exit_code == 0, res.output
    rows = read(out)
    assert len(rows[0]) == 8 + 31 + 15  # every joint tracked by default
    assert all(r[3 : 8 + 31] == [""] * (5 + 31) for r in rows[1:])
    out_n = tmp_path / "n.csv"
    assert run("--mocap", clip, "--mode", "N", "--end", "2", "--out", out_n).exit_code == 0
    assert all(r[3] == "" for r in read(out_n)[1:])


def test_same_seed_same_file(clip, tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    for p in (a, b):
        assert (
            run(
                "--mocap", clip, "--tracked", TRACKED, "--mode", "A", "--end", "2", "--seed", "1", "--out", p
            ).exit_code
            == 0
        )
    assert a.read_bytes() == b.read_bytes()


def test_gaze_option_paper_is_the_filter_choice(clip, tmp_path):
    out = tmp_path / "p.csv"
    res = run(
        "--mocap", clip, "--tracked", TRACKED, "--mode", "A", "--end", "3", "--gaze", "paper", "--out", out
    )
    assert res.exit_code == 0, res.output
    body = read(out)[1:]
    assert all(r[3] == r[7] for r in body)  # attended = the filter's argmax, every frame
    res = run("--mocap", clip, "--mode", "A", "--end", "1", "--gaze", "literal", "--out", out)
    assert res.exit_code == 2 and "'literal' is not one of 'natural', 'paper'" in res.output


def test_fps_option(clip, tmp_path):
    out = tmp_path / "t.csv"
    assert (
        run(
            "--mocap", clip, "--mode", "I", "--end", "2", "--fps", "25", "--delay", "0.4", "--out", out
        ).exit_code
        == 0
    )
    assert len(read(out)) == 1 + 50


@pytest.mark.parametrize(
    "args, message",
    [
        (["--mode", "X"], "'X' is not one of 'N', 'A', 'I', 'AI'"),
        (["--mode", "I", "--delay", "-1"], "zero or positive"),
        (["--mode", "I", "--delay", "0.51"], "whole number of frames"),
        (["--mode", "I", "--delay", "nan"], "zero or positive"),
        (["--mode", "I", "--delay", "inf"], "zero or positive"),
        (["--mode", "N", "--fps", "nan"], "frame rate must be positive"),
        (["--mode", "N", "--fps", "0"], "frame rate must be positive"),
        (["--mode", "A", "--tracked", "lwrist,nose"], "nose"),
        (["--mode", "A", "--tracked", ","], "comma-separated"),
        (["--mode", "I", "--start", "3", "--end", "2"], "end"),
    ],
)
def test_bad_input_exit_2(clip, tmp_path, args, message):
    out = tmp_path / "t.csv"
    res = run("--mocap", clip, *args, "--out", out)
    assert res.exit_code == 2, res.output
    assert message in res.output and "Traceback" not in res.output
    assert not out.exists()


def test_missing_file_and_source_choice(tmp_path, clip):
    res = run(
        "--mocap",
        tmp_path / "nope.amc",
        "--asf",
        tmp_path / "nope.asf",
        "--mode",
        "I",
        "--out",
        tmp_path / "t.csv",
    )
    assert res.exit_code == 2 and "not found" in res.output
    study = tmp_path / "study.yaml"
    study.write_text("name: s\nskills: {boxing: {clip: '13_17'}}\n")
    res = run(study, "--mocap", clip, "--mode", "I", "--out", tmp_path / "t.csv")
    assert res.exit_code == 2 and "either" in res.output
    res = run("--mode", "I", "--out", tmp_path / "t.csv")
    assert res.exit_code == 2


def _study(tmp_path, cmu_dir, extra: str = "") -> Path:
    study = tmp_path / "study.yaml"
    study.write_text(
        f"name: s\nseed: 4\nmocap: {{dir: '{cmu_dir}'}}\n{extra}"
        "skills: {boxing: {file: 13_17.amc, asf: 13.asf, start_s: 1, end_s: 3, tracked: [lwrist, rwrist]}}\n"
        "pilot: {skills: [boxing]}\nmain: {skills: [boxing], delay: 0.5}\n"
    )
    return study


def test_study_skill_trace(tmp_path, cmu_dir):
    pytest.importorskip("rlfd_study.study.skills", reason="the study layer (skill_motion) is not built yet")
    out = tmp_path / "t.csv"
    res = run(_study(tmp_path, cmu_dir), "--skill", "boxing", "--mode", "AI", "--out", out)
    assert res.exit_code == 0, res.output
    rows = read(out)
    assert rows[0][8:10] == ["sigma_lwrist", "sigma_rwrist"]  # the skill's tracked joints
    assert len(rows) == 1 + 60  # the skill's 2 s at the study's 30 fps
    assert "imitation delay 15 frames" in res.output  # main.delay
    again = tmp_path / "u.csv"
    assert run(_study(tmp_path, cmu_dir), "--skill", "boxing", "--mode", "AI", "--out", again).exit_code == 0
    assert again.read_bytes() == out.read_bytes()  # the study seed


def test_study_unknown_skill_and_bad_correspondence(tmp_path, cmu_dir):
    bad = tmp_path / "corr.yaml"
    bad.write_text(
        "entries:\n  - {human: lhumerus, parent: thorax, joints: [LShoulderYaw], axes: y, rest: [1, 0, 0]}\n"
    )
    study = _study(tmp_path, cmu_dir, "engagement: {correspondence: corr.yaml}\n")
    res = run(study, "--skill", "rowing", "--mode", "I", "--out", tmp_path / "t.csv")
    assert res.exit_code == 2 and "--skill" in res.output and "boxing" in res.output, res.output
    pytest.importorskip("rlfd_study.study.skills", reason="the study layer (skill_motion) is not built yet")
    res = run(study, "--skill", "boxing", "--mode", "I", "--out", tmp_path / "t.csv")
    assert res.exit_code == 2 and "LShoulderYaw" in res.output, res.output
    assert not (tmp_path / "t.csv").exists()


def test_a_misspelt_tracked_joint_gets_did_you_mean_then_the_known_joints(clip, tmp_path):
    from rlfd_study.mocap.load import load_motion

    out = tmp_path / "t.csv"
    res = run("--mocap", clip, "--tracked", "lwrist,rwirst", "--mode", "A", "--out", out)
    assert res.exit_code == 2, res.output
    sk = load_motion(clip).skeleton
    known = ", ".join(sorted(set(sk.canonical_points) | set(sk.points)))
    expected = f"tracked: unknown joint 'rwirst'; did you mean 'rwrist'? known joints: {known}"
    assert f"error: {expected}" in res.output.splitlines(), res.output
    assert not out.exists()
