"""Numpy FK of Pepper against MuJoCo's FK of robots/pepper.xml and the URDF zero-pose table."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from rlfd_study.robot import mjcf
from rlfd_study.robot.registry import load_robot

PEPPER = load_robot("pepper")
JOINT_INDEX = {n: i for i, n in enumerate(PEPPER.joint_names)}
LOWER = PEPPER.lower
UPPER = PEPPER.upper


POINTS = {
    "neck": "Neck",
    "torso_pos": "torso",
    "l_shoulder": "LShoulder",
    "l_elbow": "LElbow",
    "l_wrist": "l_wrist",
    "r_shoulder": "RShoulder",
    "r_elbow": "RElbow",
    "r_wrist": "r_wrist",
}


@pytest.fixture(scope="module")
def model():
    return mjcf.load_model(PEPPER.mjcf)


def test_fk_matches_mujoco_on_random_poses(model):
    rng = np.random.default_rng(11)
    angles = rng.uniform(LOWER, UPPER, size=(150, 15))
    fk = PEPPER.kinematics.fk(angles)
    data = mujoco.MjData(model)
    addr = PEPPER.qpos_addresses(model)
    for i, a in enumerate(angles):
        data.qpos[addr] = a
        mujoco.mj_kinematics(model, data)
        for field, body in POINTS.items():
            np.testing.assert_allclose(
                getattr(fk, field)[i], data.body(body).xpos, atol=1e-6, err_msg=f"{field} pose {i}"
            )
        np.testing.assert_allclose(fk.torso_rot[i], data.body("torso").xmat.reshape(3, 3), atol=1e-6)
        site = data.site(PEPPER.gaze_site)
        np.testing.assert_allclose(fk.gaze[i], site.xpos, atol=1e-6)
        np.testing.assert_allclose(fk.head_rot[i], site.xmat.reshape(3, 3), atol=1e-6)
        np.testing.assert_allclose(fk.gaze_dir[i], site.xmat.reshape(3, 3)[:, 0], atol=1e-6)


def test_zero_pose_table():
    """PEPPER_KINEMATICS.md section 3 (rounded to 1 mm there)."""
    fk = PEPPER.kinematics.fk(np.zeros(15))
    table = {
        "l_shoulder": (-0.057, 0.150, 0.907),
        "r_shoulder": (-0.057, -0.150, 0.907),
        "l_elbow": (0.124, 0.165, 0.907),
        "r_elbow": (0.124, -0.165, 0.907),
        "l_wrist": (0.272, 0.165, 0.930),
        "r_wrist": (0.272, -0.165, 0.930),
        "neck": (-0.038, 0, 0.990),
        "torso_pos": (0, 0, 0.820),
        "head_top": (-0.034, 0, 1.206),
    }
    for field, xyz in table.items():
        np.testing.assert_allclose(getattr(fk, field), xyz, atol=6e-4, err_msg=field)
    np.testing.assert_allclose(fk.torso_rot, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(fk.gaze_dir, [1, 0, 0], atol=1e-15)


def test_trunk_lean_formula():
    """Section 5.1: torso up = (-sin(h+k) cos r, sin r, cos(h+k) cos r) with the base flat."""
    rng = np.random.default_rng(5)
    angles = np.zeros((50, 15))
    for j in ["HipRoll", "HipPitch", "KneePitch"]:
        angles[:, JOINT_INDEX[j]] = rng.uniform(LOWER[JOINT_INDEX[j]], UPPER[JOINT_INDEX[j]], 50)
    r, h, k = (angles[:, JOINT_INDEX[j]] for j in ["HipRoll", "HipPitch", "KneePitch"])
    up = PEPPER.kinematics.torso_transform(angles)[0][..., :, 2]
    expected = np.stack([-np.sin(h + k) * np.cos(r), np.sin(r), np.cos(h + k) * np.cos(r)], -1)
    np.testing.assert_allclose(up, expected, atol=1e-12)


def test_fk_broadcasts_over_leading_axes():
    rng = np.random.default_rng(2)
    angles = rng.uniform(LOWER, UPPER, size=(2, 3, 15))
    fk = PEPPER.kinematics.fk(angles)
    assert fk.l_wrist.shape == (2, 3, 3) and fk.head_rot.shape == (2, 3, 3, 3)
    np.testing.assert_allclose(fk.r_elbow[1, 2], PEPPER.kinematics.fk(angles[1, 2]).r_elbow)
    with pytest.raises(ValueError, match=r"\(\.\.\., 15\)"):
        PEPPER.kinematics.fk(np.zeros(14))


def test_world_to_torso_inverts_the_placed_model():
    """A torso-frame point placed through MuJoCo (Pepper at a base pose) comes back exactly."""
    rng = np.random.default_rng(8)
    for yaw in [np.pi, 0.4, -2.0]:
        pos = np.array([1.2, -0.3, 0.0])
        f = mjcf.fragments(PEPPER.mjcf, "p/", pos=pos, yaw=yaw)
        model = mujoco.MjModel.from_xml_string(
            f'<mujoco><compiler angle="radian"/><asset>{f.asset}</asset><default>{f.default}</default>'
            f"<worldbody>{f.worldbody}</worldbody></mujoco>"
        )
        data = mujoco.MjData(model)
        angles = rng.uniform(LOWER, UPPER, size=(5, 15))
        p_torso = rng.normal(size=(5, 3))
        p_world = np.empty((5, 3))
        for i, a in enumerate(angles):
            data.qpos[PEPPER.qpos_addresses(model, "p/")] = a
            mujoco.mj_kinematics(model, data)
            t = data.body("p/torso")
            p_world[i] = t.xpos + t.xmat.reshape(3, 3) @ p_torso[i]
        np.testing.assert_allclose(PEPPER.world_to_torso(p_world, angles, pos, yaw), p_torso, atol=1e-6)
        # one body pose for all points broadcasts
        np.testing.assert_allclose(
            PEPPER.world_to_torso(p_world[:1], angles[0], pos, yaw), p_torso[:1], atol=1e-6
        )


def test_hold_last_valid_forward_fills_frames():
    """The one forward fill of the package (gaze over NaN targets, imitation at singularities)."""
    import numpy as np

    from rlfd_study.robot.joints import hold_last_valid

    v = np.array([[1.0, 10.0], [np.nan, np.nan], [3.0, 30.0], [np.nan, np.nan]])
    valid = ~np.isnan(v).any(axis=1)
    assert hold_last_valid(v, valid, [0.0, 0.0]).tolist() == [[1, 10], [1, 10], [3, 30], [3, 30]]
    w = np.array([np.nan, 2.0, np.nan])
    assert hold_last_valid(w, ~np.isnan(w), -1.0).tolist() == [-1.0, 2.0, 2.0]
