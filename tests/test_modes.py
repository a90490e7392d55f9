"""The mode controller: which cue drives which joints in N, A, I, AI, on a real boxing clip."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rlfd_study.engagement import imitation as imit
from rlfd_study.engagement.gaze import gaze_angles
from rlfd_study.engagement.modes import TrajectorySettings, face_point, robot_trajectory
from rlfd_study.errors import InputError
from rlfd_study.robot.model import world_to_base
from rlfd_study.robot.registry import load_robot
from rlfd_study.study.config import EngagementConfig
from rlfd_study.study.trajectory import engagement_settings

PEPPER = load_robot("pepper")
JOINT_INDEX = {n: i for i, n in enumerate(PEPPER.joint_names)}
STAND_INIT, VELOCITY = PEPPER.rest_pose, PEPPER.velocity

HEAD = [JOINT_INDEX["HeadYaw"], JOINT_INDEX["HeadPitch"]]
BODY = [i for i in range(15) if i not in HEAD]
ARMS_TORSO = [
    JOINT_INDEX[j]
    for j in (
        "LShoulderPitch",
        "LShoulderRoll",
        "LElbowYaw",
        "LElbowRoll",
        "LWristYaw",
        "RShoulderPitch",
        "RShoulderRoll",
        "RElbowYaw",
        "RElbowRoll",
        "RWristYaw",
        "HipRoll",
        "HipPitch",
    )
]
TRACKED = ["lwrist", "rwrist", "lradius", "rradius", "head", "root", "lhumerus", "rhumerus"]
ENG_CONFIG = EngagementConfig(particles=200)
ENG = engagement_settings(ENG_CONFIG)


@pytest.fixture(scope="module")
def boxing(cmu_dir):
    from rlfd_study.mocap.load import load_motion

    return load_motion(cmu_dir / "13_17.amc", cmu_dir / "13.asf").clip_seconds(2, 8).resample(30)


@pytest.fixture(scope="module")
def runs(boxing):
    return {
        mode: robot_trajectory(
            boxing, mode, TrajectorySettings(delay_s=1.0, fps=30, engagement=ENG, tracked=TRACKED, seed=3)
        )
        for mode in ("N", "A", "I", "AI")
    }


def gaze_miss_deg(angles: np.ndarray, points: np.ndarray, distance: float = 2.0) -> np.ndarray:
    """Angle between Pepper's gaze ray (numpy FK) and the ray from its eyes to the point."""
    fk = PEPPER.kinematics.fk(angles)
    target = world_to_base(points, [distance, 0, 0], np.pi) - fk.gaze
    target /= np.linalg.norm(target, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(fk.gaze_dir * target, axis=1), -1, 1)))


def test_shapes(runs, boxing):
    for tr in runs.values():
        assert tr.angles.shape == (boxing.n_frames, 15)
        assert len(tr.attention_joint) == boxing.n_frames
        assert tr.attention_point.shape == (boxing.n_frames, 3)
        assert tr.sigma.shape == (boxing.n_frames, len(TRACKED))
        assert tr.tracked == TRACKED
        assert tr.delay_frames == 30


def test_n_still_and_looking_at_the_face(runs, boxing):
    """n_mode_head: still (default): the head turns to the face of the first frame and holds
    there, whatever the demonstrator does; face: it tracks the face."""
    tr = runs["N"]
    np.testing.assert_array_equal(tr.angles[:, BODY], np.tile(STAND_INIT[BODY], (boxing.n_frames, 1)))
    assert all(j is None for j in tr.attention_joint) and np.isnan(tr.attention_point).all()
    pos, _ = boxing.forward_kinematics()
    face = face_point(pos, boxing)
    assert np.median(gaze_miss_deg(tr.angles[10:], np.repeat(face[:1], boxing.n_frames - 10, axis=0))) < 1.0
    settled = tr.angles[10:, HEAD]
    np.testing.assert_array_equal(settled, np.tile(settled[0], (len(settled), 1)))  # held still
    eng = replace(ENG, n_mode_head="face")
    tracking = robot_trajectory(
        boxing, "N", TrajectorySettings(delay_s=1.0, fps=30, engagement=eng, tracked=TRACKED, seed=3)
    )
    assert np.median(gaze_miss_deg(tracking.angles, face)[10:]) < 1.0
    assert np.ptp(np.degrees(tracking.angles[10:, HEAD[0]])) > 2.0  # it moves with the face


def test_a_gaze_follows_attention_body_still(runs):
    tr = runs["A"]
    np.testing.assert_array_equal(tr.angles[:, BODY], np.tile(STAND_INIT[BODY], (len(tr.angles), 1)))
    assert set(tr.attention_joint) <= set(TRACKED) and not np.isnan(tr.attention_point).any()
    assert tr.switches is not None and tr.fidelity is None
    # The gaze controller pursues the attended joint: its gaze target is aimed exactly at the
    # attention point, and the head (lagging in pursuit, moving in shifts) is near it most of
    # the time.
    target = gaze_angles(PEPPER, tr.attention_point, None, [2.0, 0, 0], np.pi)
    np.testing.assert_allclose(tr.gaze_target, target)
    miss = gaze_miss_deg(tr.angles, tr.attention_point)
    # (1-2 shifts a second: the head is in a shift or catching up in about a quarter of frames)
    assert np.median(miss) < 4.0 and np.mean(miss < 10.0) > 0.7, np.percentile(miss, [50, 90])


def test_paper_controller_sends_the_filter_choice_straight_to_the_head(boxing, runs):
    """controller: paper is Algorithm 1 literally: the attended joint is the filter's argmax
    every frame, and where the rate-limited head has caught up the gaze ray passes within
    1 degree of it. The natural controller attends the same filter's joints, far fewer switches."""
    eng = replace(ENG, gaze=replace(ENG.gaze, controller="paper"))
    tr = robot_trajectory(
        boxing, "A", TrajectorySettings(delay_s=1.0, fps=30, engagement=eng, tracked=TRACKED, seed=3)
    )
    assert tr.attention_joint == tr.filter_joint == runs["A"].filter_joint  # same filter, same seed
    np.testing.assert_array_equal(tr.sigma, runs["A"].sigma)
    target = gaze_angles(PEPPER, tr.attention_point, None, [2.0, 0, 0], np.pi)
    caught = np.all(np.abs(tr.angles[:, HEAD] - target) < 1e-9, axis=1)
    assert caught.mean() > 0.3
    assert gaze_miss_deg(tr.angles[caught], tr.attention_point[caught]).max() < 1.0
    natural = runs["A"]
    assert natural.switches < tr.switches / 2, (natural.switches, tr.switches)
    assert natural.filter_switches == tr.switches


@pytest.mark.parametrize("mode", ["A", "AI"])
def test_preset_paper_attends_the_filter_argmax_on_every_frame(boxing, mode):
    """engagement.preset: paper: one filter per joint, its raw argmax is what the robot
    attends on every frame; the natural default differs (smoothing, hysteresis)."""
    settings = TrajectorySettings(delay_s=1.0, fps=30, tracked=TRACKED, seed=3)
    paper = robot_trajectory(
        boxing, mode, replace(settings, engagement=engagement_settings(EngagementConfig(preset="paper")))
    )
    assert paper.attention_joint == paper.filter_joint
    assert paper.filter_switches == paper.switches > 0
    natural = robot_trajectory(boxing, mode, replace(settings, engagement=ENG))
    assert natural.attention_joint != natural.filter_joint


def test_i_imitates_with_delay_and_no_attention(runs, boxing):
    tr = runs["I"]
    assert np.isnan(tr.attention_point).all() and np.isnan(tr.sigma).all()
    expected = imit.imitate(PEPPER, boxing, delay_s=1.0, fps=30)
    np.testing.assert_array_equal(tr.angles, expected)  # head included
    np.testing.assert_array_equal(tr.angles[:30], np.tile(STAND_INIT, (30, 1)))
    assert not np.allclose(tr.angles[30:, ARMS_TORSO], STAND_INIT[ARMS_TORSO])
    assert tr.fidelity is not None and tr.fidelity["mean"] < 30


def test_ai_combines_both(runs):
    ai, a, i = runs["AI"], runs["A"], runs["I"]
    np.testing.assert_array_equal(ai.angles[:, ARMS_TORSO], i.angles[:, ARMS_TORSO])
    assert ai.attention_joint == a.attention_joint  # same seed, same attention
    np.testing.assert_array_equal(ai.attention_point, a.attention_point)
    assert not np.allclose(ai.angles[:, HEAD], i.angles[:, HEAD])


def test_head_within_velocity_limits(runs):
    for tr in runs.values():
        step = np.abs(np.diff(np.vstack([STAND_INIT, tr.angles]), axis=0))
        assert np.all(step <= VELOCITY / 30 + 1e-9)


def test_same_seed_same_trajectory(boxing, runs):
    again = robot_trajectory(
        boxing, "AI", TrajectorySettings(delay_s=1.0, fps=30, engagement=ENG, tracked=TRACKED, seed=3)
    )
    np.testing.assert_array_equal(again.angles, runs["AI"].angles)
    other = robot_trajectory(
        boxing, "AI", TrajectorySettings(delay_s=1.0, fps=30, engagement=ENG, tracked=TRACKED, seed=4)
    )
    assert not np.array_equal(other.sigma, runs["AI"].sigma)


def test_direction_method_and_mirror_style(boxing):
    for eng in (
        engagement_settings(EngagementConfig(particles=50, imitation_method="direction")),
        engagement_settings(EngagementConfig(particles=50, imitation_style="mirror")),
    ):
        tr = robot_trajectory(
            boxing, "I", TrajectorySettings(delay_s=0.5, fps=30, engagement=eng, tracked=TRACKED, seed=0)
        )
        assert tr.delay_frames == 15 and tr.fidelity["mean"] < 30


def test_default_tracked_is_every_joint(boxing):
    tr = robot_trajectory(
        boxing.clip_frames(0, 20),
        "A",
        TrajectorySettings(fps=30, engagement=engagement_settings(EngagementConfig(particles=20)), seed=0),
    )
    assert len(tr.tracked) == 31 and tr.sigma.shape == (20, 31)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"mode": "X"},
        {"mode": "a"},
        {"delay_s": -1.0},
        {"delay_s": 0.51},
        {"tracked": ["lwrist", "nose"]},
        {"tracked": ["lwrist", "lwrist"]},
    ],
)
def test_bad_input(boxing, kwargs):
    args = {"mode": "AI", "delay_s": 1.0, "tracked": TRACKED} | kwargs
    with pytest.raises(InputError):
        robot_trajectory(boxing, args.pop("mode"), TrajectorySettings(fps=30, engagement=ENG, seed=0, **args))


def test_unknown_joint_in_correspondence_file(boxing, tmp_path):
    bad = tmp_path / "corr.yaml"
    bad.write_text(
        "entries:\n  - {human: lhumerus, parent: thorax, joints: [LShoulderYaw], axes: y, rest: [1, 0, 0]}\n"
    )
    eng = engagement_settings(EngagementConfig(particles=20, correspondence=str(bad)))
    with pytest.raises(InputError, match="LShoulderYaw"):
        robot_trajectory(
            boxing, "I", TrajectorySettings(delay_s=1.0, fps=30, engagement=eng, tracked=TRACKED, seed=0)
        )


def test_filter_choices_reach_the_filter_from_the_config(boxing, runs):
    """EngagementConfig.noise / .measure are the paper's open choices; each must change the cloud sizes."""
    base = runs["A"].sigma
    for change in ({"noise": "std"}, {"measure": "predicted"}):
        eng = engagement_settings(ENG_CONFIG.model_copy(update=change))
        other = robot_trajectory(
            boxing, "A", TrajectorySettings(delay_s=1.0, fps=30, engagement=eng, tracked=TRACKED, seed=3)
        )
        assert other.sigma.shape == base.shape and not np.allclose(other.sigma, base), change


def test_the_schema_defaults_are_the_engagement_defaults():
    """A study that sets nothing gets exactly the engagement layer's own defaults (one home)."""
    from rlfd_study.engagement.settings import DEFAULT_ENGAGEMENT

    assert engagement_settings(EngagementConfig()) == DEFAULT_ENGAGEMENT
    assert engagement_settings(EngagementConfig(particles=7)).filters.particles == 7
