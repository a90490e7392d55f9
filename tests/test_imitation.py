"""Approximate imitation: known human rotations on the real CMU subject-13 skeleton give
the expected Pepper angles (signs included) under both methods; clamping, DoF truncation,
delay, mirror style, the section 5.4 closed form against FK, and bad correspondence files."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

from rlfd_study.engagement import imitation as imit
from rlfd_study.errors import InputError
from rlfd_study.mocap.motion import Y_UP_TO_Z_UP
from rlfd_study.robot.registry import load_robot

PEPPER = load_robot("pepper")
JOINT_INDEX = {n: i for i, n in enumerate(PEPPER.joint_names)}
LOWER, UPPER, VELOCITY, STAND_INIT = PEPPER.lower, PEPPER.upper, PEPPER.velocity, PEPPER.rest_pose
clamp = PEPPER.clamp

METHODS = ("algorithm2", "direction")
AXES = R.from_matrix(Y_UP_TO_Z_UP)


@pytest.fixture(scope="module")
def rest(cmu_dir):
    from rlfd_study.mocap.load import load_motion

    return load_motion(cmu_dir / "13.asf")  # the rest pose: every local rotation identity


def cmu_dof_frame(ax: float, ay: float, az: float) -> R:
    """An ASF bone ``axis ax ay az XYZ`` (degrees) as a rotation in CMU's own axes (y up)."""
    return R.from_euler("xyz", [ax, ay, az], degrees=True)  # extrinsic xyz: Rz Ry Rx


#: 13.asf: lradius axis 180 -30 -90, rradius axis 180 30 90; the elbow flexes about the dof x.
C_LRADIUS, C_RRADIUS = cmu_dof_frame(180, -30, -90), cmu_dof_frame(180, 30, 90)


def flex(c: R, deg: float) -> R:
    """An AMC elbow value ``rx = deg`` as the local rotation the motion model stores:
    ``C Rx C^-1`` in CMU axes, then conjugated into our z-up axes (HUMAN_SKELETON_NOTES 3)."""
    return AXES * c * R.from_euler("x", deg, degrees=True) * c.inv() * AXES.inv()


def deg(axis: str, angle: float) -> R:
    return R.from_euler(axis, angle, degrees=True)


L_DOWN, R_DOWN = deg("x", -90), deg("x", 90)  # from the T-pose, arms hanging


def pose(rest, rots: dict[str, R | list[R]], frames: int = 1):
    """A motion on the real skeleton with the given local rotations (constant or per frame)."""
    sk = rest.skeleton
    q = np.tile(rest.rotations[:1], (frames, 1, 1))
    for bone, r in rots.items():
        q[:, sk.bone_nodes[bone]] = (
            r.as_quat() if not isinstance(r, list) else np.stack([x.as_quat() for x in r])
        )
    return replace(rest, root_positions=np.tile(rest.root_positions[:1], (frames, 1)), rotations=q)


def angles(motion, method="algorithm2", style="anatomical", entries=None) -> np.ndarray:
    """Clamped, undelayed, not rate-limited angles (degrees) of frame 0."""
    entries = entries or imit.load_correspondence(PEPPER)
    human = imit.HumanPose.of(motion, style)
    q = (
        imit.algorithm2_angles(PEPPER, entries, human)
        if method == "algorithm2"
        else imit.direction_angles(PEPPER, entries, human)
    )
    return np.degrees(clamp(q))


def a(q: np.ndarray, joint: str) -> float:
    return float(q[..., JOINT_INDEX[joint]].ravel()[0])


def directions_match(motion, method, style="anatomical", tol_upper=8.0, tol_fore=12.0):
    human = imit.HumanPose.of(motion, style)
    q = np.radians(angles(motion, method, style))
    fid = imit.fidelity(PEPPER, q, human)
    assert fid["upper_arm"] < tol_upper and fid["forearm"] < tol_fore, fid


@pytest.mark.parametrize("method", METHODS)
def test_arms_hanging(rest, method):
    q = angles(pose(rest, {"lhumerus": L_DOWN, "rhumerus": R_DOWN}), method)
    assert 85 < a(q, "LShoulderPitch") < 92 and 85 < a(q, "RShoulderPitch") < 92  # +90: arm down
    assert a(q, "LShoulderRoll") < 3 and a(q, "RShoulderRoll") > -3


@pytest.mark.parametrize("method", METHODS)
def test_left_arm_raised_sideways_raises_peppers_left_arm_sideways(rest, method):
    m = pose(rest, {"lhumerus": deg("x", -45), "rhumerus": R_DOWN})  # 45 deg out from hanging
    q = angles(m, method)
    assert 35 < a(q, "LShoulderRoll") < 50  # + = out to the side
    assert 85 < a(q, "LShoulderPitch") < 92
    assert a(q, "RShoulderRoll") > -3  # the right arm stays down
    directions_match(m, method)


@pytest.mark.parametrize("method", METHODS)
def test_left_arm_raised_forward_raises_peppers_left_arm_forward(rest, method):
    fwd = pose(rest, {"lhumerus": deg("z", -90), "rhumerus": R_DOWN})  # arm straight ahead
    up = pose(rest, {"lhumerus": deg("y", -45) * deg("z", -90), "rhumerus": R_DOWN})  # ahead, 45 deg up
    assert abs(a(angles(fwd, method), "LShoulderPitch")) < 3
    assert -49 < a(angles(up, method), "LShoulderPitch") < -42  # - = up
    assert a(angles(up, method), "LShoulderRoll") < 3
    directions_match(up, method)


@pytest.mark.parametrize("method", METHODS)
def test_head_turns_the_same_way(rest, method):
    arms = {"lhumerus": L_DOWN, "rhumerus": R_DOWN}
    left = angles(pose(rest, {**arms, "head": deg("z", 30)}), method)  # instructor looks to their left
    down = angles(pose(rest, {**arms, "upperneck": deg("y", 20)}), method)  # nods down
    assert 29 < a(left, "HeadYaw") < 31  # + = Pepper looks to its left
    assert 15 < a(down, "HeadPitch") < 22  # + = look down


@pytest.mark.parametrize("method", METHODS)
def test_elbow_bends_peppers_elbow(rest, method):
    arms = {"lhumerus": L_DOWN, "rhumerus": R_DOWN}
    ql = angles(pose(rest, {**arms, "lradius": flex(C_LRADIUS, 60)}), method)
    qr = angles(pose(rest, {**arms, "rradius": flex(C_RRADIUS, 60)}), method)
    assert -70 < a(ql, "LElbowRoll") < -50  # left elbow flexes negative
    assert 50 < a(qr, "RElbowRoll") < 70  # right elbow flexes positive
    assert abs(a(ql, "RElbowRoll")) < 12
    m = pose(rest, {"lhumerus": deg("z", -90), "rhumerus": R_DOWN, "lradius": flex(C_LRADIUS, 60)})
    directions_match(m, method)


def test_algorithm2_elbow_is_exact_about_the_hinge(rest):
    arms = {"lhumerus": L_DOWN, "rhumerus": R_DOWN}
    q = angles(pose(rest, {**arms, "lradius": flex(C_LRADIUS, 45)}))
    assert a(q, "LElbowRoll") == pytest.approx(-45, abs=0.01)


@pytest.mark.parametrize("method", METHODS)
def test_trunk_lean(rest, method):
    arms = {"lhumerus": L_DOWN, "rhumerus": R_DOWN}
    fwd = angles(pose(rest, {**arms, "lowerback": deg("y", 20)}), method)  # bows forward
    left = angles(pose(rest, {**arms, "lowerback": deg("x", -10)}), method)  # leans to their left
    assert -23 < a(fwd, "HipPitch") < -18  # - = bow forward
    assert 8 < a(left, "HipRoll") < 11  # + = lean left


def test_clamped_at_the_ranges(rest):
    tpose = angles(rest)  # arms straight out sideways: roll 90 deg > 89.5 deg limit
    assert a(tpose, "LShoulderRoll") == pytest.approx(np.degrees(UPPER[JOINT_INDEX["LShoulderRoll"]]))
    assert a(tpose, "RShoulderRoll") == pytest.approx(np.degrees(LOWER[JOINT_INDEX["RShoulderRoll"]]))
    bent = angles(pose(rest, {"lhumerus": L_DOWN, "rhumerus": R_DOWN, "lradius": flex(C_LRADIUS, 130)}))
    assert a(bent, "LElbowRoll") == pytest.approx(np.degrees(LOWER[JOINT_INDEX["LElbowRoll"]]))
    straight = angles(pose(rest, {"lhumerus": L_DOWN, "rhumerus": R_DOWN}))
    assert a(straight, "LElbowRoll") == pytest.approx(
        np.degrees(UPPER[JOINT_INDEX["LElbowRoll"]])
    )  # -0.5 deg


def _one_entry(tmp_path, text: str):
    p = tmp_path / "corr.yaml"
    p.write_text("entries:\n" + text)
    return imit.load_correspondence(PEPPER, p)


def test_dof_truncation_one_and_two_dof(rest, tmp_path):
    elbow = _one_entry(
        tmp_path, "  - {human: lradius, parent: lhumerus, joints: [LElbowRoll], axes: z, rest: [1, 0, 0]}\n"
    )
    human = imit.HumanPose.of(rest)
    al = imit.alignments(elbow, human)["lradius"].rotation  # shortest arc: x -> the bone
    wanted = R.from_euler("ZXY", [-0.5, 0.4, 0.3])  # roll kept, the rest dropped
    m = pose(rest, {"lradius": wanted * al.inv()})
    q = imit.algorithm2_angles(PEPPER, elbow, imit.HumanPose.of(m))
    assert a(q, "LElbowRoll") == pytest.approx(-0.5, abs=1e-9)
    for j in ("LShoulderPitch", "LElbowYaw", "LWristYaw"):
        assert a(q, j) == STAND_INIT[JOINT_INDEX[j]]  # not driven by this entry

    head = _one_entry(
        tmp_path,
        "  - {human: head, parent: thorax, joints: [HeadYaw, HeadPitch], axes: zy, rest: [0, 0, 1]}\n",
    )
    al = imit.alignments(head, human)["head"].rotation
    m = pose(rest, {"head": R.from_euler("ZYX", [0.3, 0.2, 0.5]) * al.inv()})
    q = imit.algorithm2_angles(PEPPER, head, imit.HumanPose.of(m))
    assert a(q, "HeadYaw") == pytest.approx(0.3, abs=1e-9)
    assert a(q, "HeadPitch") == pytest.approx(0.2, abs=1e-9)  # the 0.5 rad head roll is dropped


def test_three_dof_shoulder_keeps_all_three(rest):
    m = pose(
        rest, {"lhumerus": deg("z", -90) * deg("y", 30), "rhumerus": R_DOWN}
    )  # twisted 30 deg about its own axis, then swung forward
    human = imit.HumanPose.of(m)
    entries = imit.load_correspondence(PEPPER)
    al = imit.alignments(entries, human)
    # T' = B^-1 Q A: B aligns the thorax (the trunk entry), A the upper arm
    expected = (
        al["thorax"].rotation.inv() * deg("z", -90) * deg("y", 30) * al["lhumerus"].rotation
    ).as_euler("YZX")
    q = imit.algorithm2_angles(PEPPER, entries, human)
    np.testing.assert_allclose(
        [a(q, "LShoulderPitch"), a(q, "LShoulderRoll"), a(q, "LElbowYaw")], expected, atol=1e-9
    )
    assert abs(expected[0]) < 0.05 and abs(expected[1]) < 0.05 and abs(expected[2] - np.radians(30)) < 0.05


def test_mirror_style_swaps_sides(rest):
    side = pose(rest, {"lhumerus": deg("x", -45), "rhumerus": R_DOWN})
    q = angles(side, style="mirror")
    assert -50 < a(q, "RShoulderRoll") < -35  # Pepper's right arm goes out, as in a mirror
    assert a(q, "LShoulderRoll") < 3
    head = angles(pose(rest, {"lhumerus": L_DOWN, "rhumerus": R_DOWN, "head": deg("z", 30)}), style="mirror")
    assert -31 < a(head, "HeadYaw") < -29
    directions_match(side, "algorithm2", style="mirror")


def _waving(rest, frames=60):
    t = np.arange(frames)
    # the left arm swings out sideways between hanging and 30 deg below horizontal
    return pose(
        rest, {"lhumerus": [deg("x", -60 + 30 * np.sin(k / 6)) for k in t], "rhumerus": R_DOWN}, frames
    )


def test_delay_is_exactly_n_frames(rest):
    m = _waving(rest)
    q0 = imit.imitate(PEPPER, m, delay_s=0.0, fps=30)
    q15 = imit.imitate(PEPPER, m, delay_s=0.5, fps=30)
    np.testing.assert_array_equal(q15[:15], np.tile(STAND_INIT, (15, 1)))  # rest until the buffer fills
    np.testing.assert_array_equal(q15[15:], q0[:-15])


def test_delay_frames():
    assert [imit.delay_frames(d, 30) for d in (0.5, 1.0, 2.0)] == [15, 30, 60]
    assert imit.delay_frames(0, 30) == 0
    with pytest.raises(InputError):
        imit.delay_frames(-0.5, 30)
    with pytest.raises(InputError):
        imit.delay_frames(0.51, 30)  # 15.3 frames


def test_velocity_limited(rest):
    m = pose(rest, {"lhumerus": [L_DOWN] * 5 + [deg("z", -90)] * 25, "rhumerus": R_DOWN}, 30)
    q = imit.imitate(PEPPER, m, fps=30)
    steps = np.abs(np.diff(q, axis=0))
    assert np.all(steps <= VELOCITY / 30 + 1e-12)
    assert q[-1, JOINT_INDEX["LShoulderPitch"]] < 0.05  # it gets there


def test_arm_closed_form_inverts_fk():
    rng = np.random.default_rng(0)
    q = np.tile(STAND_INIT, (400, 1))
    for side, sgn in (("L", 1), ("R", -1)):
        q[:, JOINT_INDEX[f"{side}ShoulderPitch"]] = rng.uniform(-1.5, 1.5, 400)
        q[:, JOINT_INDEX[f"{side}ShoulderRoll"]] = sgn * rng.uniform(0.1, 1.2, 400)
        q[:, JOINT_INDEX[f"{side}ElbowYaw"]] = rng.uniform(-1.8, 1.8, 400)
        q[:, JOINT_INDEX[f"{side}ElbowRoll"]] = -sgn * rng.uniform(0.2, 1.5, 400)
    dirs = imit.robot_arm_directions(PEPPER, q)
    for side in ("L", "R"):
        got = PEPPER.kinematics.arm_angles(dirs[f"{side}_upper_arm"], dirs[f"{side}_forearm"], side)
        back = q.copy()
        for k, j in enumerate(("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")):
            back[:, JOINT_INDEX[side + j]] = got[:, k]
        again = imit.robot_arm_directions(PEPPER, back)
        for key in ("upper_arm", "forearm"):
            cos = np.sum(again[f"{side}_{key}"] * dirs[f"{side}_{key}"], axis=1)
            assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 2.0


def test_fidelity_uses_the_delay(rest):
    m = _waving(rest, 90)
    human = imit.HumanPose.of(m)
    q = imit.imitate(PEPPER, m, delay_s=0.5, fps=30, human=human)
    right = imit.fidelity(PEPPER, q, human, 15)
    wrong = imit.fidelity(PEPPER, q, human, 0)
    assert right["upper_arm"] < 8 and wrong["upper_arm"] > right["upper_arm"] + 10


def test_real_clip_fidelity_direction_method_is_closer(cmu_dir):
    from rlfd_study.mocap.load import load_motion

    m = load_motion(cmu_dir / "13_17.amc", cmu_dir / "13.asf").clip_seconds(0, 10).resample(30)
    human = imit.HumanPose.of(m)

    def fid(meth: str, clear: bool) -> dict[str, float]:
        settings = imit.ImitationSettings(method=meth, body_clearance=clear)
        return imit.fidelity(PEPPER, imit.imitate(PEPPER, m, settings, human=human), human)

    free = {meth: fid(meth, False) for meth in METHODS}  # the methods alone, arms free to cross the chest
    assert free["direction"]["upper_arm"] < free["algorithm2"]["upper_arm"] < 12
    assert free["direction"]["mean"] < 25 and free["algorithm2"]["mean"] < 25
    for meth in METHODS:  # the guard rolled out of the tablet: 5-7 deg of direction error on this clip
        assert free[meth]["mean"] < fid(meth, True)["mean"] < free[meth]["mean"] + 8


def test_bundled_correspondence():
    entries = imit.load_correspondence(PEPPER)
    driven = [j for e in entries for j in e.joints]
    assert len(driven) == len(set(driven)) == 14  # every joint but KneePitch
    assert "KneePitch" not in driven


@pytest.mark.parametrize(
    "text, field",
    [
        (
            "  - {human: lhumerus, parent: thorax, joints: [LShoulderPitch, LShoulderTwist], axes: yz, rest: [1, 0, 0]}\n",
            "joints",
        ),
        (
            "  - {human: lupperarm, parent: thorax, joints: [LShoulderPitch], axes: y, rest: [1, 0, 0]}\n",
            "human",
        ),
        (
            "  - {human: lhumerus, parent: thorax, joints: [LShoulderPitch], axes: yz, rest: [1, 0, 0]}\n",
            "axes",
        ),
        (
            "  - {human: lhumerus, parent: thorax, joints: [LShoulderPitch], axes: y, rest: [1, 0, 0], sign: [2]}\n",
            "sign",
        ),
        ("  - {human: lhumerus, parent: thorax, joints: [LShoulderPitch], axes: y}\n", "entries[0]"),
        (
            "  - {human: lhumerus, parent: thorax, joints: [LShoulderPitch], axes: y, rest: [1, 0, 0], sign: [up]}\n",
            "sign",
        ),
        (
            "  - {human: lhumerus, parent: thorax, joints: [LShoulderPitch], axes: y, rest: [1, 0, 0],"
            " hinge: {bone: lradius, axis: z, sign: left}}\n",
            "hinge",
        ),
    ],
)
def test_bad_correspondence(tmp_path, text, field):
    p = tmp_path / "bad.yaml"
    p.write_text("# header\nentries:\n" + text)
    with pytest.raises(InputError) as err:
        imit.load_correspondence(PEPPER, p)
    assert err.value.line == 3 and field in str(err.value) and str(p) in str(err.value)


def test_bvh_names_accepted(tmp_path):
    p = tmp_path / "bvh.yaml"
    p.write_text(
        "entries:\n  - {human: LeftForeArm, parent: LeftArm, joints: [LElbowRoll], axes: z, rest: [1, 0, 0]}\n"
    )
    (e,) = imit.load_correspondence(PEPPER, p)
    assert (e.human, e.parent) == ("lradius", "lhumerus")
    p.write_text(
        "entries:\n  - {human: LeftShoulder, parent: thorax, joints: [LElbowRoll], axes: z, rest: [1, 0, 0]}\n"
    )
    with pytest.raises(InputError, match="CMU bone name"):  # clavicle in one release, humerus in the other
        imit.load_correspondence(PEPPER, p)


# -- torso reference (prone/seated performers) and ElbowYaw near a straight elbow -----------
def _prone(rest, frames=60, lean=85.0, wobble=15.0):
    """The whole body pitched forward ``lean`` degrees about the world y axis (lying face
    down), the thorax bowing a further +-``wobble`` deg over time; arms hanging."""
    t = np.arange(frames)
    m = pose(
        rest,
        {"lhumerus": L_DOWN, "rhumerus": R_DOWN, "lowerback": [deg("y", wobble * np.sin(k / 5)) for k in t]},
        frames,
    )
    q = m.rotations.copy()
    root = m.skeleton.bone_nodes.get("root", 0)
    q[:, root] = (deg("y", lean) * R.from_quat(q[:, root])).as_quat()
    return replace(m, rotations=q)


def test_prone_performer_world_reference_pins_the_hips_clip_reference_shows_the_bow(rest):
    m = _prone(rest)
    entries = imit.load_correspondence(PEPPER)
    human = imit.HumanPose.of(m)
    hip = JOINT_INDEX["HipPitch"]
    world = clamp(
        imit.algorithm2_angles(PEPPER, entries, human, replace(imit.LITERAL, torso_reference="world"))
    )[:, hip]
    clip = clamp(
        imit.algorithm2_angles(PEPPER, entries, human, replace(imit.LITERAL, torso_reference="clip"))
    )[:, hip]
    assert np.mean(world <= LOWER[hip] + 1e-3) > 0.9  # the paper's reference: at the limit
    assert np.mean((clip <= LOWER[hip] + 1e-3) | (clip >= UPPER[hip] - 1e-3)) == 0
    wob = np.radians(15 * np.sin(np.arange(60) / 5))
    assert np.corrcoef(clip, -wob)[0, 1] > 0.99  # Pepper bows with the thorax's change (- = forward)
    assert np.ptp(clip) == pytest.approx(np.ptp(wob), rel=0.1)
    assert imit.choose_torso_reference(PEPPER, entries, human, "auto") == "clip"
    np.testing.assert_array_equal(
        imit.imitate(PEPPER, m, fps=30),
        imit.imitate(PEPPER, m, imit.ImitationSettings(torso_reference="clip"), fps=30),
    )


def test_upright_performer_keeps_the_world_reference(rest):
    m = pose(rest, {"lhumerus": L_DOWN, "rhumerus": R_DOWN, "lowerback": deg("y", 20)}, 5)  # a steady crouch
    entries = imit.load_correspondence(PEPPER)
    human = imit.HumanPose.of(m)
    assert imit.choose_torso_reference(PEPPER, entries, human, "auto") == "world"
    q = imit.algorithm2_angles(PEPPER, entries, human, replace(imit.LITERAL, torso_reference="auto"))
    assert -23 < np.degrees(q[0, JOINT_INDEX["HipPitch"]]) < -18  # the crouch is imitated, not removed
    with pytest.raises(InputError, match="torso reference"):
        imit.choose_torso_reference(PEPPER, entries, human, "pelvis")


def test_posture_heading_is_defined_when_lying(rest):
    m = _prone(rest, wobble=0.0)
    h = imit.posture_heading(imit.HumanPose.of(m)).as_euler("ZYX")[:, 0]
    assert np.ptp(h) < 1e-6  # a constant heading (root_heading's forward axis points at the floor)


def test_straight_arm_with_tiny_noise_does_not_flick_elbow_yaw(rest):
    """Elbow nearly straight (3.5 deg) with ~1 deg of deterministic jitter (the instructor's
    forearm direction says nothing about the twist): the closed form's ElbowYaw swings by
    radians frame to frame without the hold; with it, ElbowYaw stays put."""
    rng = np.random.default_rng(7)
    frames = 40
    bends = 3.5 + 0.3 * rng.standard_normal(frames)  # just over the 0.05 rad hold threshold
    axes = rng.standard_normal((frames, 3)) * 0.02  # ~1 deg of marker jitter
    m = pose(
        rest,
        {
            "lhumerus": deg("z", -90),
            "rhumerus": R_DOWN,
            "lradius": [R.from_rotvec(ax) * flex(C_LRADIUS, b) for ax, b in zip(axes, bends)],
        },
        frames,
    )
    entries = imit.load_correspondence(PEPPER)
    human = imit.HumanPose.of(m)
    k = JOINT_INDEX["LElbowYaw"]
    old = imit.direction_angles(PEPPER, entries, human)[:, k]
    new = imit.direction_angles(PEPPER, entries, human, replace(imit.LITERAL, elbow_yaw_hold=True))[:, k]
    # after the first 20 frames (the held value glides from StandInit's over the first ones)
    assert np.abs(np.diff(old[20:])).max() > 0.3  # the flick the hold removes (the old code fails here)
    assert np.abs(np.diff(new[20:])).max() < min(0.1, np.abs(np.diff(old[20:])).max() / 5)
    assert np.abs(np.diff(new)).max() < np.abs(np.diff(old)).max()


def test_elbow_yaw_follows_a_bent_elbow_and_tie_near_180_deg_is_stable():
    q = np.tile(STAND_INIT, (30, 1))
    k, r = JOINT_INDEX["LElbowYaw"], JOINT_INDEX["LElbowRoll"]
    q[:, r] = -1.0  # bent 57 deg: fully weighted
    q[:, k] = np.linspace(-1.0, 1.0, 30)
    np.testing.assert_allclose(imit.condition_elbow_yaw(PEPPER, q)[:, k], q[:, k])
    # a twist at 180 deg, its Euler angle +pi in one copy and -pi in the other (1e-9 apart)
    a, b = q.copy(), q.copy()
    a[:, k], b[:, k] = np.pi - 1e-9, -np.pi + 1e-9
    np.testing.assert_array_equal(
        imit.condition_elbow_yaw(PEPPER, a)[:, k], imit.condition_elbow_yaw(PEPPER, b)[:, k]
    )
    assert not np.array_equal(clamp(a)[:, k], clamp(b)[:, k])  # the plain clamp puts them at opposite ends
