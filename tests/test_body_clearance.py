"""Keeping the imitated arms out of the robot's own body (engagement/body_clearance.py) and the
body geometry it shares with QA's arm_in_body (robot/body_geoms.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rlfd_study.engagement import imitation as imit
from rlfd_study.engagement.body_clearance import clear_of_body, smooth_cover
from rlfd_study.qa.body_contact import arm_in_body
from rlfd_study.robot.body_geoms import DEPTH_M, arm_body_geoms, arm_depth
from rlfd_study.robot.registry import ROBOTS, load_robot

FPS = 30.0


def folded(robot, pitch: float = 0.8):
    """The rest pose with both upper arms ahead and down, rolled in, the elbows bent fully:
    the forearms across the chest (through Pepper's tablet)."""
    q = robot.rest_pose.copy()
    for side in ("L", "R"):
        p, roll, yaw, el = robot.arms[side]
        bent = robot.lower[el] if abs(robot.lower[el]) > abs(robot.upper[el]) else robot.upper[el]
        inward = robot.lower[roll] if side == "L" else robot.upper[roll]
        q[[p, roll, yaw, el]] = (pitch, inward, 0.0, bent)
    return robot.clamp(q)


def into_the_chest(robot, frames: int = 60) -> np.ndarray:
    """(frames, n): from the rest pose into the folded arms and back, within the velocity limits."""
    t = np.linspace(0.0, 1.0, frames)
    w = np.sin(np.pi * t)[:, None] ** 2
    q = robot.rest_pose + w * (folded(robot) - robot.rest_pose)
    return robot.rate_limit(q, FPS)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_numpy_depth_agrees_with_mujoco(name):
    robot = load_robot(name)
    q = into_the_chest(robot)
    inside = arm_in_body(robot, q)
    geoms = arm_body_geoms(robot)
    depth = np.maximum(*(arm_depth(geoms, s, q) for s in ("L", "R")))
    assert inside.any() and not inside[0]
    assert np.all(depth[inside] > 0)  # every frame MuJoCo counts, the numpy measure finds inside
    assert np.mean((depth > DEPTH_M) == inside) > 0.9


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_an_arm_crossing_the_chest_comes_out_clear_smoothly_within_limits(name):
    robot = load_robot(name)
    q = into_the_chest(robot)
    assert arm_in_body(robot, q).mean() > 0.2
    out = clear_of_body(robot, q, FPS)
    assert not arm_in_body(robot, out).any()
    assert np.all(out >= robot.lower - 1e-12) and np.all(out <= robot.upper + 1e-12)
    assert np.all(np.abs(np.diff(out, axis=0)) <= robot.velocity / FPS + 1e-9)
    rolls = [robot.arms[s][1] for s in ("L", "R")]
    others = np.setdiff1d(np.arange(robot.n_joints), rolls)
    assert np.allclose(out[:, others], q[:, others])  # only the shoulder roll moves
    for side in ("L", "R"):
        roll = robot.arms[side][1]
        out_sign = 1.0 if side == "L" else -1.0  # outward: +roll on the left, -roll on the right
        assert np.all(out_sign * (out[:, roll] - q[:, roll]) >= -1e-9)
        assert np.max(np.abs(out[:, roll] - q[:, roll])) < np.radians(60)
    assert np.allclose(out[:3], q[:3])  # clear frames far from the crossing are left alone


def test_a_clear_trajectory_is_returned_unchanged():
    robot = load_robot("pepper")
    q = np.tile(robot.rest_pose, (20, 1))
    assert np.array_equal(clear_of_body(robot, q, FPS), q)


def test_smooth_cover_stays_above_the_need_with_bounded_steps():
    need = np.zeros(40)
    need[20] = 1.0
    need[25:28] = 0.5
    cover = smooth_cover(need, 0.1, 5)
    assert np.all(cover >= need - 1e-12)
    assert np.max(np.abs(np.diff(cover))) <= 0.1 + 1e-12
    assert cover[0] == 0.0 and cover[-1] == 0.0  # it falls back to nothing away from the need


@pytest.fixture(scope="module")
def guard(cmu_dir):
    """A motion on the CMU skeleton: the left arm straight ahead, its elbow bent 90 deg across
    the chest (a boxer's guard), the right arm hanging."""
    from test_imitation import C_LRADIUS, R_DOWN, deg, flex, pose

    from rlfd_study.mocap.load import load_motion

    rest = load_motion(cmu_dir / "13.asf")
    m = pose(rest, {"lhumerus": deg("z", -90), "rhumerus": R_DOWN, "lradius": flex(C_LRADIUS, 90)}, frames=30)
    return replace(m, fps=FPS)


def test_imitated_guard_is_clear_and_the_paper_preset_keeps_the_crossing(guard):
    pepper = load_robot("pepper")
    paper = imit.imitate(pepper, guard, imit.LITERAL, fps=FPS)
    natural = imit.imitate(pepper, guard, imit.ImitationSettings(), fps=FPS)
    assert arm_in_body(pepper, paper)[10:].all()  # Algorithm 2's angles put the forearm through the chest
    assert not arm_in_body(pepper, natural).any()
    off = imit.imitate(pepper, guard, imit.ImitationSettings(body_clearance=False), fps=FPS)
    assert arm_in_body(pepper, off)[10:].all()


def test_paper_preset_turns_the_clearance_off():
    from rlfd_study.study.config import EngagementConfig
    from rlfd_study.study.trajectory import engagement_settings

    assert engagement_settings(EngagementConfig()).imitation.body_clearance is True
    assert engagement_settings(EngagementConfig(preset="paper")).imitation.body_clearance is False
    off = EngagementConfig(imitation_body_clearance=False)
    assert engagement_settings(off).imitation.body_clearance is False
    with pytest.raises(ValueError, match="imitation_body_clearance"):
        EngagementConfig(preset="paper", imitation_body_clearance=True)
