"""Faults a lab meets, reproduced: stop signals to the process group (``--jobs 2`` and one
job), a killed parent, a full or read-only disk, two runs into one folder, hostile YAML.
Each asserts the exit code, the message and what is left on disk (and in the process table).

The real renders use ``configs/smoke.yaml`` cut to 64x36 pixels and 0.5 s per video.
"""

from __future__ import annotations

import errno
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from render_cli import render_one_argv
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.errors import InputError
from rlfd_study.study.manifest import read_manifest

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / "configs" / "smoke.yaml"
runner = CliRunner()


def tiny_study(tmp_path: Path, **edits: str) -> Path:
    """configs/smoke.yaml at 64x36, 0.5 s per video, paths made absolute (8 videos: 6 + 2 instructor)."""
    text = SMOKE.read_text()
    for old, new in {
        "width: 320": "width: 64",
        "height: 180": "height: 36",
        "seconds: 2.0": "seconds: 0.5",
        "particles: 200": "particles: 20",
        "dir: ../mocap": f"dir: {REPO / 'mocap'}",
        "dir: ../out/smoke": f"dir: {tmp_path / 'out'}",
        **edits,
    }.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "smoke.yaml"
    path.write_text(text)
    return path


def start(*args) -> subprocess.Popen:
    """``rlfd-study ARGS`` in its own process group (as a shell job or a scheduler runs it)."""
    return subprocess.Popen(
        [sys.executable, "-m", "rlfd_study.cli", *map(str, args)],
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=REPO,
    )


def wait_for(cond, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def parts(out: Path) -> list[Path]:
    d = out / "videos"
    return sorted(d.glob(".*.part.mp4")) + sorted(d.glob(".*.tmp")) if d.is_dir() else []


def n_rows(out: Path) -> int:
    try:
        return len(read_manifest(out / "stimuli.csv"))
    except InputError:
        return 0


def alive_in_group(pgid: int) -> list[int]:
    """Processes (not zombies) of a process group."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[2]) == pgid and fields[0] != "Z":
                found.append(int(entry))
    return found


def assert_nothing_partial(out: Path) -> None:
    """No temporary file; every MP4 in videos/ is a manifest row with its poster (none half-made)."""
    assert parts(out) == []
    ids = (
        {r["stimulus_id"] for r in read_manifest(out / "stimuli.csv")}
        if (out / "stimuli.csv").exists()
        else set()
    )
    for mp4 in (out / "videos").glob("*.mp4"):
        assert mp4.stem in ids and mp4.with_suffix(".poster.png").is_file(), mp4


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="process groups and /proc")
def test_sigint_with_two_jobs_stops_within_5s_a_killed_parent_takes_its_workers_and_the_rest_renders(
    tmp_path,
):
    study = tiny_study(
        tmp_path, **{"delays: [0.5, 1.0]": "delays: [0.5]", "modes: [N, A, I, AI]": "modes: [N, A]"}
    )
    out, total = tmp_path / "out", 5  # 3 robot videos and 2 instructor clips
    # 1. Ctrl-C (SIGINT to the whole group) while one video is done and another is being encoded
    p = start("render", study, "--jobs", "2", "--no-progress")
    wait_for(lambda: n_rows(out) >= 1 and parts(out), 150, "a finished video and one in progress")
    t0 = time.monotonic()
    os.killpg(p.pid, signal.SIGINT)
    time.sleep(0.05)
    try:  # an impatient second Ctrl-C during the clean-up changes nothing
        os.killpg(p.pid, signal.SIGINT)
    except ProcessLookupError:
        pass
    text, _ = p.communicate(timeout=30)
    elapsed = time.monotonic() - t0
    assert p.returncode == 130 and elapsed < 5, (p.returncode, elapsed, text)
    stops = [line for line in text.splitlines() if "stopped by" in line]
    assert (
        len(stops) == 1 and "stopped by SIGINT: kept" in stops[0] and "Run the same command again" in stops[0]
    )
    assert "Traceback" not in text
    wait_for(lambda: not alive_in_group(p.pid), 3, "the workers to exit")
    assert_nothing_partial(out)
    kept = n_rows(out)
    assert 1 <= kept < total
    # 2. the parent killed outright (kill -9, an OOM kill): its workers get the death signal
    p = start("render", study, "--jobs", "2", "--no-progress")
    wait_for(lambda: parts(out), 150, "a video in progress")
    os.kill(p.pid, signal.SIGKILL)
    p.communicate(timeout=10)
    wait_for(lambda: not alive_in_group(p.pid), 5, "the orphaned workers to die")
    try:
        wait_for(lambda: not parts(out), 3, "the workers to remove their temporary files")
    except AssertionError as exc:
        raise AssertionError(f"{exc}: {[p.name for p in parts(out)]}") from None
    # 3. what a harder kill leaves (planted) is removed by the next run, which renders only the rest
    missing = next(
        sid
        for sid in _plan_ids(study, out)
        if sid not in {r["stimulus_id"] for r in read_manifest(out / "stimuli.csv")}
    )
    (out / "videos" / f".{missing}.4242.part.mp4").write_bytes(b"half a video")
    before = n_rows(out)
    p = start("render", study, "--jobs", "2", "--no-progress")
    text, _ = p.communicate(timeout=300)
    assert p.returncode == 0, text
    assert "removed 1 temporary file(s) left by an interrupted run" in text
    # the rest: rendered, or copied when the other phase's instructor clip is done (shared_videos.py)
    made = re.search(r"rendered (\d+), (?:shared (\d+) \([^)]*\), )?skipped (\d+) finished", text)
    assert made and int(made.group(1)) + int(made.group(2) or 0) == total - before, text
    assert int(made.group(3)) == before, text
    assert n_rows(out) == total == len(_plan_ids(study, out))
    assert_nothing_partial(out)


def _plan_ids(study: Path, out: Path) -> list[str]:
    from rlfd_study.study.blinding import study_secret
    from rlfd_study.study.config import load_study
    from rlfd_study.study.plan import plan_study

    return sorted(
        s.stimulus_id for s in plan_study(load_study(study), hash_inputs=False, secret=study_secret(out))
    )


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="process groups and /proc")
@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_sigterm_and_sighup_with_one_job_abort_the_encode_and_exit_with_the_shell_code(tmp_path, sig, code):
    study, out = tiny_study(tmp_path, **{"seconds: 0.5": "seconds: 3.0"}), tmp_path / "out"
    p = start("render", study, "--no-progress", "--only", "main:*:N:*")
    wait_for(lambda: parts(out), 150, "the video in progress")
    t0 = time.monotonic()
    os.killpg(p.pid, sig)
    text, _ = p.communicate(timeout=30)
    assert p.returncode == code and time.monotonic() - t0 < 5, (p.returncode, text)
    assert f"stopped by {signal.Signals(sig).name}: kept 0 video(s)" in text and "Traceback" not in text
    assert parts(out) == [] and list((out / "videos").glob("*.mp4")) == []


def test_two_runs_into_one_folder_wait_for_each_other_and_keep_both_manifests(tmp_path):
    study, out = tiny_study(tmp_path), tmp_path / "out"
    a = start("render", study, "--no-progress", "--only", "pilot:*:I:0.5")
    time.sleep(0.5)  # a takes the lock first (or b does: either way one waits)
    b = start("render", study, "--no-progress", "--only", "main:*:N:*")
    ta, _ = a.communicate(timeout=300)
    tb, _ = b.communicate(timeout=300)
    assert a.returncode == 0 and b.returncode == 0, ta + tb
    assert "waiting for the other run writing to" in ta + tb
    rows = read_manifest(out / "stimuli.csv")
    assert sorted((r["phase"], r["mode"]) for r in rows) == [("main", "N"), ("pilot", "I")]
    # --no-wait refuses while another run holds the folder
    from rlfd_study.study.lock import output_lock

    with output_lock(out, command="test"):
        res = runner.invoke(app, ["render", str(study), "--no-wait", "--no-progress"])
    assert res.exit_code == 2 and "another run is writing to this folder" in res.output, res.output
    assert "command" not in res.output or "test" in res.output


def test_a_run_waiting_for_the_lock_proceeds_when_it_is_released(tmp_path, monkeypatch):
    from rlfd_study.study.lock import output_lock

    said, done = [], threading.Event()
    with output_lock(tmp_path, command="first"):

        def second():
            with output_lock(tmp_path, log=said.append, poll_s=0.02):
                done.set()

        t = threading.Thread(target=second)
        t.start()
        time.sleep(0.3)
        assert not done.is_set() and len(said) == 1 and "first" in said[0]
    t.join(5)
    assert done.is_set()


def test_a_live_runs_temporary_file_is_never_taken_for_a_leftover(tmp_path):
    """The cleanup rule: while any render into the folder holds the temporary-files lock
    (an unsharded run beside a shard, each with its own writer lock), no other run deletes
    a hidden ``.part.mp4``; once none does, the next run removes what a killed one left."""
    from rlfd_study.study.lock import temporary_files_lock

    study, out = tiny_study(tmp_path, **{"seconds: 2.0": "seconds: 0.3"}), tmp_path / "out"
    ids = _plan_ids(study, out)
    shard = sorted(ids)[::2]  # --shard 1/2: the 1st of every 2 ids in sorted order
    live = out / "videos" / f".{shard[0]}.4242.part.mp4"  # another process's
    live.parent.mkdir(parents=True)
    cleaned = []
    with temporary_files_lock(out, lambda: cleaned.append(True)) as alone:
        assert alone and cleaned == [True]
        live.write_bytes(b"half a video, still being written")
        with temporary_files_lock(out, lambda: cleaned.append(False)) as second_alone:
            assert not second_alone and cleaned == [True]  # a second holder does not clean
        res = runner.invoke(
            app, ["render", str(study), "--shard", "1/2", "--no-progress", "--only", shard[0]]
        )
        assert res.exit_code == 0, res.output
        assert live.exists() and "left by an interrupted run" not in res.output
    res = runner.invoke(app, ["render", str(study), "--shard", "1/2", "--no-progress", "--only", shard[0]])
    assert res.exit_code == 0 and not live.exists(), res.output
    assert "removed 1 temporary file(s) left by an interrupted run" in res.output


def test_an_unsharded_and_a_sharded_render_into_one_folder_both_succeed_as_one_run(tmp_path):
    """The real race (a job array's shard beside a top-up run), once: both runs succeed and
    the folder holds what a single run writes. (Repeated 20 times by hand for the change; one
    run here keeps the test cheap, and the cleanup rule above is what makes it hold.)"""
    import filecmp

    study = tiny_study(tmp_path, **{"seconds: 2.0": "seconds: 0.3"})
    out, single = tmp_path / "out", tmp_path / "single"
    a = start("render", study, "--no-progress", "--jobs", "1")
    b = start("render", study, "--no-progress", "--jobs", "1", "--shard", "1/2")
    ta, _ = a.communicate(timeout=600)
    tb, _ = b.communicate(timeout=600)
    assert a.returncode == 0 and b.returncode == 0, ta + tb
    single.mkdir()
    (single / "blinding.secret").write_bytes((out / "blinding.secret").read_bytes())  # the same ids
    c = start("render", study, "--no-progress", "--jobs", "1", "--out", single)
    tc, _ = c.communicate(timeout=600)
    assert c.returncode == 0, tc
    assert parts(out) == []
    cmp = filecmp.dircmp(out / "videos", single / "videos")
    assert not (cmp.left_only or cmp.right_only), (cmp.left_only, cmp.right_only)
    _, mismatch, errors = filecmp.cmpfiles(out / "videos", single / "videos", cmp.common_files, shallow=False)
    assert not mismatch and not errors, mismatch
    assert (out / "stimuli.csv").read_bytes() == (single / "stimuli.csv").read_bytes()


# -- full and read-only disks ------------------------------------------------------------------


@pytest.fixture()
def fake_render(monkeypatch):
    """render_stimulus/render_instructor replaced: small files, and an ENOSPC from the 2nd call on."""
    import hashlib
    from types import SimpleNamespace

    from rlfd_study.fileio import atomic_write_text, write_error
    from rlfd_study.render import pipeline
    from rlfd_study.study import stimulus

    calls = []

    def fake(cfg, request, out, **kw):
        mode, delay_s = request.mode, request.delay_s
        calls.append(out)
        out = Path(out)
        if len(calls) >= 2:
            raise write_error(out, OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), "cannot write the video")
        data = f"{mode}{delay_s}".encode()
        atomic_write_text(out, data.decode())
        atomic_write_text(out.with_name(out.stem + ".poster.png"), "p")
        return pipeline.VideoInfo(
            out, 15, 30.0, 64, 36, 0.5, hashlib.sha256(data).hexdigest(), len(data), out, out, out
        )

    monkeypatch.setattr(stimulus, "render_stimulus", fake)
    monkeypatch.setattr(
        stimulus,
        "render_instructor",
        lambda cfg, skill, out, **kw: fake(cfg, SimpleNamespace(skill=skill, mode="", delay_s=0.0), out),
    )
    return calls


def test_a_full_disk_stops_the_run_at_once_keeps_what_is_finished(tmp_path, fake_render):
    study, out = tiny_study(tmp_path), tmp_path / "out"
    # --jobs 1: rendered in this process, where the fake render is
    res = runner.invoke(app, ["render", str(study), "--no-progress", "--jobs", "1"])
    assert res.exit_code == 2, res.output
    assert "cannot write the video: No space left on device; the disk is full: free some space" in res.output
    # the one video rendered, and its copy when another phase shows it too (shared_videos.py)
    kept = re.search(r"\(stopped: (\d) video\(s\) finished in this run are kept", res.output)
    assert kept and int(kept.group(1)) in (1, 2) and "Traceback" not in res.output, res.output
    assert len(fake_render) == 2  # stopped at the first full-disk error, not one error per remaining video
    assert n_rows(out) == int(kept.group(1)) and parts(out) == []


def _mount_tmpfs(path: Path, options: str) -> None:
    path.mkdir(parents=True, exist_ok=True)
    if subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True
    ).returncode:
        pytest.skip("cannot mount a tmpfs here (needs root); the patched-writer test covers the logic")


def test_a_really_full_disk_in_a_real_render_leaves_nothing_partial(tmp_path):
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, "size=4m")
    try:
        study, out = (
            tiny_study(tmp_path, **{f"dir: {tmp_path / 'out'}": f"dir: {disk / 'out'}"}),
            disk / "out",
        )
        res = runner.invoke(app, ["render", str(study), "--no-progress", "--only", "main:*:N:*"])
        assert res.exit_code == 0, res.output
        free = os.statvfs(disk).f_bavail * os.statvfs(disk).f_frsize
        (disk / "filler").write_bytes(b"\0" * max(0, free - 24_000))  # room for less than one video's files
        res = runner.invoke(app, ["render", str(study), "--no-progress", "--only", "main:*:A:*"])
        assert res.exit_code == 2, res.output
        assert "No space left on device; the disk is full" in res.output and "Traceback" not in res.output
        assert n_rows(out) == 1  # the earlier video stays recorded
        (disk / "filler").unlink()
        assert_nothing_partial(out)
        assert sorted(p.name.split(".", 1)[1] for p in (out / "videos").iterdir()) == [
            "mp4",
            "poster.png",
        ]  # only the finished video's files
        assert sorted(p.name.split(".", 1)[1] for p in (out / "review").iterdir()) == [
            "scene.xml",
            "sheet.png",
        ]
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)


def test_a_read_only_or_wrong_output_path_is_refused_before_rendering(tmp_path):
    study = tiny_study(tmp_path)
    (tmp_path / "a-file").write_text("x")
    for out in (tmp_path / "a-file", tmp_path / "a-file" / "x"):  # the file itself, or a part of the path
        res = runner.invoke(app, ["render", str(study), "--out", str(out)])
        text = " ".join(res.output.split())
        assert res.exit_code == 2 and f"{tmp_path / 'a-file'}: --out: this is a file, not a folder" in text, (
            text
        )
        assert ("on the output folder's path" in text) == (out.name == "x") and "Not a directory" not in text
    t0 = time.monotonic()
    res = runner.invoke(app, render_one_argv(study, "N", tmp_path))
    assert res.exit_code == 2 and "is a directory" in res.output, res.output
    res = runner.invoke(app, render_one_argv(study, "N", tmp_path / "a-file" / "x.mp4"))
    assert res.exit_code == 2 and "is a file" in res.output and time.monotonic() - t0 < 20, res.output
    ro = tmp_path / "ro"
    _mount_tmpfs(ro, "ro,size=1m")
    try:
        res = runner.invoke(app, ["render", str(study), "--out", str(ro / "out")])
        assert (
            res.exit_code == 2
            and "read-only" in res.output
            and "choose a writable output folder" in res.output
        )
        res = runner.invoke(app, render_one_argv(study, "N", ro / "x.mp4"))
        assert res.exit_code == 2 and "read-only" in res.output, res.output
        res = runner.invoke(app, ["counterbalance", str(study), "--out", str(ro / "out")])
        assert res.exit_code == 2 and "read-only" in res.output, res.output
        assert os.listdir(ro) == []
    finally:
        subprocess.run(["umount", str(ro)], capture_output=True)


def test_a_write_error_in_an_atomic_write_is_an_input_error_and_leaves_no_temporary(tmp_path, monkeypatch):
    from rlfd_study import fileio

    real = os.replace

    def full(src, dst):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(InputError, match="the disk is full") as info:
        fileio.atomic_write_text(tmp_path / "x.csv", "a,b\n")
    monkeypatch.setattr(os, "replace", real)
    assert info.value.file == str(tmp_path / "x.csv") and os.listdir(tmp_path) == []


# -- hostile YAML -------------------------------------------------------------------------------


def _validate(path: Path):
    t0 = time.monotonic()
    res = runner.invoke(app, ["validate", str(path)])
    return res, time.monotonic() - t0


BOMB = "a: &a [x,x,x,x,x,x,x,x,x,x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{','.join(['*' + chr(97 + i)] * 10)}]\n" for i in range(9)
)


@pytest.mark.parametrize(
    "name, text, line, message",
    [
        (
            "bomb",
            "name: x\n" + BOMB,
            7,
            "the aliases (*name) expand the document by more than 1,000,000 values",
        ),
        (
            "one heavy key",
            "name: x\nskills: &s {"
            + ", ".join(f"k{i}: [1, 2, 3]" for i in range(2000))
            + "}\n"
            + "".join(f"c{i}: *s\n" for i in range(1000)),
            None,
            "expand the document",
        ),
        ("deep", "name: x\nskills: " + "[" * 5000 + "]" * 5000 + "\n", 2, "nested more than 64 levels deep"),
        ("recursive", "name: x\nskills: &a [1, *a]\n", 2, "recursive alias"),
    ],
)
def test_alias_bombs_and_deep_nesting_are_refused_quickly(tmp_path, name, text, line, message):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    res, seconds = _validate(path)
    assert res.exit_code == 2 and message in res.output and "Traceback" not in res.output, res.output
    if line is not None:
        assert f"s.yaml:{line}:" in res.output, res.output
    assert seconds < 10


def test_non_utf8_study_file_names_the_byte_and_line(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_bytes(SMOKE.read_bytes().replace(b"name: smoke", b"name: caf\xe9"))
    res, _ = _validate(path)
    offset = SMOKE.read_bytes().index(b"name: smoke") + len("name: caf")
    assert res.exit_code == 2, res.output
    line = SMOKE.read_bytes()[:offset].count(b"\n") + 1
    assert f"s.yaml:{line}: not UTF-8 text: byte {offset} (0xe9) cannot be decoded" in res.output, res.output


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("seed: 1", "seed: -1", "seed: Input should be greater than or equal to 0"),
        ("fps: 30", "fps: 1e308", "render.fps: Input should be less than or equal to 240"),
        (
            "particles: 200",
            "particles: 1000000000000",
            "engagement.particles: Input should be less than or equal to 100000",
        ),
        ("delay: 0.5", "delay: 1e300", "main.delay: Input should be less than or equal to 60"),
        ("delays: [0.5, 1.0]", "delays: [0.5, 1e300]", "pilot.delays[1]: a delay must be between 0 and 60 s"),
        ("width: 64", "width: 100000", "render.width: Input should be less than or equal to 7680"),
        (
            "tracked: [head, lhand, rhand, lwrist, rwrist]",
            "tracked: [head, lhand, head]",
            "skills.wave.tracked[2]: 'head' is listed twice",
        ),
        (
            "stand_in: generated demo motion",
            "stand_in: generated demo motion\n    start_s: 30",
            "start_s 30 s is past the clip's last frame",
        ),
        (
            "stand_in: generated demo motion",
            "stand_in: generated demo motion\n    end_s: 30",
            "end_s 30 s is past the end",
        ),
        (
            "file: demo_wave.bvh",
            "file: ../../../../etc/passwd",
            "'../../../../etc/passwd' is outside the MoCap folder",
        ),
        ("particles: 20", "particles: 20\n  correspondence: nowhere.yaml", "correspondence file not found"),
        (
            "stimuli_base_url: https://example.org/smoke/",
            "stimuli_base_url: https://example.org/s/?a=1&b=2",
            "has a query string or fragment, which would end up before the file name",
        ),
        (
            "stimuli_base_url: https://example.org/smoke/",
            "stimuli_base_url: 'https://example.org/\"><script>/'",
            "contains characters that must be escaped in a URL",
        ),
    ],
)
def test_validate_catches_what_render_would_meet(tmp_path, old, new, message):
    path = tiny_study(tmp_path, **{old: new})
    res, _ = _validate(path)
    assert res.exit_code == 2 and message in res.output and "Traceback" not in res.output, res.output


def test_files_outside_the_mocap_folder_only_when_allowed(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (outside / "wave.bvh").write_bytes(
        (REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh").read_bytes()
    )
    path = tiny_study(tmp_path, **{"file: demo_wave.bvh": f"file: {outside / 'wave.bvh'}"})
    res, _ = _validate(path)
    assert res.exit_code == 2 and "is outside the MoCap folder" in res.output
    path.write_text(path.read_text().replace("mocap:\n", "mocap:\n  allow_outside_dir: true\n"))
    res, _ = _validate(path)
    assert res.exit_code == 0, res.output


def test_signed_url_template_fills_the_name_in_the_batch(tmp_path):
    path = tiny_study(
        tmp_path,
        **{
            "stimuli_base_url: https://example.org/smoke/": "stimuli_base_url: 'https://cdn.example.org/s/{name}?sig=a%2Fb&exp=1'"
        },
    )
    res = runner.invoke(app, ["counterbalance", str(path), "--out", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    import csv

    with open(tmp_path / "o" / "mturk_batch_main.csv", newline="") as fh:
        row = next(csv.DictReader(fh))
    import re

    assert re.fullmatch(
        r"https://cdn\.example\.org/s/[0-9a-f]{12}\.mp4\?sig=a%2Fb&exp=1", row["video_url_1"]
    ), row


def test_a_template_with_only_the_id_is_refused_by_validate(tmp_path):
    """``{id}`` alone would give a video and its poster one URL (every poster an MP4)."""
    path = tiny_study(
        tmp_path,
        **{
            "stimuli_base_url: https://example.org/smoke/": "stimuli_base_url: 'https://cdn.example.org/s/{id}'"
        },
    )
    res = runner.invoke(app, ["validate", str(path)])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "smoke.yaml:" in text and "output.stimuli_base_url" in text, text
    assert "a template must hold {name}, the file name with its suffix" in text
    assert "a video and its poster get one URL" in text
