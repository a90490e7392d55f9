"""robots/pepper.xml and robots/scene.xml: names, ranges, limits, warnings, zero pose, signs, placement."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from rlfd_study.robot import mjcf
from rlfd_study.robot import pepper_kinematics as K
from rlfd_study.robot.registry import load_robot

PEPPER = load_robot("pepper")
JOINT_NAMES = PEPPER.joint_names
LOWER = PEPPER.lower
UPPER = PEPPER.upper
VELOCITY = PEPPER.velocity
STAND_INIT = PEPPER.rest_pose


URDF_BODIES = [
    "base_footprint",
    "Tibia",
    "Pelvis",
    "Hip",
    "torso",
    "Neck",
    "Head",
    "LShoulder",
    "LBicep",
    "LElbow",
    "LForeArm",
    "l_wrist",
    "RShoulder",
    "RBicep",
    "RElbow",
    "RForeArm",
    "r_wrist",
]
#: parent link of each URDF link in the re-rooted tree (PEPPER_KINEMATICS.md section 2).
PARENT = {
    "Tibia": "base_footprint",
    "Pelvis": "Tibia",
    "Hip": "Pelvis",
    "torso": "Hip",
    "Neck": "torso",
    "Head": "Neck",
    "LShoulder": "torso",
    "LBicep": "LShoulder",
    "LElbow": "LBicep",
    "LForeArm": "LElbow",
    "l_wrist": "LForeArm",
    "RShoulder": "torso",
    "RBicep": "RShoulder",
    "RElbow": "RBicep",
    "RForeArm": "RElbow",
    "r_wrist": "RForeArm",
}
#: joint -> the body it moves.
JOINT_BODY = {
    "HeadYaw": "Neck",
    "HeadPitch": "Head",
    "LShoulderPitch": "LShoulder",
    "LShoulderRoll": "LBicep",
    "LElbowYaw": "LElbow",
    "LElbowRoll": "LForeArm",
    "LWristYaw": "l_wrist",
    "RShoulderPitch": "RShoulder",
    "RShoulderRoll": "RBicep",
    "RElbowYaw": "RElbow",
    "RElbowRoll": "RForeArm",
    "RWristYaw": "r_wrist",
    "HipRoll": "torso",
    "HipPitch": "Hip",
    "KneePitch": "Pelvis",
}


@pytest.fixture(scope="module")
def model():
    return mjcf.load_model(PEPPER.mjcf)


def _pose(model, angles):
    data = mujoco.MjData(model)
    data.qpos[PEPPER.qpos_addresses(model)] = angles
    mujoco.mj_kinematics(model, data)
    return data


def test_joints_carry_naoqi_names_bodies_urdf_names(model):
    assert model.njnt == len(JOINT_NAMES) == model.nq
    assert {model.joint(i).name for i in range(model.njnt)} == set(JOINT_NAMES)
    assert all(model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE for i in range(model.njnt))
    names = {model.body(i).name for i in range(model.nbody)}
    assert set(URDF_BODIES) <= names
    for child, parent in PARENT.items():
        assert model.body(model.body(child).parentid[0]).name == parent, child
    for joint, body in JOINT_BODY.items():
        assert model.body(model.joint(joint).bodyid[0]).name == body, joint
    assert model.body("base_footprint").parentid[0] == 0


def test_ranges_and_velocity_limits_match_the_table(model):
    addr = [model.joint(n).id for n in JOINT_NAMES]
    assert model.jnt_limited[addr].all()
    np.testing.assert_allclose(model.jnt_range[addr, 0], LOWER, atol=1e-9)
    np.testing.assert_allclose(model.jnt_range[addr, 1], UPPER, atol=1e-9)
    np.testing.assert_allclose(mjcf.velocity_limits(model, JOINT_NAMES), VELOCITY, atol=1e-12)
    assert VELOCITY[JOINT_NAMES.index("LWristYaw")] == 17.38  # spot check of the table itself


def test_qpos_addresses_map_joint_names(model):
    addr = PEPPER.qpos_addresses(model)
    assert sorted(addr) == list(range(15))
    for name, a in zip(JOINT_NAMES, addr):
        assert model.jnt_qposadr[model.joint(name).id] == a
    with pytest.raises(ValueError, match="pepper/HeadYaw"):
        PEPPER.qpos_addresses(model, prefix="pepper/")


@pytest.mark.parametrize("path", [PEPPER.mjcf, PEPPER.scene])
def test_model_and_scene_load_and_step_without_warnings(path):
    model = mjcf.load_model(path)
    data = mujoco.MjData(model)
    data.qpos[PEPPER.qpos_addresses(model)] = STAND_INIT
    for _ in range(500):
        mujoco.mj_step(model, data)
    assert [int(w.number) for w in data.warning] == [0] * len(data.warning)
    assert np.isfinite(data.qpos).all()


def test_scene_offscreen_buffer_is_full_hd():
    model = mjcf.load_model(PEPPER.scene)
    assert (model.vis.global_.offwidth, model.vis.global_.offheight) == (1920, 1080)
    assert model.geom("floor").type == mujoco.mjtGeom.mjGEOM_PLANE


def test_zero_pose_matches_the_urdf_table(model):
    """PEPPER_KINEMATICS.md section 3 (FK of the URDF at all zeros; table rounded to 1 mm)."""
    data = _pose(model, np.zeros(15))
    expected = {
        "Tibia": (0, 0, 0.334),
        "Pelvis": (0, 0, 0.602),
        "Hip": (0, 0, 0.681),
        "torso": (0, 0, 0.820),
        "Tablet_frame": (0.084, 0, 0.883),
        "LShoulder": (-0.057, 0.150, 0.907),
        "RShoulder": (-0.057, -0.150, 0.907),
        "LElbow": (0.124, 0.165, 0.907),
        "RElbow": (0.124, -0.165, 0.907),
        "l_wrist": (0.272, 0.165, 0.930),
        "r_wrist": (0.272, -0.165, 0.930),
        "Neck": (-0.038, 0, 0.990),
        "Head": (-0.038, 0, 0.990),
    }
    for body, xyz in expected.items():
        np.testing.assert_allclose(data.body(body).xpos, xyz, atol=6e-4, err_msg=body)
    for wheel, xyz in {
        "wheel_FL": (0.09, 0.155, 0.07),
        "wheel_FR": (0.09, -0.155, 0.07),
        "wheel_B": (-0.17, 0, 0.07),
    }.items():
        np.testing.assert_allclose(data.geom(wheel).xpos, xyz, atol=6e-4, err_msg=wheel)
    head = data.body("Head")
    top = head.xpos + head.xmat.reshape(3, 3) @ K.HEAD_TOP
    np.testing.assert_allclose(top, (-0.034, 0, 1.206), atol=6e-4)
    np.testing.assert_allclose(data.body("base_footprint").xpos, 0)


def test_looks_like_pepper(model):
    """About 1.2 m tall, base on the floor, white shell, dark tablet screen and eyes, visual only."""
    data = _pose(model, np.zeros(15))
    top = max(
        data.geom_xpos[i, 2] + model.geom_rbound[i]
        for i in range(model.ngeom)
        if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_SPHERE
    )
    assert 1.19 < top < 1.22
    bottom = data.geom("wheel_B").xpos[2] - model.geom("wheel_B").size[0]
    assert abs(bottom) < 1e-9

    def luminance(geom):
        return model.mat_rgba[model.geom(geom).matid[0], :3].mean()

    for white in ["head", "chest", "l_upper_arm", "r_forearm", "skirt", "thigh"]:
        assert luminance(white) > 0.85, white
    for dark in ["tablet_screen", "eye_L", "eye_R", "wheel_FL", "base"]:
        assert luminance(dark) < 0.3, dark
    assert (model.geom_contype == 0).all() and (model.geom_conaffinity == 0).all()


def test_gaze_site_is_at_the_eye_row_of_the_head(model):
    site = model.site(PEPPER.gaze_site)
    assert model.body(site.bodyid[0]).name == "Head"
    np.testing.assert_allclose(site.pos, K.GAZE_ORIGIN)
    np.testing.assert_allclose(site.quat, [1, 0, 0, 0])
    assert site.pos[2] == K.GAZE_HEIGHT


def _delta(model, name, value, point, base=None):
    """Position of body ``point`` with joint ``name`` at ``value`` minus with it at base."""
    a0 = np.zeros(15) if base is None else base.copy()
    a1 = a0.copy()
    a1[JOINT_NAMES.index(name)] = value
    return _pose(model, a1).body(point).xpos - _pose(model, a0).body(point).xpos


def test_sign_conventions_match_naoqi(model):
    """PEPPER_KINEMATICS.md section 5.1, checked on the MuJoCo model."""
    roll_l = np.zeros(15)
    roll_l[JOINT_NAMES.index("LShoulderRoll")] = 0.0087
    assert _delta(model, "LShoulderRoll", 1.0, "LElbow", roll_l)[1] > 0.05  # left arm out to +y
    assert _delta(model, "RShoulderRoll", -1.0, "RElbow")[1] < -0.05  # right arm out to -y
    for side in "LR":
        assert _delta(model, f"{side}ShoulderPitch", 1.0, f"{side}Elbow")[2] < -0.1  # swings down
        assert _delta(model, f"{side}ShoulderPitch", -1.0, f"{side}Elbow")[2] > 0.1  # swings up
    # ElbowRoll flexes the forearm inward (toward the midline) with the arm forward.
    assert _delta(model, "LElbowRoll", -1.0, "l_wrist")[1] < -0.08
    assert _delta(model, "RElbowRoll", 1.0, "r_wrist")[1] > 0.08

    def gaze_dir(name, value):
        a = np.zeros(15)
        a[JOINT_NAMES.index(name)] = value
        return _pose(model, a).site(PEPPER.gaze_site).xmat.reshape(3, 3)[:, 0]

    assert gaze_dir("HeadYaw", 0.5)[1] > 0.4  # turns to the robot's left
    assert gaze_dir("HeadPitch", 0.5)[2] < -0.4  # looks down
    for leg in ["HipPitch", "KneePitch"]:
        d = _delta(model, leg, 0.3, "Neck")
        assert d[0] < -0.05 and d[2] < 0  # leans the torso back
        a = np.zeros(15)
        a[JOINT_NAMES.index(leg)] = 0.3
        assert _pose(model, a).body("torso").xmat.reshape(3, 3)[0, 2] < -0.25  # torso up tilts to -x
    assert _delta(model, "HipRoll", 0.3, "Neck")[1] > 0.05  # tilts toward the left
    np.testing.assert_allclose(_delta(model, "HipPitch", 0.3, "Tibia"), 0, atol=1e-12)  # base stays


def test_fragments_place_a_prefixed_pepper_in_a_scene():
    pos, yaw = PEPPER.base_pose(1.5)
    np.testing.assert_allclose(pos, [1.5, 0, 0])
    assert yaw == pytest.approx(np.pi)
    f = mjcf.fragments(PEPPER.mjcf, "pepper/", pos=pos, yaw=yaw)
    xml = (
        f'<mujoco><compiler angle="radian"/><asset>{f.asset}</asset>'
        f'<default><default class="pepper"><geom rgba="1 0 0 1"/></default>{f.default}</default>'
        f'<worldbody><geom name="floor" type="plane" size="5 5 0.1"/>'
        f'<body name="torso"><freejoint name="HeadYaw"/><geom size="0.1"/></body>{f.worldbody}</worldbody>'
        f"<custom>{f.custom}</custom></mujoco>"
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    addr = PEPPER.qpos_addresses(model, "pepper/")
    np.testing.assert_allclose(mjcf.velocity_limits(model, JOINT_NAMES, "pepper/"), VELOCITY)
    rng = np.random.default_rng(3)
    angles = rng.uniform(LOWER, UPPER)
    data.qpos[addr] = angles
    mujoco.mj_kinematics(model, data)
    fk = PEPPER.kinematics.fk(angles)
    # base yaw pi: base-frame (x, y, z) is world (1.5 - x, -y, z)

    def to_world(p):
        return np.array([1.5 - p[0], -p[1], p[2]])

    np.testing.assert_allclose(data.body("pepper/l_wrist").xpos, to_world(fk.l_wrist), atol=1e-6)
    np.testing.assert_allclose(data.site("pepper/gaze").xpos, to_world(fk.gaze), atol=1e-6)
    np.testing.assert_allclose(data.body("pepper/base_footprint").xpos, [1.5, 0, 0], atol=1e-12)
    # prefixed classes and materials keep Pepper's look, not the scene's class of the same name
    head = model.geom("pepper/head")
    assert model.mat_rgba[head.matid[0], :3].mean() > 0.85
    assert model.geom("pepper/eye_L").type == mujoco.mjtGeom.mjGEOM_ELLIPSOID
