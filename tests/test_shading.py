"""No shadow acne at the default settings: a zoomed frame of the instructor's shirt, rendered
with and without shadows, measured by rlfd_study.render.shading.speckle_fraction (specks and
saw-teeth narrower than ~2 px in the shadow factor; real shadow regions and edges survive the
median and do not count). The zoomed frame is the bundled demo figure's right side, arm
hanging by the body, seen from the audience side: where the old light (zfar 40, shadowclip
1.2, key from straight across the camera side) streaked the shirt. Figures: old 0.8-2.7 % of
shirt/skin pixels, now 0.7-1.1 % (shadow map 1024; 0.6-1.0 % at 2048); the CMU boxer's shirt in the same view 0.4-0.5 % -> 0.3 %."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from rlfd_study.render.shading import speckle_fraction
from rlfd_study.robot.registry import load_robot

pytest.importorskip("mujoco")


OLD_KEY = ('pos="{kx} -2.0 6.0" dir="1.5 2.0 -6.0"', 'pos="{kx} -3.5 5.5" dir="1.0 3.5 -5.5"')


def _frames(monkeypatch, old=False, shadows=True):
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render import pipeline as P
    from rlfd_study.render import scene as S
    from rlfd_study.render.cameras import CameraView

    STAND_INIT = load_robot("pepper").rest_pose
    from tests.conftest import REPO

    if old:  # the earlier shadow settings: short depth range, wide frustum, key light from the side
        monkeypatch.setattr(S, "ZFAR", 40)
        monkeypatch.setattr(S, "SHADOWCLIP", 1.2)
        assert OLD_KEY[0] in S._STAGE
        monkeypatch.setattr(S, "_STAGE", S._STAGE.replace(*OLD_KEY))  # kx was d/2 - 1: 0.5 m off, same look
    if not shadows:
        monkeypatch.setattr(S, "_STAGE", S._STAGE.replace('castshadow="true"', 'castshadow="false"'))
    motion = load_motion(REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh").resample(30.0)
    actors = P.default_actors(motion, 2.0, robot=load_robot("pepper"))
    close = CameraView("custom", (0.6, -1.3, 1.3), (0.0, 0.0, 1.2), 35.0)  # the shirt, zoomed
    settings = P.RenderSettings(width=480, height=360)
    scene = P.stimulus_scene(P.Staging(close, actors=actors), settings)
    qpos = P.frame_qpos(
        scene, actors, SimpleNamespace(angles=np.repeat(STAND_INIT[None], motion.n_frames, 0))
    )
    picks = np.linspace(0, motion.n_frames - 1, 4).astype(int)
    frames = list(P.render_frames(scene, qpos[picks], settings))
    monkeypatch.undo()
    return frames


def test_shirt_has_no_shadow_acne(monkeypatch):
    unlit = _frames(monkeypatch, shadows=False)
    lit = _frames(monkeypatch)
    old = _frames(monkeypatch, old=True)
    now = [speckle_fraction(a, b) for a, b in zip(lit, unlit)]
    before = [speckle_fraction(a, b) for a, b in zip(old, unlit)]
    assert max(now) < 0.012, now  # a few isolated pixels at most
    # the measure sees the acne of the old settings (streaks on 2-3 % of the shirt): it can fail.
    # At the default 1024 shadow map (render/quality.py) the shirt measures 0.7-1.1 %, against
    # 0.6-1.0 % at 2048 and 2.2 % with the old light and depth range: more than twice as clean.
    assert np.mean(before) > 0.012 and np.mean(before) > 2.0 * np.mean(now), (before, now)


#: views around the stage where MuJoCo's plane floor shadowed itself at a few isolated texels
SELF_SHADOW_VIEWS = [(0.3, -2.2), (1.5, -2.5), (-0.5, -2.5), (3.5, -1.0)]


def _floor_self_shadow_pixels(monkeypatch, plane: bool) -> int:
    """Pixels of 640x360 frames from :data:`SELF_SHADOW_VIEWS` that change when the floor casts
    no shadow (its scene geom made decor, which MuJoCo leaves out of the shadow map): the
    floor's shadow on itself."""
    import mujoco

    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render import pipeline as P
    from rlfd_study.render import scene as S
    from rlfd_study.render.cameras import CameraView
    from tests.conftest import REPO

    if plane:  # the floor as it was: a plane, drawn as a grid of 0.1 m quads
        box = 'type="box" size="30 30 {floor_half}" pos="0 0 -{floor_half}"'
        assert box in S._STAGE
        monkeypatch.setattr(S, "_STAGE", S._STAGE.replace(box, 'type="plane" size="30 30 0.1"'))
    motion = load_motion(REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh").resample(30.0)
    actors = P.default_actors(motion, 2.0, robot=load_robot("pepper"))
    settings = P.RenderSettings(width=640, height=360)
    changed = 0
    for x, y in SELF_SHADOW_VIEWS:
        view = CameraView("custom", (x, y, 0.88), (1.0, 0.0, 0.75), 45.0)
        scene = P.stimulus_scene(P.Staging(view, actors=actors), settings)
        model = scene.model
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        renderer = mujoco.Renderer(model, settings.height, settings.width)
        frames = []
        for casts in (True, False):
            renderer.update_scene(data, camera=scene.camera_id)
            if not casts:
                geoms = renderer.scene.geoms[: renderer.scene.ngeom]
                floor = next(
                    g
                    for g in geoms
                    if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid == model.geom("floor").id
                )
                floor.category = mujoco.mjtCatBit.mjCAT_DECOR
            frames.append(renderer.render().astype(int))
        renderer.close()
        changed += int(np.sum(np.abs(frames[0] - frames[1]).max(axis=2) > 3))
    monkeypatch.undo()
    return changed


def test_the_floor_casts_no_speck_on_itself(monkeypatch):
    """A plane floor darkened single pixels of itself in the key light's shadow map (a
    two-pixel speck near (300, 262) of every 640x360 staged boxing frame); the box floor none."""
    assert _floor_self_shadow_pixels(monkeypatch, plane=False) == 0
    assert _floor_self_shadow_pixels(monkeypatch, plane=True) > 0  # the measure sees the old floor's specks
