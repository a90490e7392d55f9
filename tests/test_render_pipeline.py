"""From a motion and a robot trajectory to a stimulus: poses per mode, identical reruns,
sidecar files, interrupted renders, and the render-one command."""

from __future__ import annotations

import hashlib
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import av
import numpy as np
import pytest
from render_cli import render_one_argv

from rlfd_study.render.gl import import_mujoco
from rlfd_study.robot.registry import load_robot

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"
TRACKED = ["lhand", "rhand", "head", "lfoot", "rfoot"]
SIZE = (160, 90)


@pytest.fixture(scope="module")
def motion():
    from rlfd_study.mocap.load import load_motion

    return load_motion(DEMO).clip_seconds(0.0, 1.5)  # 45 frames at 30 fps, the arm rising


def _trajectory(motion, mode, seed=3, keep_particles=False):
    from rlfd_study.engagement.attention import FilterSettings
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.engagement.settings import EngagementSettings

    return robot_trajectory(
        motion,
        mode,
        TrajectorySettings(
            delay_s=0.5,
            fps=motion.fps,
            engagement=EngagementSettings(filters=FilterSettings(particles=100)),
            tracked=TRACKED,
            seed=seed,
            distance_m=2.0,
            keep_particles=keep_particles,
        ),
    )


def _render(motion, traj, out, **kw):
    from rlfd_study.render.pipeline import RenderSettings, render_clip

    return render_clip(motion, traj, out, RenderSettings(width=SIZE[0], height=SIZE[1]), **kw)


def _decoded_hashes(path: Path) -> list[str]:
    with av.open(str(path)) as c:
        return [hashlib.sha256(f.to_ndarray(format="rgb24").tobytes()).hexdigest() for f in c.decode(video=0)]


def test_clip_decodes_as_h264_with_the_expected_frames_and_sidecars(motion, tmp_path):
    out = tmp_path / "stim.mp4"
    seen = []
    info = _render(motion, _trajectory(motion, "AI"), out, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (45, 45) and len(seen) == 45
    assert (info.frames, info.fps, info.width, info.height) == (45, 30.0, 160, 90)
    assert info.duration_s == pytest.approx(1.5)
    assert info.bytes == out.stat().st_size and info.sha256 == hashlib.sha256(out.read_bytes()).hexdigest()
    with av.open(str(out)) as c:
        s = c.streams.video[0]
        assert s.codec_context.name == "h264" and s.format.name == "yuv420p"
        assert (s.width, s.height, s.average_rate, s.frames) == (160, 90, 30, 45)
        assert float(c.duration / av.time_base) == pytest.approx(1.5, abs=1 / 30)
        assert sum(1 for _ in c.decode(video=0)) == 45
    # sidecars: scene with its camera, poster = first frame, contact sheet
    assert info.scene_xml == tmp_path / "stim.scene.xml" and info.scene_xml.is_file()
    mujoco = import_mujoco()
    model = mujoco.MjModel.from_xml_path(str(info.scene_xml))
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "stimulus") >= 0
    from PIL import Image

    poster = np.asarray(Image.open(info.poster))
    assert poster.shape == (90, 160, 3)
    with av.open(str(out)) as c:
        first = next(c.decode(video=0)).to_ndarray(format="rgb24")
    assert np.abs(first.astype(int) - poster).mean() < 6  # the poster is frame 0 (up to H.264 loss)
    sheet = Image.open(info.contact_sheet)
    assert sheet.width > 5 * 160 and sheet.height > 90
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "stim.mp4",
        "stim.poster.png",
        "stim.scene.xml",
        "stim.sheet.png",
    ]


def test_mode_changes_pepper_never_the_instructor(motion):
    from rlfd_study.render.pipeline import RenderSettings, Staging, default_actors, frame_qpos, stimulus_scene

    mujoco = import_mujoco()
    actors = default_actors(motion, 2.0, robot=load_robot("pepper"))
    scene = stimulus_scene(Staging("staged", actors=actors), RenderSettings(width=160, height=90))
    model, data = scene.model, mujoco.MjData(scene.model)
    inst_bodies = [b for b in range(model.nbody) if model.body(b).name.startswith("instructor/")]
    poses, turns = {}, {}
    for mode in ("N", "A", "I", "AI"):
        qpos = frame_qpos(scene, actors, _trajectory(motion, mode))
        xpos, xquat = [], []
        for q in qpos:
            data.qpos[:] = q
            mujoco.mj_kinematics(model, data)
            xpos.append(data.xpos.copy())
            xquat.append(data.xquat.copy())
        poses[mode], turns[mode] = np.array(xpos), np.array(xquat)
    for mode in ("A", "I", "AI"):
        np.testing.assert_array_equal(poses[mode][:, inst_bodies], poses["N"][:, inst_bodies])
    # Pepper's hands: still in N, following the instructor's raised arm in I (after the delay)
    hands = [model.body("pepper/l_wrist").id, model.body("pepper/r_wrist").id]
    moved = np.linalg.norm(poses["I"][:, hands] - poses["N"][:, hands], axis=-1).max()
    assert moved > 0.05, moved
    assert np.ptp(poses["N"][:, hands], axis=0).max() < 1e-9  # N: the arms do not move
    head = model.body("pepper/Head").id  # A: the gaze follows the attended joint, N: the face
    assert np.abs(turns["A"][:, head] - turns["N"][:, head]).max() > 0.05
    assert np.array_equal(turns["N"][:, inst_bodies], turns["I"][:, inst_bodies])


def test_same_inputs_give_identical_frames_and_files(motion, tmp_path):
    a = _render(motion, _trajectory(motion, "AI", seed=7), tmp_path / "a.mp4")
    b = _render(motion, _trajectory(motion, "AI", seed=7), tmp_path / "b.mp4")
    assert _decoded_hashes(a.path) == _decoded_hashes(b.path)
    assert a.sha256 == b.sha256
    # and the frames do depend on the mode
    c = _render(motion, _trajectory(motion, "N", seed=7), tmp_path / "c.mp4")
    assert _decoded_hashes(c.path)[-1] != _decoded_hashes(a.path)[-1]


def test_debug_overlay_changes_the_picture(motion, tmp_path):
    from rlfd_study.render.pipeline import (
        RenderSettings,
        Staging,
        default_actors,
        frame_qpos,
        render_frames,
        stimulus_scene,
    )

    traj = _trajectory(motion, "A", keep_particles=True)
    actors = default_actors(motion, 2.0, robot=load_robot("pepper"))
    scene = stimulus_scene(Staging("staged", actors=actors), RenderSettings(width=160, height=90))
    q = frame_qpos(scene, actors, traj)[20:22]
    sub = type(traj)(
        **{
            **traj.__dict__,
            "attention_point": traj.attention_point[20:22],
            "particles": traj.particles[20:22],
        }
    )
    plain = list(render_frames(scene, q, RenderSettings(width=160, height=90)))
    debug = list(render_frames(scene, q, RenderSettings(width=160, height=90, debug_overlay=True), sub))
    assert all(np.abs(p.astype(int) - d).sum() > 0 for p, d in zip(plain, debug))


def test_exception_mid_render_leaves_no_file(motion, tmp_path):
    out = tmp_path / "x.mp4"

    def stop(done, total):
        if done == 10:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _render(motion, _trajectory(motion, "I"), out, progress=stop)
    assert list(tmp_path.iterdir()) == []


_KILLED = textwrap.dedent("""
    import sys
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.render.pipeline import RenderSettings, render_clip
    m = load_motion(sys.argv[1])
    settings = TrajectorySettings(delay_s=0.5, fps=m.fps, tracked=["lhand"], seed=0, distance_m=2.0)
    traj = robot_trajectory(m, "I", settings)
    def progress(done, total):
        if done == 20:
            print("RENDERING", flush=True)
    render_clip(m, traj, sys.argv[2], RenderSettings(width=160, height=90), progress=progress)
""")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killed_render_leaves_no_file_under_the_final_name(tmp_path, sig):
    out = tmp_path / "killed.mp4"
    proc = subprocess.Popen(
        [sys.executable, "-c", _KILLED, str(DEMO), str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        cwd=REPO,
    )
    try:
        assert proc.stdout.readline().strip() == "RENDERING"
        time.sleep(0.2)
        assert proc.poll() is None, "the render finished before it could be killed"
        proc.send_signal(sig)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert not out.exists()
    assert not (tmp_path / "killed.poster.png").exists()


# -- the study-level entry and the command ----------------------------------------------------

STUDY = """
name: render test
seed: 5
mocap: {{dir: {mocap}}}
skills:
  wave: {{file: demo_wave.bvh, tracked: [lhand, rhand, head], end_s: 1.0}}
render: {{width: 160, height: 90, crf: 23}}
pilot: null
main: {{skills: [wave], delay: 0.5}}
"""


@pytest.fixture()
def study(tmp_path):
    pytest.importorskip("rlfd_study.study.skills", reason="the study layer's skill_motion is not built yet")
    path = tmp_path / "study.yaml"
    path.write_text(STUDY.format(mocap=REPO / "mocap"))
    return path


def test_render_stimulus_from_a_study(study, tmp_path):
    from rlfd_study.study.config import load_study
    from rlfd_study.study.stimulus import StimulusOverrides, StimulusRequest, render_stimulus

    cfg = load_study(study)
    request = StimulusRequest("wave", "AI", 0.5, cfg.seed)
    info = render_stimulus(cfg, request, tmp_path / "s.mp4", overrides=StimulusOverrides(seconds=0.5))
    assert (info.frames, info.width, info.height) == (15, 160, 90)
    again = render_stimulus(cfg, request, tmp_path / "t.mp4", overrides=StimulusOverrides(seconds=0.5))
    assert again.sha256 == info.sha256


def test_render_one_command(study, tmp_path):
    from typer.testing import CliRunner

    from rlfd_study.cli import app

    out = tmp_path / "one.mp4"
    options = ("--seconds", "0.5", "--size", "96x54", "--camera", "side")
    res = CliRunner().invoke(app, render_one_argv(study, "I", out, *options))
    assert res.exit_code == 0, res.output
    assert "15 frames" in res.output and "frames per second" in res.output
    with av.open(str(out)) as c:
        assert (c.streams.video[0].width, c.streams.video[0].height) == (96, 54)
    for bad, field in (
        (["--mode", "X"], "--mode"),
        (["--size", "95x54"], "--size"),
        (["--camera", "top"], "--camera"),
    ):
        res = CliRunner().invoke(app, render_one_argv(study, "I", tmp_path / "b.mp4", *bad))
        assert res.exit_code == 2 and field in res.output, res.output
    res = CliRunner().invoke(app, render_one_argv(study, "I", tmp_path / "b.mp4", skill="nope"))
    assert res.exit_code == 2 and "nope" in res.output
    assert not (tmp_path / "b.mp4").exists()
