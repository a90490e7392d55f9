"""Render quality settings: the FXAA edge filter and the settings reaching MuJoCo's scene."""

from __future__ import annotations

import numpy as np
import pytest

from rlfd_study.render.quality import ANTIALIAS, fxaa, msaa_samples, post_filter
from rlfd_study.robot.registry import load_robot


def _staircase(h: int = 64, w: int = 64, slope: float = 0.3) -> np.ndarray:
    """A hard (aliased) dark-on-light edge of a shallow slope: the staircase FXAA is for."""
    img = np.full((h, w, 3), 220, np.uint8)
    for y in range(h):
        img[y, : int(10 + slope * y)] = 30
    return img


def test_fxaa_softens_an_aliased_edge_and_nothing_else():
    img = _staircase()
    out = fxaa(img)
    assert out.shape == img.shape and out.dtype == np.uint8
    changed = np.any(out != img, axis=2)
    assert changed.sum() > 20  # the staircase pixels got intermediate values
    inter = out[changed][:, 0]
    assert ((inter > 35) & (inter < 215)).mean() > 0.8
    # only pixels next to the edge change; flat areas keep their bytes
    edge = np.zeros_like(changed)
    for y in range(img.shape[0]):
        x = int(10 + 0.3 * y)
        edge[y, max(0, x - 3) : x + 3] = True
    assert not (changed & ~edge).any()


def test_fxaa_leaves_faint_texture_and_is_deterministic():
    rng = np.random.default_rng(0)
    faint = (180 + rng.integers(0, 6, size=(48, 48, 3))).astype(np.uint8)  # like the floor's checker
    assert np.array_equal(fxaa(faint), faint)
    img = _staircase()
    assert np.array_equal(fxaa(img), fxaa(img.copy()))
    with pytest.raises(ValueError):
        fxaa(img[..., 0])


def test_antialias_names_map_to_samples_and_filters():
    assert set(ANTIALIAS) == {"fxaa", "msaa4", "none"}
    assert (msaa_samples("msaa4"), msaa_samples("fxaa"), msaa_samples("none")) == (4, 0, 0)
    assert (msaa_samples(True), msaa_samples(False)) == (4, 0)
    assert post_filter("fxaa") is fxaa and post_filter("msaa4") is None and post_filter(True) is None


def _demo_motion(repo, seconds):
    from rlfd_study.mocap.load import load_motion

    path = next(
        p
        for p in (repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh", repo / "mocap" / "demo_wave.bvh")
        if p.exists()
    )
    return load_motion(path).resample(30.0).clip_seconds(0.0, seconds)


def test_scene_carries_the_settings(repo):
    from rlfd_study.render.pipeline import RenderSettings, Staging, default_actors, stimulus_scene

    motion = _demo_motion(repo, 0.2)
    staging = Staging("staged", actors=default_actors(motion, 2.0, robot=load_robot("pepper")))
    for antialias, shadow, samples in (("msaa4", 1024, 4), ("fxaa", 2048, 0)):
        settings = RenderSettings(width=320, height=180, antialias=antialias, shadow_size=shadow)
        scene = stimulus_scene(staging, settings)
        assert scene.model.vis.quality.offsamples == samples
        assert scene.model.vis.quality.shadowsize == shadow
        assert f'shadowsize="{shadow}"' in scene.xml  # the written scene reproduces it


def test_study_config_reaches_the_renderer(repo, tmp_path):
    from rlfd_study.study.config import load_study

    cfg = load_study(repo / "configs" / "smoke.yaml")
    assert cfg.render.antialias == "fxaa"
    text = (
        (repo / "configs" / "smoke.yaml")
        .read_text()
        .replace("  crf: 28\n", "  crf: 28\n  antialias: bogus\n")
    )
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("../mocap", str(repo / "mocap")))
    from rlfd_study.errors import InputError

    with pytest.raises(InputError) as err:
        load_study(bad)
    assert "antialias" in str(err.value)


def test_window_rendering_matches_whole_frames(repo):
    """Frames rendered through the moving window are the whole frames (a few edge pixels
    may round the other way), and the window holds every actor pixel of every frame."""
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.render.gl import import_mujoco, make_renderer
    from rlfd_study.render.partial import WindowRenderer, moving_windows, window_fraction
    from rlfd_study.render.pipeline import RenderSettings, Staging, default_actors, frame_qpos, stimulus_scene

    mujoco = import_mujoco()
    motion = _demo_motion(repo, 1.0)
    traj = robot_trajectory(
        motion, "AI", TrajectorySettings(delay_s=0.5, fps=30.0, tracked=["head", "lhand", "rhand"], seed=0)
    )
    actors = default_actors(motion, 2.0, robot=load_robot("pepper"))
    w, h = 320, 180
    scene = stimulus_scene(
        Staging("front", actors=actors), RenderSettings(width=w, height=h, antialias="none")
    )
    qpos = frame_qpos(scene, actors, traj)[::3]
    qpos[1::2, 1] += 0.5  # the instructor jumps half a metre sideways and back: each window must cover both
    windows = moving_windows(scene, qpos, w, h, margin=4)  # a small margin: a window too small shows
    assert windows is not None and tuple(windows[0]) == (0, 0, w, h)  # the first frame whole
    x0, y0, ww, wh = windows.T
    assert (0 <= x0).all() and (0 <= y0).all() and (x0 + ww <= w).all() and (y0 + wh <= h).all()
    # the front view leaves floor and backdrop beside the actors
    assert window_fraction(windows[1:], w, h) < 0.85 and (ww[1:] * wh[1:] < 0.85 * w * h).any()
    data = mujoco.MjData(scene.model)
    r = make_renderer(scene.model, w, h)
    seg = make_renderer(scene.model, w, h)
    seg.enable_segmentation_rendering()
    part = WindowRenderer(r, w, h, windows)
    whole, windowed, actor_px = [], [], []
    names = [scene.model.body(b).name for b in range(scene.model.nbody)]
    actor_geoms = np.flatnonzero(
        np.array([n.startswith(("instructor/", "pepper/")) for n in names])[scene.model.geom_bodyid]
    )
    try:
        for q in qpos:
            data.qpos[:] = q
            mujoco.mj_kinematics(scene.model, data)
            mujoco.mj_camlight(scene.model, data)
            r.update_scene(data, camera=scene.camera_id)
            whole.append(r.render().copy())
            r.update_scene(data, camera=scene.camera_id)
            windowed.append(part.render())
            seg.update_scene(data, camera=scene.camera_id)
            ids = seg.render()
            actor_px.append(
                (ids[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & np.isin(ids[..., 0], actor_geoms)
            )
    finally:
        r.close()
        seg.close()
    whole, windowed, actor_px = np.stack(whole), np.stack(windowed), np.stack(actor_px)
    differ = np.any(whole != windowed, axis=-1)
    assert differ.mean() < 1e-3, differ.mean()
    inside = np.zeros((len(qpos), h, w), bool)
    for t, (left, bottom, width, height) in enumerate(windows):
        inside[t, h - bottom - height : h - bottom, left : left + width] = True
    assert actor_px.any() and not (actor_px & ~inside).any()  # no actor pixel outside its frame's window
