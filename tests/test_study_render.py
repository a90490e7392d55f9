"""`render` over a whole study: resume, selective re-render, shards, --only, and one real render."""

from __future__ import annotations

import hashlib
from pathlib import Path
from types import SimpleNamespace

import pytest

from rlfd_study.render import pipeline
from rlfd_study.study import stimulus
from rlfd_study.study.config import load_study
from rlfd_study.study.manifest import read_manifest
from rlfd_study.study.plan import plan_study
from rlfd_study.study.run import RunRequest, parse_shard, render_study, select, threads_per_job

REPO = Path(__file__).resolve().parents[1]

STUDY = f"""\
name: fake
seed: 3
mocap: {{catalog: {REPO / "rlfd_study" / "data" / "mocap" / "catalog.yaml"}, dir: {REPO / "mocap"}}}
skills:
  wave: {{file: demo_wave.bvh, tracked: [lhand]}}
  wave2: {{file: demo_wave.bvh, start_s: 1.0}}
render: {{width: 64, height: 36, seconds: 1.0}}
pilot: {{skills: [wave], delays: [0.5, 1.0], participants: 2}}
main: {{skills: [wave, wave2], modes: [N, A], participants: 4}}
"""


@pytest.fixture()
def calls(monkeypatch):
    """render_stimulus replaced by a fake that writes a small file and records the call."""
    made: list[tuple] = []

    def fake(cfg, request, out, **kw):
        skill, mode, delay_s = request.skill, request.mode, request.delay_s
        out = Path(out)
        data = f"{skill}/{mode}/{delay_s}/{cfg.skills[skill].model_dump()}".encode()
        out.write_bytes(data)
        made.append((skill, mode, delay_s))
        if kw.get("progress"):
            kw["progress"](1, 1)
        return pipeline.VideoInfo(
            out,
            30,
            30.0,
            64,
            36,
            1.0,
            hashlib.sha256(data).hexdigest(),
            len(data),
            out.with_suffix(".scene.xml"),
            out.with_suffix(".poster.png"),
            out.with_suffix(".sheet.png"),
        )

    def fake_instructor(cfg, skill, out, **kw):
        return fake(cfg, SimpleNamespace(skill=skill, mode="instructor", delay_s=0.0), out, **kw)

    monkeypatch.setattr(stimulus, "render_stimulus", fake)
    monkeypatch.setattr(stimulus, "render_instructor", fake_instructor)
    return made


def _study(tmp_path: Path, text: str = STUDY) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(text)
    return path


def _render(path, out, **kw):
    return render_study(load_study(path), out, RunRequest(progress=False, log=lambda s: None, **kw))


def test_rerun_skips_finished_and_force_renders_again(tmp_path, calls):
    path, out = _study(tmp_path), tmp_path / "out"
    s = _render(path, out)
    # 6 robot videos and one instructor clip per (phase, skill): pilot wave, main wave, main wave2;
    # the pilot's and the main study's wave clips are one video, rendered once and copied
    assert len(calls) == 8 and len(s.rendered) == 8 and len(s.shared) == 1 and s.merged == out / "stimuli.csv"
    assert sorted(c for c in calls if c[1] == "instructor") == [
        ("wave", "instructor", 0.0),
        ("wave2", "instructor", 0.0),
    ]
    rows = read_manifest(out / "stimuli.csv")
    assert len(rows) == 9 and all((out / r["file"]).is_file() for r in rows)
    inst = [r for r in rows if r["role"] == "instructor"]
    assert len(inst) == 3 and {r["mode"] for r in inst} == {""} and {r["delay_s"] for r in inst} == {None}
    assert {r["clip"] for r in rows} == {"demo_wave.bvh"} and {r["role"] for r in rows} == {
        "robot",
        "instructor",
    }
    again = _render(path, out)
    assert len(calls) == 8 and len(again.skipped) == 9 and again.rendered == again.shared == []
    damaged = next(r for r in rows if r["mode"] == "N")
    (out / damaged["file"]).write_bytes(b"corrupt")  # a damaged video is rendered again
    _render(path, out)
    assert len(calls) == 9
    _render(path, out, force=True)
    assert len(calls) == 17


def test_changing_one_skills_range_renders_only_that_skills_videos(tmp_path, calls):
    path, out = _study(tmp_path), tmp_path / "out"
    _render(path, out)
    calls.clear()
    moved = STUDY.replace("start_s: 1.0", "start_s: 1.5")
    _render(_study(tmp_path, moved), out)
    assert sorted(calls) == [("wave2", "A", 1.0), ("wave2", "N", 1.0), ("wave2", "instructor", 0.0)]
    rows = read_manifest(out / "stimuli.csv")
    assert len(rows) == 9  # the stale wave2 rows are replaced, not kept
    calls.clear()
    _render(
        _study(
            tmp_path,
            moved.replace("wave: {file: demo_wave.bvh,", "wave: {file: demo_wave.bvh, frames: [1, 120],"),
        ),
        out,
    )
    assert sorted(calls) == sorted(
        [
            ("wave", "I", 0.5),
            ("wave", "I", 1.0),
            ("wave", "N", 1.0),
            ("wave", "A", 1.0),
            ("wave", "instructor", 0.0),  # once: the pilot's and main's are one video
        ]
    )


def test_shards_cover_every_stimulus_once_and_merge(tmp_path, calls):
    path, out = _study(tmp_path), tmp_path / "out"
    cfg = load_study(path)
    from rlfd_study.study.blinding import study_secret

    plan = plan_study(cfg, secret=study_secret(out))
    one, two = select(plan, shard=(1, 2)), select(plan, shard=(2, 2))
    ids = [s.stimulus_id for s in one + two]
    assert sorted(ids) == sorted(s.stimulus_id for s in plan) and len(set(ids)) == len(ids) == 9
    first = _render(path, out, shard=(1, 2))
    assert first.merged is None and not (out / "stimuli.csv").exists() and len(first.missing) == 4
    assert {r["stimulus_id"] for r in read_manifest(out / "stimuli.shard-1-of-2.csv")} == {
        s.stimulus_id for s in one
    }
    second = _render(path, out, shard=(2, 2))
    # 8 renders: the wave instructor clip of one phase is a copy of the other's, in either shard
    assert second.merged == out / "stimuli.csv" and len(calls) == 8 and len(first.shared + second.shared) == 1
    assert sorted(r["stimulus_id"] for r in read_manifest(out / "stimuli.csv")) == sorted(ids)
    assert len(_render(path, out).skipped) == 9  # the unsharded run sees the shards' videos


def test_only_filters_by_phase_skill_mode_or_key(tmp_path, calls):
    path, out = _study(tmp_path), tmp_path / "out"
    _render(path, out, only="pilot")
    assert sorted(calls) == [("wave", "I", 0.5), ("wave", "I", 1.0), ("wave", "instructor", 0.0)]
    calls.clear()
    _render(path, out, only="main:wave2:*")  # its key main:wave2:instructor matches too
    assert sorted(calls) == [("wave2", "A", 1.0), ("wave2", "N", 1.0), ("wave2", "instructor", 0.0)]
    from rlfd_study.errors import InputError

    with pytest.raises(InputError, match="matches no stimulus"):
        _render(path, out, only="juggling")


def test_shard_option_and_thread_split():
    assert parse_shard("2/4") == (2, 4)
    from rlfd_study.errors import InputError

    for bad in ("0/2", "3/2", "a/b", "1"):
        with pytest.raises(InputError):
            parse_shard(bad)
    assert (
        threads_per_job(2, cores=16) == 8
        and threads_per_job(4, cores=2) == 1
        and threads_per_job(1, cores=2) == 2
    )


def test_instructor_clips_follow_the_switch_and_only_instructor_selects_them(tmp_path, calls):
    off = _study(tmp_path, STUDY + "survey: {instructor_first: false}\n")
    assert [s.role for s in plan_study(load_study(off))] == ["robot"] * 6
    path, out = _study(tmp_path), tmp_path / "out"
    s = _render(path, out, only="instructor")
    assert sorted(calls) == [("wave", "instructor", 0.0), ("wave2", "instructor", 0.0)] and len(s.shared) == 1


def test_render_without_jobs_says_how_many_it_chose_and_why(tmp_path, calls, monkeypatch):
    from typer.testing import CliRunner

    from rlfd_study.cli import app
    from rlfd_study.study import job_count as jobs

    monkeypatch.setattr(jobs, "usable_cores", lambda: 1)  # one job: the fake render stays in this process
    monkeypatch.setattr(jobs, "available_memory", lambda: 4 * jobs.GIB)
    path, out = _study(tmp_path), tmp_path / "out"
    res = CliRunner().invoke(app, ["render", str(path), "--out", str(out), "--no-progress"])
    assert res.exit_code == 0, res.output
    line = "jobs: 1 (1 core, 4.0 GiB available, ~1.0 GiB per worker, 8 videos to render; --jobs N to choose)"
    assert res.output.splitlines().count(line) == 1, res.output
    assert len(calls) == 8
    res = CliRunner().invoke(
        app, ["render", str(path), "--out", str(out), "--no-progress", "--force", "--jobs", "1"]
    )
    assert res.exit_code == 0 and "jobs:" not in res.output, res.output  # --jobs N: as given
    assert len(calls) == 16


@pytest.mark.slow
def test_real_render_in_two_spawned_workers_passes_the_output_check(tmp_path):
    """The real pipeline through --jobs 2 (spawn), then `manifest check` decodes every video."""
    from rlfd_study.platforms import PLATFORMS
    from rlfd_study.study.manifest import check_outputs

    text = STUDY.replace("pilot: {skills: [wave], delays: [0.5, 1.0], participants: 2}", "pilot: null")
    text = text.replace(
        "main: {skills: [wave, wave2], modes: [N, A], participants: 4}",
        "main: {skills: [wave], modes: [N, AI], participants: 2}",
    )
    text = text.replace("seconds: 1.0", "seconds: 0.5")
    out = tmp_path / "out"
    s = _render(_study(tmp_path, text), out, jobs=2)
    assert len(s.rendered) == 3 and s.merged
    done, problems = check_outputs(out, list(PLATFORMS.values()))
    assert problems == [], problems
    rows = read_manifest(out / "stimuli.csv")
    assert {r["frames"] for r in rows} == {15} and {r["mode"] for r in rows} == {"N", "AI", ""}
    assert sorted(r["role"] for r in rows) == ["instructor", "robot", "robot"]
    for r in rows:  # nothing in the file itself names the condition (container tags, x264 SEI)
        data = (out / r["file"]).read_bytes()
        assert not any(w in data for w in (b"wave", b"mode", b"delay", b"main", b"stimul")), r["file"]


def test_stale_videos_are_listed_then_pruned_and_stale_batches_warned(tmp_path, calls):
    from rlfd_study.platforms import get_platform

    path, out = _study(tmp_path), tmp_path / "out"
    _render(path, out)
    before = {p.name for p in (out / "videos").iterdir()}
    (out / "mturk_batch_main.csv").write_text(
        "participant_id,video_url_1\nmain_001,https://x.org/aaaaaaaaaaaa.mp4\n"
    )
    logs: list[str] = []
    moved = _study(tmp_path, STUDY.replace("start_s: 1.0", "start_s: 1.5"))
    mturk = get_platform("mturk")
    s = render_study(load_study(moved), out, RunRequest(progress=False, log=logs.append, participants=mturk))
    assert len(s.orphans) == 3  # wave2's N and A videos and its instructor clip, from the old range
    assert any(
        "videos/ holds 3 video(s) the study no longer has" in line and "--prune" in line for line in logs
    ), logs
    assert any(
        "mturk_batch_main.csv: stale: names 1 video(s) the study no longer has" in line for line in logs
    ), logs
    assert before <= {p.name for p in (out / "videos").iterdir()}  # listed, not removed
    logs.clear()
    s = render_study(
        load_study(moved), out, RunRequest(progress=False, log=logs.append, prune=True, participants=mturk)
    )
    left = {p.stem for p in (out / "videos").iterdir()}
    assert s.pruned and left == {r["stimulus_id"] for r in read_manifest(out / "stimuli.csv")}
    assert any(line.startswith("removed 3 video(s) the study no longer has") for line in logs), logs
    # a batch that names only current videos but is older than the study file: a warning
    import os

    ids = sorted(left)
    (out / "mturk_batch_main.csv").write_text(
        f"participant_id,video_url_1\nmain_001,https://x.org/{ids[0]}.mp4\n"
    )
    os.utime(out / "mturk_batch_main.csv", (1, 1))
    logs.clear()
    render_study(load_study(moved), out, RunRequest(progress=False, log=logs.append, participants=mturk))
    assert any("mturk_batch_main.csv: older than" in line for line in logs), logs


def test_upload_list_is_exactly_each_rows_video_and_poster(tmp_path, calls):
    from typer.testing import CliRunner

    from rlfd_study.cli import app

    path, out = _study(tmp_path), tmp_path / "out"
    _render(path, out)
    runner = CliRunner()
    res = runner.invoke(app, ["upload-list", str(out)])
    assert res.exit_code == 2 and ".poster.png is missing" in res.output  # the fake render writes no posters
    rows = read_manifest(out / "stimuli.csv")
    for r in rows:
        (out / r["file"]).with_name(r["stimulus_id"] + ".poster.png").write_bytes(b"png")
        (out / r["file"]).with_name(r["stimulus_id"] + ".sheet.png").write_bytes(b"png")
    res = runner.invoke(app, ["upload-list", str(out)])
    assert res.exit_code == 0, res.output
    listed = sorted(Path(line).name for line in res.output.splitlines())
    assert listed == sorted(
        [r["stimulus_id"] + ".mp4" for r in rows] + [r["stimulus_id"] + ".poster.png" for r in rows]
    )
    res = runner.invoke(app, ["upload-list", str(out), "--copy", str(tmp_path / "host")])
    assert res.exit_code == 0 and sorted(p.name for p in (tmp_path / "host").iterdir()) == listed
    assert (out / "blinding.secret").is_file() and "blinding" not in res.output


def test_review_files_of_an_older_folder_are_flagged_then_moved_out_of_videos(tmp_path, calls):
    from rlfd_study.study import outputs
    from rlfd_study.study.manifest import check_outputs

    path, out = _study(tmp_path), tmp_path / "out"
    _render(path, out)
    rows = read_manifest(out / "stimuli.csv")
    old = [out / "videos" / f"{r['stimulus_id']}{suf}" for r in rows for suf in (".sheet.png", ".scene.xml")]
    for p in old:  # the layout before review/: the sheets and scenes beside the videos
        p.write_bytes(b"review")
    _, problems = check_outputs(out)
    flagged = [p.message for p in problems if "review file(s)" in p.message]
    assert (
        len(flagged) == 1 and f"{len(old)} review file(s) (contact sheets, scenes) in videos/" in flagged[0]
    )
    assert "`rlfd-study render STUDY` moves them to review/" in flagged[0]
    logs: list[str] = []
    s = render_study(load_study(path), out, RunRequest(progress=False, log=logs.append))
    assert s.rendered == [] and len(s.skipped) == len(rows)  # still recognised as done
    assert any(line.startswith(f"moved {len(old)} review file(s)") for line in logs), logs
    assert outputs.review_files_in_videos(out) == [] and not any(p.exists() for p in old)
    assert sorted(p.name for p in (out / "review").iterdir()) == sorted(p.name for p in old)
    _, problems = check_outputs(out)
    assert not [p for p in problems if "review file(s)" in p.message]
    # an orphan's review files go with it
    found = outputs.orphans(out, set())
    sid = rows[0]["stimulus_id"]
    assert {p.name for p in found[sid]} == {f"{sid}.mp4", f"{sid}.sheet.png", f"{sid}.scene.xml"}
