"""Gaze: world attention point -> HeadYaw/HeadPitch; the MuJoCo gaze ray must hit the target."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from rlfd_study.engagement import gaze as G
from rlfd_study.robot import mjcf
from rlfd_study.robot.registry import load_robot

PEPPER = load_robot("pepper")
JOINT_INDEX = {n: i for i, n in enumerate(PEPPER.joint_names)}
LOWER = PEPPER.lower
UPPER = PEPPER.upper
VELOCITY = PEPPER.velocity
STAND_INIT = PEPPER.rest_pose
NECK, B = PEPPER.kinematics.neck, PEPPER.kinematics.gaze_height
HEAD_LOWER, HEAD_UPPER = LOWER[PEPPER.head], UPPER[PEPPER.head]

LEGS = [JOINT_INDEX[j] for j in ["HipRoll", "HipPitch", "KneePitch"]]


def _placed(pos, yaw):
    f = mjcf.fragments(PEPPER.mjcf, "pepper/", pos=pos, yaw=yaw)
    model = mujoco.MjModel.from_xml_string(
        f'<mujoco><compiler angle="radian"/><asset>{f.asset}</asset><default>{f.default}</default>'
        f"<worldbody>{f.worldbody}</worldbody></mujoco>"
    )
    return model, mujoco.MjData(model), PEPPER.qpos_addresses(model, "pepper/")


def _ray_error_deg(model, data, addr, body, head, target):
    a = body.copy()
    a[:2] = head
    data.qpos[addr] = a
    mujoco.mj_kinematics(model, data)
    site = data.site("pepper/gaze")
    v = target - site.xpos
    cos = v @ site.xmat.reshape(3, 3)[:, 0] / np.linalg.norm(v)
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


@pytest.mark.parametrize("yaw", [np.pi, 0.0, 1.1])
def test_gaze_ray_passes_through_targets_in_range(yaw):
    rng = np.random.default_rng(int(yaw * 100))
    pos = np.array([1.5, 0.2, 0.0])
    model, data, addr = _placed(pos, yaw)
    checked = 0
    for leg_scale in [0.0, 0.3, 0.6]:
        body = STAND_INIT.copy()
        body[LEGS] = rng.uniform(LOWER[LEGS], UPPER[LEGS]) * leg_scale
        # targets around the robot, 0.4 to 3 m from the neck, in the world frame
        neck_w = (
            pos
            + np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
            @ PEPPER.kinematics.fk(body).neck
        )
        dirs = rng.normal(size=(60, 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        targets = neck_w + dirs * rng.uniform(0.4, 3.0, (60, 1))
        raw = G.look_at_torso(PEPPER.world_to_torso(targets, body, pos, yaw), NECK, B)
        inside = ((raw > HEAD_LOWER) & (raw < HEAD_UPPER)).all(axis=1)
        heads = G.gaze_angles(PEPPER, targets, body, pos, yaw)
        np.testing.assert_array_equal(heads[inside], raw[inside])
        for head, target in zip(heads[inside], targets[inside]):
            assert _ray_error_deg(model, data, addr, body, head, target) < 1.0
            checked += 1
    assert checked > 40


def test_targets_outside_the_range_are_clamped_to_the_limits():
    pos, yaw = PEPPER.base_pose(1.5)
    points = np.array(
        [
            [3.0, 0.2, 1.1],  # behind Pepper, slightly to its right -> yaw beyond -119.5 deg
            [3.0, -0.2, 1.1],  # behind, to its left -> beyond +119.5 deg
            [1.52, 0.0, 3.0],  # straight above the head -> look up past the limit
            [1.2, 0.0, 0.0],  # the floor just in front of the base -> look down past the limit
        ]
    )
    raw = G.look_at_torso(PEPPER.world_to_torso(points, STAND_INIT, pos, yaw), NECK, B)
    heads = G.gaze_angles(PEPPER, points, STAND_INIT, pos, yaw)
    assert raw[0, 0] < HEAD_LOWER[0] and heads[0, 0] == HEAD_LOWER[0]
    assert raw[1, 0] > HEAD_UPPER[0] and heads[1, 0] == HEAD_UPPER[0]
    assert raw[2, 1] < HEAD_LOWER[1] and heads[2, 1] == HEAD_LOWER[1]
    assert raw[3, 1] > HEAD_UPPER[1] and heads[3, 1] == HEAD_UPPER[1]
    assert ((heads >= HEAD_LOWER) & (heads <= HEAD_UPPER)).all()


def test_doc_example_and_facing_the_instructor():
    """Section 5.3: a face 1.5 m ahead at 1.6 m, legs at zero, camera row b: yaw 0, pitch ~ -16 deg."""
    head = G.look_at_torso(np.array([1.5, 0.0, 1.6 - 0.82]), NECK, b=0.16284)
    np.testing.assert_allclose(head, [0.0, np.radians(-16.0)], atol=np.radians(0.1))
    # Pepper at base_pose faces the instructor at the origin: looking at the face is straight ahead, up.
    pos, yaw = PEPPER.base_pose(1.5)
    yaw_a, pitch = G.gaze_angles(PEPPER, np.array([[0.0, 0.0, 1.6]]), np.zeros(15), pos, yaw)[0]
    assert abs(yaw_a) < 1e-9 and np.radians(-25) < pitch < np.radians(-10)
    # The instructor's left hand (world +y) is on Pepper's right: negative HeadYaw.
    assert G.gaze_angles(PEPPER, np.array([[0.0, 0.5, 1.0]]), None, pos, yaw)[0, 0] < -0.2


def test_leg_joints_change_the_head_angles():
    """The attention point goes through the torso frame: leaning back makes the head pitch forward."""
    pos, yaw = PEPPER.base_pose(1.5)
    target = np.array([[0.0, 0.0, 1.2]])
    upright = G.gaze_angles(PEPPER, target, np.zeros(15), pos, yaw)[0, 1]
    lean = np.zeros(15)
    lean[JOINT_INDEX["HipPitch"]] = 0.3
    assert G.gaze_angles(PEPPER, target, lean, pos, yaw)[0, 1] > upright + 0.2


def test_trajectory_respects_head_velocity_limits_and_holds_on_nan():
    pos, yaw = PEPPER.base_pose(1.5)
    fps = 30.0
    left = np.array([0.0, 1.5, 1.2])  # instructor's left: Pepper turns to its right
    right = np.array([0.0, -1.5, 1.2])
    points = np.array([left] * 5 + [right] * 25 + [[np.nan] * 3] * 10 + [left] * 20)
    traj = G.gaze_trajectory(PEPPER, points, None, pos, yaw, fps)
    assert traj.shape == (60, 2)
    step = np.abs(np.diff(traj, axis=0))
    limit = VELOCITY[[JOINT_INDEX["HeadYaw"], JOINT_INDEX["HeadPitch"]]] / fps
    assert (step <= limit + 1e-12).all()
    assert step[5:8, 0].min() == pytest.approx(limit[0])  # moving at full speed
    target = G.gaze_angles(PEPPER, points, None, pos, yaw)
    np.testing.assert_allclose(traj[0], target[0])  # default start: first target
    np.testing.assert_allclose(traj[29], target[29], atol=1e-12)  # reached the new target
    np.testing.assert_allclose(traj[30:40], np.repeat(traj[29:30], 10, 0))  # NaN holds the gaze
    np.testing.assert_allclose(traj[-1], target[-1], atol=1e-12)
    # explicit start, and a track without any attention point
    start = np.array([0.5, 0.2])
    t2 = G.gaze_trajectory(PEPPER, points, None, pos, yaw, fps, start=start)
    assert np.abs(t2[0] - start).max() <= limit.max() + 1e-12
    none = G.gaze_trajectory(PEPPER, np.full((4, 3), np.nan), None, pos, yaw, fps)
    np.testing.assert_allclose(none, np.repeat(STAND_INIT[None, :2], 4, 0))


def test_trajectory_equals_closed_form_when_slow_and_uses_per_frame_legs():
    pos, yaw = PEPPER.base_pose(2.0)
    t = np.linspace(0, 2, 61)
    points = np.stack([0.3 * np.sin(t), 0.4 * np.cos(t), 1.0 + 0.3 * t], axis=1)
    body = np.repeat(STAND_INIT[None], 61, 0)
    body[:, JOINT_INDEX["HipPitch"]] = 0.2 * np.sin(3 * t)
    traj = G.gaze_trajectory(PEPPER, points, body, pos, yaw, 30.0)
    per_frame = np.array([G.gaze_angles(PEPPER, p[None], b, pos, yaw)[0] for p, b in zip(points, body)])
    np.testing.assert_allclose(traj, per_frame, atol=1e-12)
    with pytest.raises(ValueError, match="body_angles"):
        G.gaze_angles(PEPPER, points, body[:10], pos, yaw)
