"""Every registered robot (MuJoCo Menagerie's habit: one test over every model): its MJCF and
scene load and step without a MuJoCo warning, its rest and envelope poses lie within its
joint limits, its numpy FK agrees with MuJoCo's at those poses, and its scene renders an
off-screen frame with the robot in view."""

from __future__ import annotations

import numpy as np
import pytest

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
    data = mujoco.MjData(model)
    addr = robot.qpos_addresses(model)
    poses = _poses(robot)
    fk = robot.kinematics.fk(poses)
    for i, pose in enumerate(poses):
        data.qpos[addr] = pose
        mujoco.mj_kinematics(model, data)
        for point, body in robot.fk_bodies.items():
            np.testing.assert_allclose(getattr(fk, point)[i], data.body(body).xpos, atol=1e-6, err_msg=point)
        site = data.site(robot.gaze_site)
        np.testing.assert_allclose(fk.gaze[i], site.xpos, atol=1e-6)
        np.testing.assert_allclose(fk.gaze_dir[i], site.xmat.reshape(3, 3)[:, 0], atol=1e-6)
    assert data.body(robot.root_body).id == model.body(robot.root_body).id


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
