"""The stimulus scene: placement, cameras that frame both actors, the written MJCF, GL choice."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from rlfd_study.errors import InputError
from rlfd_study.render.cameras import PRESETS, CameraView, camera_view
from rlfd_study.render.gl import import_mujoco
from rlfd_study.robot.registry import load_robot

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"


@pytest.fixture(scope="module")
def demo_motion():
    from rlfd_study.mocap.load import load_motion

    return load_motion(DEMO)


def _scene(motion, camera="staged", distance=2.0, size=(320, 180)):
    from rlfd_study.render.pipeline import RenderSettings, Staging, default_actors, stimulus_scene

    actors = default_actors(motion, distance, robot=load_robot("pepper"))
    staging = Staging(camera, distance, actors)
    return stimulus_scene(staging, RenderSettings(width=size[0], height=size[1])), actors


def _project(view: CameraView, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points through the pinhole camera ``view``."""
    ax = np.asarray(view.xyaxes()).reshape(2, 3)
    right, up = ax
    back = np.cross(right, up)  # camera +z: it looks along -z
    rel = points - np.asarray(view.position)
    x, y, z = rel @ right, rel @ up, rel @ back
    assert np.all(z < 0), "a point is behind the camera"
    f = (height / 2) / np.tan(np.radians(view.fovy) / 2)
    return np.stack([width / 2 + f * x / -z, height / 2 - f * y / -z], axis=1)


def test_actors_face_each_other_at_the_configured_distance(demo_motion):
    mujoco = import_mujoco()
    for d in (1.5, 2.0, 3.0):
        scene, actors = _scene(demo_motion, distance=d)
        model, data = scene.model, mujoco.MjData(scene.model)
        data.qpos[scene.instructor_qpos] = actors.instructor_qpos[0]
        mujoco.mj_kinematics(model, data)
        base = model.body("pepper/base_footprint").id
        np.testing.assert_allclose(data.xpos[base], [d, 0.0, 0.0], atol=1e-9)
        np.testing.assert_allclose(
            data.xmat[base].reshape(3, 3)[:, 0], [-1.0, 0.0, 0.0], atol=1e-9
        )  # faces -x
        root = model.body("instructor/" + demo_motion.skeleton.names[0]).id
        np.testing.assert_allclose(data.xpos[root][:2], [0.0, 0.0], atol=1e-6)
        # the instructor faces +x: its left hip is on +y
        lhip = data.xpos[
            model.body(
                "instructor/" + demo_motion.skeleton.names[demo_motion.skeleton.bone_nodes["lfemur"]]
            ).id
        ]
        assert lhip[1] > 0.03


def test_camera_xyaxes_match_mujoco_and_look_at_the_target(demo_motion):
    mujoco = import_mujoco()
    for name in PRESETS:
        scene, _ = _scene(demo_motion, camera=name)
        data = mujoco.MjData(scene.model)
        mujoco.mj_kinematics(scene.model, data)
        mujoco.mj_camlight(scene.model, data)
        cam = scene.camera_id
        view = scene.camera
        np.testing.assert_allclose(data.cam_xpos[cam], view.position, atol=1e-5)
        look = -data.cam_xmat[cam].reshape(3, 3)[:, 2]
        want = np.subtract(view.lookat, view.position)
        np.testing.assert_allclose(look, want / np.linalg.norm(want), atol=1e-4)
        assert scene.model.cam_fovy[cam] == pytest.approx(view.fovy)


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_keeps_both_actors_in_frame(demo_motion, name):
    """All body origins of instructor and Pepper over the whole demo clip stay inside the
    16:9 frame (with a 2% margin); the staged view also sees both faces."""
    mujoco = import_mujoco()
    w, h = 320, 180
    scene, actors = _scene(demo_motion, camera=name, size=(w, h))
    model, data = scene.model, mujoco.MjData(scene.model)
    ids = [b for b in range(1, model.nbody) if model.body(b).name.startswith(("instructor/", "pepper/"))]
    sites = [
        s for s in range(model.nsite) if model.site(s).name.startswith("instructor/")
    ]  # end sites: head top, fingers
    pts = []
    for q in actors.instructor_qpos[::10]:
        data.qpos[scene.instructor_qpos] = q
        mujoco.mj_kinematics(model, data)
        pts.append(np.concatenate([data.xpos[ids], data.site_xpos[sites]]))
    pts = np.concatenate(pts)
    pts[:, 2] = np.maximum(pts[:, 2], 0.0)  # a toe through the floor is hidden by it (the fit ignores it too)
    px = _project(scene.camera, pts, w, h)
    margin = 0.02 * np.array([w, h])
    assert np.all(px >= margin) and np.all(px <= np.array([w, h]) - margin), (px.min(0), px.max(0))
    if name == "staged":
        cam = np.asarray(scene.camera.position)
        # the camera is in front of both: instructor faces +x from the origin, Pepper -x from (d, 0)
        assert cam[0] > 0.0 and cam[0] < scene.distance_m
        assert cam[0] < scene.distance_m / 2, "staged favours Pepper: the camera is nearer the instructor"


def test_custom_camera_from_yaml_fields_and_bad_values():
    from rlfd_study.study.config import CustomCamera

    view = camera_view(CustomCamera(position=(1, -4, 1.5), lookat=(1, 0, 1), fovy=30), 2.0)
    assert view == CameraView("custom", (1.0, -4.0, 1.5), (1.0, 0.0, 1.0), 30.0)
    assert camera_view({"position": [0, -3, 1], "lookat": [1, 0, 1]}, 2.0).fovy == 45.0
    with pytest.raises(InputError, match="unknown camera preset 'top'"):
        camera_view("top", 2.0)
    with pytest.raises(InputError, match="coincide"):
        CameraView("x", (1, 1, 1), (1, 1, 1), 40).xyaxes()
    with pytest.raises(InputError, match="position"):
        camera_view({"position": [0, 1], "lookat": [1, 0, 1]}, 2.0)
    # presets move with the distance
    assert camera_view("side", 3.0).lookat[0] == pytest.approx(1.5)


def test_written_scene_is_self_contained_and_has_the_camera(demo_motion, tmp_path):
    from rlfd_study.render.scene import write_scene

    mujoco = import_mujoco()
    scene, _ = _scene(demo_motion, size=(640, 360))
    path = write_scene(scene, tmp_path / "x.scene.xml")
    elsewhere = tmp_path / "other"
    elsewhere.mkdir()
    cwd = os.getcwd()
    try:
        os.chdir(elsewhere)
        model = mujoco.MjModel.from_xml_path(str(path))
    finally:
        os.chdir(cwd)
    assert (model.nq, model.nbody, model.ngeom) == (scene.model.nq, scene.model.nbody, scene.model.ngeom)
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "stimulus") >= 0
    assert (model.vis.global_.offwidth, model.vis.global_.offheight) == (640, 360)
    assert model.light_castshadow.any(), "the key light casts shadows"
    assert list(tmp_path.glob(".*tmp")) == []


def test_debug_overlay_draws_limited_clouds_and_the_gaze_ray(demo_motion):
    from rlfd_study.render.gl import make_renderer
    from rlfd_study.render.scene import add_debug_overlay

    mujoco = import_mujoco()
    scene, actors = _scene(demo_motion, size=(160, 90))
    data = mujoco.MjData(scene.model)
    data.qpos[scene.instructor_qpos] = actors.instructor_qpos[0]
    mujoco.mj_kinematics(scene.model, data)
    mujoco.mj_camlight(scene.model, data)
    renderer = make_renderer(scene.model, 160, 90)
    try:
        renderer.update_scene(data, camera=scene.camera_id)
        before = renderer.scene.ngeom
        plain = renderer.render()
        rng = np.random.default_rng(0)
        clouds = rng.normal([0.3, 0, 1.2], 0.05, size=(3, 500, 3))
        added = add_debug_overlay(
            renderer.scene,
            particles=clouds,
            attention_point=np.array([0.3, 0.0, 1.2]),
            head_pos=data.site_xpos[scene.gaze_site],
            max_particles=25,
        )
        assert added == 3 * 25 + 2 and renderer.scene.ngeom == before + added
        overlay = renderer.render()
        assert np.abs(overlay.astype(int) - plain).sum() > 0
        renderer.update_scene(data, camera=scene.camera_id)
        assert (
            add_debug_overlay(
                renderer.scene, particles=None, attention_point=np.full(3, np.nan), head_pos=None
            )
            == 0
        )
    finally:
        renderer.close()


_GL_PROBE = textwrap.dedent("""
    import os, sys
    os.environ.pop("MUJOCO_GL", None); os.environ.pop("PYOPENGL_PLATFORM", None)
    import rlfd_study.render.gl as gl
    gl._chosen = None
    os.environ.pop("MUJOCO_GL", None); os.environ.pop("PYOPENGL_PLATFORM", None)
    if "no-egl" in sys.argv: gl._egl_works = lambda: False
    if "no-osmesa" in sys.argv: gl._osmesa_works = lambda: False
    try:
        backend = gl.choose_backend()
    except gl.GLUnavailable as exc:
        print("UNAVAILABLE", exc); sys.exit(0)
    mujoco = gl.import_mujoco()
    m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><light pos="0 0 2"/><geom type="sphere" size=".5"/></worldbody></mujoco>')
    r = gl.make_renderer(m, 64, 48); d = mujoco.MjData(m); mujoco.mj_forward(m, d)
    r.update_scene(d); img = r.render(); r.close()
    print("BACKEND", backend, os.environ["MUJOCO_GL"], int(img.max() > 0))
""")


def _probe(*args: str, env: dict | None = None) -> str:
    run_env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    run_env.update(env or {})
    res = subprocess.run(
        [sys.executable, "-c", _GL_PROBE, *args],
        capture_output=True,
        text=True,
        env=run_env,
        cwd=REPO,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    return next(line for line in res.stdout.splitlines() if line.startswith(("BACKEND", "UNAVAILABLE")))


def test_gl_defaults_to_egl_and_falls_back_to_osmesa():
    assert _probe() == "BACKEND egl egl 1"
    fallback = _probe("no-egl")
    if "UNAVAILABLE" in fallback:
        pytest.skip("OSMesa is not installed here (apt-get install libosmesa6)")
    assert fallback == "BACKEND osmesa osmesa 1"


def test_gl_names_the_packages_when_nothing_works():
    out = _probe("no-egl", "no-osmesa")
    assert out.startswith("UNAVAILABLE")
    for pkg in ("libegl1", "libgl1-mesa-dri", "libegl-mesa0", "libosmesa6"):
        assert pkg in out


def test_gl_respects_a_user_choice():
    code = "import os, rlfd_study.render.gl as gl; print(gl.choose_backend(), os.environ['MUJOCO_GL'])"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    env["MUJOCO_GL"] = "osmesa"
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO, timeout=60
    )
    assert res.stdout.split() == ["osmesa", "osmesa"], res.stderr
