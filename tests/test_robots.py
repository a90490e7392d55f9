"""Every registered robot (MuJoCo Menagerie's habit: one test over every model): its MJCF and
scene load and step without a MuJoCo warning, its rest and envelope poses lie within its
joint limits, its numpy FK agrees with MuJoCo's at those poses, and its scene renders an
off-screen frame with the robot in view."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from fk_check import assert_fk_agrees_with_mujoco, random_poses

from rlfd_study.render.gl import import_mujoco, make_renderer
from rlfd_study.robot import mjcf
from rlfd_study.robot.registry import ROBOTS, load_robot

mujoco = import_mujoco()


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    return load_robot(request.param)


def _poses(robot) -> np.ndarray:
    """The rest pose, then every envelope pose."""
    return np.vstack([robot.rest_pose[None], robot.envelope])


def test_registry_caches_one_value_per_robot(robot):
    assert load_robot(robot.name) is robot
    assert robot.prefix == f"{robot.name}/"


@pytest.mark.parametrize("which", ["mjcf", "scene"])
def test_model_and_scene_step_without_warnings(robot, which):
    model = mjcf.load_model(getattr(robot, which))
    data = mujoco.MjData(model)
    data.qpos[robot.qpos_addresses(model)] = robot.rest_pose
    for _ in range(500):
        mujoco.mj_step(model, data)
    assert [int(w.number) for w in data.warning] == [0] * len(data.warning)
    assert np.isfinite(data.qpos).all()


def test_joint_table_matches_the_mjcf_and_poses_lie_within_it(robot):
    model = mjcf.load_model(robot.mjcf)
    ids = [model.joint(n).id for n in robot.joint_names]
    assert model.jnt_limited[ids].all()
    np.testing.assert_allclose(model.jnt_range[ids, 0], robot.lower, atol=1e-9)
    np.testing.assert_allclose(model.jnt_range[ids, 1], robot.upper, atol=1e-9)
    assert (robot.velocity > 0).all()
    poses = _poses(robot)
    assert poses.shape == (1 + len(robot.envelope), robot.n_joints)
    assert ((robot.lower <= poses) & (poses <= robot.upper)).all()
    np.testing.assert_array_equal(robot.clamp(poses), poses)
    assert len(robot.envelope) >= 2 and np.ptp(robot.envelope, axis=0).max() > 0.5  # it spans a reach


def test_fk_agrees_with_mujoco_at_rest_and_envelope_poses(robot):
    model = mjcf.load_model(robot.mjcf)
    assert_fk_agrees_with_mujoco(robot, model, _poses(robot))
    assert model.body(robot.root_body).id >= 0


def test_scene_renders_with_the_robot_in_view(robot):
    model = mjcf.load_model(robot.scene)
    data = mujoco.MjData(model)
    data.qpos[robot.qpos_addresses(model)] = robot.rest_pose
    mujoco.mj_kinematics(model, data)
    renderer = make_renderer(model, 160, 120)
    try:
        renderer.update_scene(data, camera=0)
        rgb = renderer.render()
        renderer.enable_segmentation_rendering()
        renderer.update_scene(data, camera=0)
        seg = renderer.render()
    finally:
        renderer.close()
    assert rgb.shape == (120, 160, 3) and rgb.std() > 5  # an image, not a blank buffer
    geom = seg[..., 0]
    is_geom = seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
    on_robot = is_geom & (model.geom_bodyid[np.where(is_geom, geom, 0)] != 0)  # not the floor
    assert on_robot.mean() > 0.02


def test_a_bad_robot_yaml_names_its_line_and_key(tmp_path):
    import shutil

    from rlfd_study.errors import InputError
    from rlfd_study.robot.description import read_description

    folder = tmp_path / "pepper"
    shutil.copytree(load_robot("pepper").mjcf.parent, folder)
    text = (folder / "robot.yaml").read_text()
    assert read_description(folder / "robot.yaml").joint_names == load_robot("pepper").joint_names
    line = text[: text.index("  - {LShoulderPitch: -1.2")].count("\n") + 1
    (folder / "robot.yaml").write_text(text.replace("{LShoulderPitch: -1.2,", "{LShoulderPich: -1.2,"))
    with pytest.raises(InputError, match="unknown joint 'LShoulderPich'") as err:
        read_description(folder / "robot.yaml")
    assert (err.value.problems[0].line, err.value.problems[0].field) == (line, "envelope.1")


def test_fk_agrees_with_mujoco_at_random_poses(robot):
    """Within the joint ranges, anywhere (not only the poses the package uses)."""
    assert_fk_agrees_with_mujoco(robot, mjcf.load_model(robot.mjcf), random_poses(robot, 25, seed=7))


def test_chain_kinematics_of_peppers_mjcf_matches_peppers_own_closed_form():
    """The generic FK read from an MJCF's frames against Pepper's hand-written numpy FK."""
    from rlfd_study.robot.chain_kinematics import ChainKinematics

    pepper = load_robot("pepper")
    names = pepper.joint_names
    chain = ChainKinematics.from_mjcf(
        pepper.mjcf,
        names,
        pepper.rest_pose,
        pepper.fk_bodies,
        pepper.gaze_site,
        {s: [names[i] for i in c] for s, c in pepper.arms.items()},
        [names[i] for i in pepper.head],
    )
    rng = np.random.default_rng(3)
    poses = rng.uniform(pepper.lower, pepper.upper, size=(30, pepper.n_joints))
    a, b = pepper.kinematics.fk(poses), chain.fk(poses)
    for name in ("torso_rot", "torso_pos", "neck", "head_rot", "gaze", "l_wrist", "r_elbow"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=1e-9, err_msg=name)
    np.testing.assert_allclose(chain.neck, pepper.kinematics.neck, atol=1e-9)
    assert chain.gaze_height == pytest.approx(pepper.kinematics.gaze_height)
    u, f = (v / np.linalg.norm(v, axis=1, keepdims=True) for v in rng.normal(size=(2, 40, 3)))
    for side in "LR":
        np.testing.assert_allclose(
            chain.arm_angles(u, f, side), pepper.kinematics.arm_angles(u, f, side), atol=1e-6
        )


def test_nao_stands_with_both_soles_flat_on_the_floor_at_rest():
    nao = load_robot("nao")
    model = mjcf.load_model(nao.mjcf)
    data = mujoco.MjData(model)
    data.qpos[nao.qpos_addresses(model)] = nao.rest_pose
    mujoco.mj_kinematics(model, data)
    for side in ("l", "r"):
        sole = data.site(f"{side}_sole")
        assert abs(sole.xpos[2]) < 1e-6
        np.testing.assert_allclose(sole.xmat.reshape(3, 3)[:, 2], [0, 0, 1], atol=1e-6)  # flat
    assert 0.5 < data.site("head_top").xpos[2] < 0.6  # a 0.58 m robot
    # the default correspondence drives the head and arms only: the legs hold the stand pose
    from rlfd_study.engagement.imitation import load_correspondence

    driven = {j for e in load_correspondence(nao) for j in e.joints}
    assert not driven & {nao.joint_names[i] for i in nao.groups["legs"]}
    assert nao.trunk == [] and nao.platform_m > 0.5
    assert nao.base_pose(2.0).pos[2] == nao.platform_m


@pytest.mark.parametrize("mode", ["N", "A", "I", "AI"])
def test_every_robot_renders_every_mode_within_limits_and_in_frame(robot, mode, tmp_path):
    """Half a second of the demo clip in each mode, tiny frames: the trajectory stays within
    the joint limits, no frame raises a MuJoCo warning, every robot geom projects inside the
    fitted camera's frame, and the clip is written."""
    from rlfd_study.data import DEMO_BVH
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render import pipeline as P
    from rlfd_study.render.cameras import project

    motion = load_motion(DEMO_BVH).resample(30.0).clip_frames(0, 15)
    settings = TrajectorySettings(
        delay_s=0.2, fps=30.0, tracked=["head", "lhand", "rhand"], seed=1, robot=robot, distance_m=2.0
    )
    traj = robot_trajectory(motion, mode, settings)
    assert traj.angles.shape == (motion.n_frames, robot.n_joints)
    assert ((robot.lower - 1e-9 <= traj.angles) & (traj.angles <= robot.upper + 1e-9)).all()
    width, height = 96, 64
    render = P.RenderSettings(width=width, height=height)
    actors = P.default_actors(motion, 2.0, robot=robot)
    staging = P.Staging("staged", 2.0, actors=actors, robot=robot)
    scene = P.stimulus_scene(staging, render)
    data = mujoco.MjData(scene.model)
    robot_geoms = [
        g
        for g in range(scene.model.ngeom)
        if scene.model.body(scene.model.geom_bodyid[g]).name.startswith(robot.prefix)
    ]
    for row in P.frame_qpos(scene, actors, traj):
        data.qpos[:] = row
        mujoco.mj_forward(scene.model, data)
        px = project(scene.camera, data.geom_xpos[robot_geoms], width, height)
        assert ((px >= 0) & (px <= [width, height])).all(), f"{robot.title} leaves the frame in {mode}"
    assert [int(w.number) for w in data.warning] == [0] * len(data.warning)
    info = P.render_clip(motion, traj, tmp_path / f"{mode}.mp4", render, staging)
    assert info.frames == motion.n_frames and (tmp_path / f"{mode}.mp4").stat().st_size > 0


def _staged_head_px(robot, width: int = 1280, height: int = 720) -> float:
    """The height (px) of the robot's head (its head pitch body's largest geom, as a bounding
    sphere) at rest in the fitted staged frame of the demo clip."""
    from rlfd_study.data import DEMO_BVH
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render import pipeline as P
    from rlfd_study.render.cameras import project

    motion = load_motion(DEMO_BVH).resample(30.0).clip_frames(0, 30)
    actors = P.default_actors(motion, 2.0, robot=robot)
    scene = P.stimulus_scene(
        P.Staging("staged", 2.0, actors=actors, robot=robot), P.RenderSettings(width, height)
    )
    m, data = scene.model, mujoco.MjData(scene.model)
    first = dataclasses.replace(actors, instructor_qpos=actors.instructor_qpos[:1])
    data.qpos[:] = P.frame_qpos(scene, first, SimpleNamespace(angles=robot.rest_pose[None]))[0]
    mujoco.mj_kinematics(m, data)
    body = m.jnt_bodyid[m.joint(robot.prefix + robot.joint_names[robot.head[1]]).id]
    g = max((g for g in range(m.ngeom) if m.geom_bodyid[g] == body), key=lambda g: m.geom_rbound[g])
    up = np.asarray(scene.camera.xyaxes())[3:]
    ends = data.geom_xpos[g] + np.outer([1, -1], m.geom_rbound[g] * up)
    return float(np.ptp(project(scene.camera, ends, width, height)[:, 1]))


def test_nao_stands_downstage_facing_the_instructor_and_its_head_reads_larger():
    """NAO's staging hint puts it nearer the audience (the camera's side), turned to the
    instructor: its head is drawn at least 1.3 times as tall as on the instructor's line.
    Pepper (no hint) stands at (d, 0, 0) facing -x exactly, as before."""
    nao, pepper = load_robot("nao"), load_robot("pepper")
    pose = nao.base_pose(2.0)
    assert nao.downstage_m > 0 and pose.pos[1] == -nao.downstage_m
    facing = np.array([np.cos(pose.yaw), np.sin(pose.yaw)])
    np.testing.assert_allclose(facing, -pose.pos[:2] / np.linalg.norm(pose.pos[:2]), atol=1e-12)
    p = pepper.base_pose(2.0)
    assert p.pos.tolist() == [2.0, 0.0, 0.0] and p.yaw == float(np.pi)
    on_line = _staged_head_px(dataclasses.replace(nao, downstage_m=0.0))
    assert _staged_head_px(nao) > 1.3 * on_line
