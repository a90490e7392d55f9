"""ASF/AMC and BVH readers: hand-computed poses, real CMU clips, conventions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rlfd_study.errors import InputError
from rlfd_study.mocap import names as namelib
from rlfd_study.mocap.asf_amc import read_amc, read_asf, rest_motion
from rlfd_study.mocap.bvh import infer_scale, parse_bvh, read_bvh
from rlfd_study.mocap.load import load_motion
from rlfd_study.mocap.motion import CMU_UNIT_M, Motion, Skeleton

FIX = Path(__file__).parent / "fixtures" / "mocap"
AMC_CLIPS = [("13_17.amc", "13.asf"), ("13_18.amc", "13.asf"), ("124_01.amc", "124.asf")]
BVH_CLIPS = ["126_10.bvh", "126_03.bvh", "126_01.bvh", "79_03.bvh"]
#: clips where the subject stands upright (the 126 swimmers lie on a bench)
STANDING = ["13_17.amc", "13_18.amc", "124_01.amc", "79_03.bvh"]
NEEDED = [
    "root",
    "lhumerus",
    "lradius",
    "lwrist",
    "lhand",
    "rhumerus",
    "rradius",
    "rwrist",
    "rhand",
    "head",
    "thorax",
    "lclavicle",
    "rclavicle",
    "lfemur",
    "rfemur",
    "ltibia",
    "rtibia",
]


# -- hand-built skeletons with hand-computed answers -----------------------------------
def _two_node_motion(yaw_deg: list[float], root_x: list[float], fps: float = 1.0) -> Motion:
    """Root plus one node 1 m ahead of it (+x), the root turning about z by ``yaw_deg``."""
    from scipy.spatial.transform import Rotation

    sk = Skeleton(
        names=("root", "a"),
        parents=np.array([-1, 0]),
        offsets=np.array([[0.0, 0, 0], [1.0, 0, 0]]),
        points={"root": 0, "a": 1},
    )
    t = len(yaw_deg)
    rot = np.zeros((t, 2, 4))
    rot[..., 3] = 1.0
    rot[:, 0] = Rotation.from_euler("z", np.asarray(yaw_deg)[:, None], degrees=True).as_quat()
    root = np.stack([root_x, np.zeros(t), np.linspace(1.0, 1.2, t)], axis=1)
    return Motion(sk, fps, root, rot)


def test_resample_slerps_rotations_across_the_euler_seam():
    # 170 deg -> -170 deg is a 20 deg turn through 180 deg: averaging the Euler angles
    # (or the quaternion components) would give 0 deg and put node a behind the root
    m = _two_node_motion([170.0, -170.0], [0.0, 1.0])
    r = m.resample(2.0)
    assert r.n_frames == 4 and r.fps == 2.0
    _, pos = r.positions(["a"])
    np.testing.assert_allclose(r.root_positions[1], [0.5, 0.0, 1.1], atol=1e-12)  # root: linear
    np.testing.assert_allclose(pos[1, 0], r.root_positions[1] + [-1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(pos[2:, 0], m.positions(["a"])[1][[1, 1], 0], atol=1e-9)  # past the end: held


def test_repeat_continues_the_root_path_horizontally():
    m = _two_node_motion([0.0, 10.0, 20.0], [0.0, 0.1, 0.3])
    r = m.repeat(3)
    assert r.n_frames == 9
    np.testing.assert_allclose(
        r.root_positions[:, 0], [0, 0.1, 0.3, 0.3, 0.4, 0.6, 0.6, 0.7, 0.9], atol=1e-12
    )
    np.testing.assert_allclose(
        r.root_positions[:, 2], np.tile(m.root_positions[:, 2], 3), atol=1e-12
    )  # height kept
    np.testing.assert_allclose(r.rotations, np.tile(m.rotations, (3, 1, 1)))
    with pytest.raises(InputError):
        m.repeat(0)


def test_asf_amc_hand_computed_positions():
    m = read_amc(FIX / "tiny.amc", FIX / "tiny.asf")
    s = CMU_UNIT_M
    assert s == pytest.approx(0.056444, abs=1e-6)
    _, p = m.positions(["root", "up", "arm"])
    # frame 1: arm axis C = Rz(90), so rx 30 about C's x = 30 deg about file +y:
    # arm end = (0,10,0) + Ry(30)(5,0,0) = (4.3301, 10, -2.5) file -> world (z, x, y)
    c, sn = np.cos(np.radians(30)), np.sin(np.radians(30))
    np.testing.assert_allclose(p[0], s * np.array([[0, 0, 0], [0, 0, 10], [-5 * sn, 5 * c, 10]]), atol=1e-9)
    # frame 2: root at (1,2,3) turned Ry(90), up rz 90: up end (1,2,13), arm end (1,7,13)
    np.testing.assert_allclose(p[1], s * np.array([[3, 1, 2], [13, 1, 2], [13, 1, 7]]), atol=1e-9)
    assert m.skeleton.names == ("root", "up", "arm", "arm_end")
    assert m.fps == 120.0


def test_bvh_hand_computed_positions_channel_order():
    m = read_bvh(FIX / "tiny.bvh", scale="cm")
    _, p = m.positions(["Hips", "A", "A_end"])
    # frame 1: A rotates Zrotation 90 then Xrotation 90 -> Rz(90) @ Rx(90): (0,0,5) -> (5,0,0)
    np.testing.assert_allclose(p[0], 0.01 * np.array([[0, 0, 0], [0, 0, 10], [0, 5, 10]]), atol=1e-12)
    # frame 2: root at (1,2,3), Yrotation 90: A (1,12,3), end (6,12,3) -> world (z, x, y)
    np.testing.assert_allclose(p[1], 0.01 * np.array([[3, 1, 2], [3, 1, 12], [3, 6, 12]]), atol=1e-12)
    assert m.fps == 2.0 and m.duration == 1.0


def test_bvh_scale_inference_refuses_a_figure_of_no_known_unit():
    # tiny.bvh is 10 units tall with no recognised naming: no unit makes that an adult
    data = parse_bvh((FIX / "tiny.bvh").read_text(), "tiny.bvh")
    with pytest.raises(InputError, match="--scale") as info:
        infer_scale(data, "tiny.bvh")
    assert "standing height over the first frames 10" in str(info.value)
    with pytest.raises(InputError, match="scale"):
        read_bvh(FIX / "tiny.bvh", scale="furlong")
    assert read_bvh(FIX / "tiny.bvh", scale="inch").notes.scale_m == 0.0254


# -- the real CMU clips -----------------------------------------------------------------
def _load_all(cmu_dir):
    out = {amc: load_motion(cmu_dir / amc, cmu_dir / asf) for amc, asf in AMC_CLIPS}
    out.update({b: load_motion(cmu_dir / b) for b in BVH_CLIPS})
    return out


@pytest.fixture(scope="module")
def clips(cmu_dir):
    return _load_all(cmu_dir)


def test_every_clip_parses_with_known_frame_counts(clips):
    frames = {
        "13_17.amc": 4840,
        "13_18.amc": 3000,
        "124_01.amc": 643,
        "126_10.bvh": 1253,
        "126_03.bvh": 2583,
        "126_01.bvh": 2593,
        "79_03.bvh": 843,
    }
    for name, m in clips.items():
        assert m.n_frames == frames[name], name
        assert m.fps == 120.0, name
        assert np.isfinite(m.rotations).all()


def test_canonical_joints_resolve_everywhere(clips):
    for m in clips.values():
        _, p = m.positions(NEEDED)
        assert p.shape[1] == len(NEEDED)
        for bone in ("lhumerus", "lradius", "rhumerus", "thorax", "head"):
            m.local_rotation(bone)
    assert len(clips["13_17.amc"].skeleton.points) == 31


def test_bone_lengths_constant_across_frames(clips):
    for name, m in clips.items():
        pos, _ = m.forward_kinematics()
        par = m.skeleton.parents
        seg = np.linalg.norm(pos[:, 1:] - pos[:, par[1:]], axis=-1)
        np.testing.assert_allclose(
            seg,
            np.broadcast_to(np.linalg.norm(m.skeleton.offsets[1:], axis=1), seg.shape),
            atol=1e-9,
            err_msg=name,
        )


def test_duration_survives_resampling(clips):
    for name, m in clips.items():
        r = m.resample(30.0)
        assert r.fps == 30.0
        assert abs(r.duration - m.duration) <= 0.5 / 30 + 1e-9, name
        # the resampled pose at t = 1 s is the source pose at frame 120
        np.testing.assert_allclose(r.positions(["lhand"])[1][30], m.positions(["lhand"])[1][120], atol=1e-9)


def test_standing_height_is_human_scale(clips):
    for name in STANDING:
        _, p = clips[name].positions(["head", "ltoes", "rtoes"])
        height = (p[:, 0, 2] - np.minimum(p[:, 1, 2], p[:, 2, 2])).max()
        assert 1.4 <= height <= 2.0, (name, height)


def test_frame0_convention_root_at_origin_facing_plus_x(clips):
    from scipy.spatial.transform import Rotation

    for name, m in clips.items():
        assert np.allclose(m.root_positions[0, :2], 0.0), name
        assert 0.3 < m.root_positions[0, 2] < 1.3, name
    for name in STANDING:
        m = clips[name]
        fwd = Rotation.from_quat(m.rotations[0, 0]).apply([1.0, 0, 0])
        assert fwd[0] > 0.9 and abs(fwd[1]) < 1e-9, name
        _, p = m.positions(["lclavicle", "rclavicle"])
        assert p[0, 0, 1] > p[0, 1, 1] + 0.1, name  # left shoulder at +y


def test_lying_swimmer_has_head_towards_plus_x(clips):
    m = clips["126_10.bvh"]
    _, p = m.positions(["root", "head"])
    d = p[0, 1] - p[0, 0]
    assert d[0] > 0.3 and abs(d[1]) < 0.35


def test_asf_and_bvh_agree_on_directions(cmu_dir):
    """Rest pose of both conventions: left at +y, up +z, toes forward (+x)."""
    asf = rest_motion(read_asf(cmu_dir / "13.asf"))
    bvh = read_bvh(cmu_dir / "79_03.bvh")
    rest = bvh.clip_frames(0, 1)
    from dataclasses import replace

    q = np.zeros_like(rest.rotations)
    q[..., 3] = 1.0
    rest = replace(rest, rotations=q)
    for m in (asf, rest):
        _, p = m.positions(["lhand", "rhand", "head", "ltoes", "lfoot", "root"])
        assert p[0, 0, 1] > 0.1 and p[0, 1, 1] < -0.1  # left hand +y, right hand -y
        assert p[0, 2, 2] > p[0, 5, 2] + 0.4  # head above the root
        assert p[0, 3, 0] > p[0, 4, 0]  # toes ahead of the ankle (+x)


def test_bvh_3dsmax_names_map_to_cmu_bones(cmu_dir):
    m = read_bvh(cmu_dir / "126_10.bvh")
    sk = m.skeleton
    assert namelib.convention(sk.names) == "3dsmax"
    assert set(sk.bone_nodes) == set(namelib.CMU_BONES)
    node = {n: j for j, n in enumerate(sk.names)}
    assert sk.bone_nodes["lhumerus"] == node["LeftShoulder"]
    assert sk.bone_nodes["lradius"] == node["LeftElbow"]
    assert sk.bone_nodes["upperback"] == node["Chest"] and sk.bone_nodes["thorax"] == node["Chest2"]
    assert sk.bone_nodes["upperneck"] == node["Neck"]
    # the elbow point (end of the humerus) is the LeftElbow joint; the shoulder is LeftShoulder
    assert sk.canonical_points["lhumerus"] == node["LeftElbow"]
    assert sk.canonical_points["lclavicle"] == node["LeftShoulder"]
    assert sk.canonical_points["head"] == node["Head_end"]
    # the humerus in the BVH is as long as in an ASF of a similar adult (0.25-0.35 m)
    assert 0.22 < np.linalg.norm(sk.offsets[node["LeftElbow"]]) < 0.35


def test_amc_parse_and_fk_are_vectorised(cmu_dir):
    """13_17 has 4840 frames; the timing target lives in benchmarks/, this checks shapes."""
    m = read_amc(cmu_dir / "13_17.amc", cmu_dir / "13.asf")
    pos, quats = m.forward_kinematics()
    assert pos.shape == (4840, m.skeleton.n_nodes, 3) and quats.shape == (4840, m.skeleton.n_nodes, 4)
