"""`counterbalance`, `counterbalance --check`, `manifest merge|check`, through the CLI."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pandas as pd
from test_plan import assert_blind
from typer.testing import CliRunner

from rlfd_study.cli import app

REPO = Path(__file__).resolve().parents[1]
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_counterbalance_the_paper_study_without_clips_or_videos(tmp_path, monkeypatch):
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(tmp_path / "no-clips"))
    res = invoke("counterbalance", REPO / "configs" / "study.yaml", "--out", tmp_path)
    assert res.exit_code == 0, res.output
    assign = tmp_path / "assignments.csv"
    assert assign.read_text().splitlines()[0] == "participant_id,phase,session,stimulus_id,skill,mode,delay_s"
    df = pd.read_csv(assign)
    assert len(df) == 30 * 3 + 48 * 4
    assert df.groupby("phase")["participant_id"].nunique().to_dict() == {"pilot": 30, "main": 48}
    for phase, k, n in (("pilot", 3, 30), ("main", 4, 48)):
        path = tmp_path / f"mturk_batch_{phase}.csv"
        lines = path.read_text().splitlines()
        assert lines[0].startswith(
            "participant_id," + ",".join(f"video_url_{i}" for i in range(1, k + 1)) + ","
        )
        rows = _rows(path)
        assert len(rows) == n
        for row in rows:
            seq = df[df["participant_id"] == row["participant_id"]].sort_values("session")
            urls = [row[f"video_url_{i}"] for i in range(1, k + 1)]
            assert urls == [f"https://example.org/rlfd-study/stimuli/{s}.mp4" for s in seq["stimulus_id"]]
            for url in urls:
                assert_blind(url.removeprefix("https://example.org/rlfd-study/stimuli/"))
    assert df.groupby(["phase", "skill", "mode", "delay_s"])["stimulus_id"].nunique().eq(1).all()
    assert df["stimulus_id"].nunique() == 19
    # the written file passes --check, with every table printed
    res = invoke("counterbalance", REPO / "configs" / "study.yaml", "--check", assign)
    assert res.exit_code == 0, res.output
    for title in (
        "mode x position",
        "skill x position",
        "mode x skill",
        "mode carry-over",
        "delay x position",
        "delay orders",
    ):
        assert title in res.output
    assert res.output.count("every balance property holds") == 2


def test_check_catches_a_hand_broken_assignments_file(tmp_path):
    assert invoke("counterbalance", REPO / "configs" / "study-offline.yaml", "--out", tmp_path).exit_code == 0
    df = pd.read_csv(tmp_path / "assignments.csv")
    pid = df.loc[df["phase"] == "main", "participant_id"].iloc[0]  # an opaque token (blinding)
    first = df.index[(df["phase"] == "main") & (df["participant_id"] == pid)]
    df.loc[first[0], ["stimulus_id", "skill", "mode"]] = df.loc[
        first[1], ["stimulus_id", "skill", "mode"]
    ].to_numpy()
    broken = tmp_path / "broken.csv"
    df.to_csv(broken, index=False)
    res = invoke("counterbalance", REPO / "configs" / "study-offline.yaml", "--check", broken)
    assert res.exit_code == 2
    assert f"FAIL main: participant {pid} does not see every mode exactly once" in res.output
    assert "mode x position is unbalanced" in res.output
    assert "ok pilot" in res.output  # the untouched phase still passes


def test_check_refuses_an_empty_or_non_numeric_assignments_file(tmp_path):
    header = "participant_id,phase,session,stimulus_id,skill,mode,delay_s\n"
    empty = tmp_path / "empty.csv"
    empty.write_text(header)
    res = invoke("counterbalance", REPO / "configs" / "smoke.yaml", "--check", empty)
    assert res.exit_code == 2 and "no rows" in res.output, res.output
    bad = tmp_path / "bad.csv"
    bad.write_text(header + "pilot_001,pilot,1,abc,wave,I,half\n")
    res = invoke("counterbalance", REPO / "configs" / "smoke.yaml", "--check", bad)
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert f"{bad}: delay_s: expected a number" in res.output and "'half'" in res.output, res.output


def test_unbalanced_counts_are_refused_with_valid_multiples_unless_allowed(tmp_path):
    study = tmp_path / "s.yaml"
    text = (REPO / "configs" / "smoke.yaml").read_text().replace("../mocap", str(REPO / "mocap"))
    study.write_text(text.replace("participants: 8 ", "participants: 10 "))
    res = invoke("counterbalance", study, "--out", tmp_path / "o")
    assert res.exit_code == 2 and not (tmp_path / "o" / "assignments.csv").exists()
    assert re.search(r"s\.yaml:\d+: main\.participants: 10 participants cannot be balanced", res.output), (
        res.output
    )
    assert "multiple of 4" in res.output and "8 or 12" in res.output
    res = invoke("counterbalance", study, "--out", tmp_path / "o", "--allow-imbalance")
    assert res.exit_code == 0, res.output
    assert "mode x position" in res.output and "FAIL main" in res.output
    assert (
        pd.read_csv(tmp_path / "o" / "assignments.csv").query("phase == 'main'")["participant_id"].nunique()
        == 10
    )


def _fake_outputs(tmp_path: Path, manifest_row) -> Path:
    from rlfd_study.study.manifest import write_manifest
    from rlfd_study.study.skills import file_sha256

    out = tmp_path / "o"
    out.mkdir()
    (out / "aaaaaaaaaaaa.mp4").write_bytes(b"not a video")
    video = dict(sha256=file_sha256(out / "aaaaaaaaaaaa.mp4"), bytes=11, frames=3, width=64, height=36)
    row = manifest_row("aaaaaaaaaaaa", **video, duration_s=0.1, skill="w", mode="N", delay_s=1.0)
    write_manifest(out / "shard.csv", [row])
    (out / "mturk_batch_main.csv").write_text(
        "participant_id,video_url_1,video_url_2\nmain_1,https://x.org/aaaaaaaaaaaa.mp4,https://x.org/bbbbbbbbbbbb.mp4\n"
    )
    return out


def test_manifest_merge_and_check_report_bad_outputs(tmp_path, manifest_row):
    out = _fake_outputs(tmp_path, manifest_row)
    res = invoke("manifest", "merge", out / "shard.csv", "--out", out / "stimuli.csv")
    assert res.exit_code == 0 and (out / "stimuli.csv").is_file(), res.output
    res = invoke("manifest", "check", out)
    assert res.exit_code == 2
    assert "aaaaaaaaaaaa.mp4 does not decode" in res.output
    assert "1 URL(s) name no video of stimuli.csv (first: https://x.org/bbbbbbbbbbbb.mp4)" in res.output
    # orphans and a killed run's temporary files: named, in one line each, however many
    (out / "videos").mkdir()
    for i in range(40):
        (out / "videos" / f"{i:012d}.mp4").write_bytes(b"old")
        (out / "videos" / f"{i:012d}.poster.png").write_bytes(b"old")
    (out / "videos" / ".dddddddddddd.4242.part.mp4").write_bytes(b"half")
    (out / "videos" / "eeeeeeeeeeee.scene.xml").write_text("<mujoco/>")  # kill -9 before the MP4
    res = invoke("manifest", "check", out)
    assert (
        "1 file(s) in videos/ of a video never finished (no MP4): eeeeeeeeeeee.scene.xml, left by an "
        "interrupted run" in res.output
    ), res.output
    assert "eeeeeeeeeeee.mp4" not in res.output
    assert (
        "40 video(s) in videos/ that stimuli.csv does not list: 000000000000.mp4, 000000000001.mp4, "
        "000000000002.mp4 and 37 more" in res.output
    ), res.output
    assert "1 temporary file(s) left by an interrupted run: .dddddddddddd.4242.part.mp4" in res.output
    assert len(res.output.splitlines()) < 12, res.output
    import shutil

    shutil.rmtree(out / "videos")
    (out / "aaaaaaaaaaaa.mp4").write_bytes(b"changed")
    res = invoke("manifest", "check", out)
    assert "sha256 of aaaaaaaaaaaa.mp4 does not match" in res.output
    batch = out / "mturk_batch_main.csv"  # a short row (one URL missing) is a finding, not a crash
    batch.write_text(
        "participant_id,video_url_1,video_url_2\nmain_001,https://example.org/x/aaaaaaaaaaaa.mp4\n"
    )
    res = invoke("manifest", "check", out)
    assert res.exit_code == 2 and "Traceback" not in res.output, res.output
    assert "video_url_2: 1 URL(s) name no video of stimuli.csv (first: (empty))" in res.output, res.output
