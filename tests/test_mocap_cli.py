"""`rlfd-study mocap info|positions`: exit codes, output, CSV layout."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from rlfd_study.mocap.cli import app
from rlfd_study.mocap.load import load_motion

runner = CliRunner()


def test_info_json_on_cmu(cmu_dir):
    res = runner.invoke(app, ["info", str(cmu_dir / "13_17.amc"), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["frames"] == 4840 and out["fps"] == 120.0 and abs(out["duration_s"] - 4840 / 120) < 1e-9
    assert len(out["joints"]) == 31 and out["naming"] == "cmu"
    assert 0.35 < out["bone_lengths_m"]["lfemur"] < 0.5
    assert 1.4 < out["bounding_box_m"]["max"][2] < 2.0


def test_info_table_bvh(repo):
    res = runner.invoke(app, ["info", str(repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh")])
    assert res.exit_code == 0, res.output
    assert "3dsmax" in res.output and "LeftShoulder" in res.output and "lclavicle" in res.output


def test_positions_csv_resampled_and_clipped(cmu_dir, tmp_path):
    out = tmp_path / "p.csv"
    res = runner.invoke(
        app,
        [
            "positions",
            str(cmu_dir / "126_10.bvh"),
            "--fps",
            "30",
            "--start",
            "1",
            "--end",
            "3",
            "--out",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    df = pd.read_csv(out)
    assert list(df.columns[:5]) == ["frame", "time_s", "Hips_x", "Hips_y", "Hips_z"]
    assert len(df) == 60 and np.allclose(df["time_s"], 1 + np.arange(60) / 30, atol=1e-6)
    m = load_motion(cmu_dir / "126_10.bvh")
    _, p = m.positions(["LeftElbow"])
    np.testing.assert_allclose(
        df.loc[0, ["LeftElbow_x", "LeftElbow_y", "LeftElbow_z"]].to_numpy(float), p[120, 0], atol=1e-6
    )


def test_positions_time_is_the_source_time_of_an_unaligned_start(cmu_dir, tmp_path):
    # 0.01 s is between frames 1 and 2 at 120 fps: the first row is frame 2, at 1/60 s
    full, cut = tmp_path / "full.csv", tmp_path / "cut.csv"
    f = str(cmu_dir / "126_10.bvh")
    assert (
        runner.invoke(app, ["positions", f, "--fps", "source", "--end", "0.1", "--out", str(full)]).exit_code
        == 0
    )
    res = runner.invoke(
        app, ["positions", f, "--fps", "source", "--start", "0.01", "--end", "0.1", "--out", str(cut)]
    )
    assert res.exit_code == 0, res.output
    a, b = pd.read_csv(full), pd.read_csv(cut)
    np.testing.assert_allclose(b["time_s"], a["time_s"].iloc[2:].to_numpy(), atol=1e-6)
    np.testing.assert_allclose(b.iloc[:, 2:].to_numpy(), a.iloc[2:, 2:].to_numpy(), atol=1e-6)


def test_positions_source_rate_canonical_names(cmu_dir, tmp_path):
    out = tmp_path / "q.csv"
    res = runner.invoke(
        app, ["positions", str(cmu_dir / "124_01.amc"), "--fps", "source", "--canonical", "--out", str(out)]
    )
    assert res.exit_code == 0, res.output
    df = pd.read_csv(out)
    assert len(df) == 643 and "lhumerus_x" in df.columns and df.shape[1] == 2 + 3 * 31
    assert not list(tmp_path.glob(".*tmp"))


def test_bad_files_exit_2(tmp_path, repo):
    bad = tmp_path / "bad.bvh"
    bad.write_text(
        (repo / "tests" / "fixtures" / "mocap" / "tiny.bvh").read_text().replace("90 90 0", "90 90")
    )
    res = runner.invoke(app, ["info", str(bad)])
    assert res.exit_code == 2 and "bad.bvh:19" in res.output and "9 channels" in res.output
    res = runner.invoke(app, ["positions", str(tmp_path / "none.amc"), "--out", str(tmp_path / "x.csv")])
    assert res.exit_code == 2 and "mocap fetch" in res.output
    demo = str(repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh")
    out = ["--out", str(tmp_path / "x.csv")]
    res = runner.invoke(app, ["positions", demo, "--start", "5", "--end", "2", *out])
    assert res.exit_code == 2 and "empty" in res.output
    res = runner.invoke(app, ["positions", demo, "--fps", "fast", *out])
    assert res.exit_code == 2
    assert not (tmp_path / "x.csv").exists()


def test_readme_commands_work_where_fetch_put_the_clips(cmu_dir, repo, tmp_path, monkeypatch):
    """README: `mocap info mocap/13_17.amc --asf mocap/13.asf` with the clips fetched into
    $RLFD_MOCAP_DIR (not mocap/): the file of that name there is used, and said so."""
    monkeypatch.chdir(repo)
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    if (repo / "mocap" / "13_17.amc").exists():
        import pytest

        pytest.skip("mocap/13_17.amc exists in the checkout")
    res = runner.invoke(app, ["info", "mocap/13_17.amc", "--asf", "mocap/13.asf"])
    assert res.exit_code == 0, res.output
    assert f"using {cmu_dir / '13_17.amc'}" in res.output and "naming: cmu" in res.output
    res = runner.invoke(app, ["info", "13_17"])  # a catalog trial id
    assert res.exit_code == 0 and "frames: 4840" in res.output, res.output
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(tmp_path))
    res = runner.invoke(app, ["info", "mocap/13_17.amc", "--asf", "mocap/13.asf"])
    assert res.exit_code == 2 and "mocap fetch" in res.output
