"""Instant attention (Algorithm 1): built cases that expose mistakes, then a real boxing clip."""

from __future__ import annotations

import numpy as np
import pytest

from rlfd_study.engagement.attention import FilterSettings, ParticleFilterBank, instant_attention
from rlfd_study.errors import InputError

FPS = 30.0
SWING = 5  # index of the joint that starts to swing


def gliding_body(frames: int = 90, swing_from: int = 30) -> np.ndarray:
    """10 joints gliding at constant velocity (1 m/s forward, 0.2 m/s sideways), joint 3
    still, joint SWING swinging unpredictably (two incommensurate sines) from ``swing_from``."""
    t = np.arange(frames) / FPS
    base = np.random.default_rng(1).normal(size=(10, 3)) * 0.3
    pos = base[None] + np.array([1.0, 0.2, 0.0])[None, None] * t[:, None, None]
    pos[:, 3] = base[3]
    s = t[swing_from:] - swing_from / FPS
    pos[swing_from:, SWING, 2] += 0.25 * np.sin(2 * np.pi * 1.5 * s)
    pos[swing_from:, SWING, 0] += 0.15 * np.sin(2 * np.pi * 2.3 * s)
    return pos


NAMES = [f"j{i}" for i in range(10)]


KERNELS = ["numba", "numpy"]


@pytest.mark.parametrize("kernel", KERNELS)
def test_unpredictable_joint_wins_within_a_few_frames_and_keeps_it(kernel):
    trace = instant_attention(gliding_body(), NAMES, FilterSettings(kernel=kernel), seed=0)
    after = trace.joint[30:]
    first = int(np.argmax(after == SWING))
    assert after[first] == SWING and first <= 3  # the swing starts moving at frame 31
    assert np.mean(after[first:] == SWING) > 0.95
    assert trace.names[trace.joint[60]] == "j5"
    np.testing.assert_allclose(trace.point[60], gliding_body()[60, SWING])


@pytest.mark.parametrize("kernel", KERNELS)
def test_predictable_and_still_clouds_shrink(kernel):
    trace = instant_attention(gliding_body(), NAMES, FilterSettings(kernel=kernel), seed=0)
    calm = [i for i in range(10) if i != SWING]
    assert np.all(trace.sigma[25, calm] < 0.01)  # from sigma_init = 1
    assert np.all(trace.sigma[60, calm] < 0.01)
    assert trace.sigma[60, 3] < 0.01  # the still joint
    assert trace.sigma[60, SWING] > 50 * trace.sigma[60, calm].max()


def test_centimetres_find_the_swing_metres_do_not():
    pos = gliding_body()
    cm = instant_attention(pos, NAMES, FilterSettings(length_unit="cm"), seed=0)
    m = instant_attention(pos, NAMES, FilterSettings(length_unit="m"), seed=0)
    calm = [i for i in range(10) if i != SWING]
    ratio_cm = cm.sigma[40:, SWING] / cm.sigma[40:, calm].max(axis=1)
    ratio_m = m.sigma[40:, SWING] / m.sigma[40:, calm].max(axis=1)
    assert np.median(ratio_cm) > 50
    assert np.median(ratio_m) < 2  # flat likelihood: every cloud about the same size
    assert np.mean(cm.joint[40:] == SWING) > 0.95


def test_cmu_forearm_swing_found_in_centimetres_not_in_metres(cmu_dir):
    """The issue's measurement: subject 13 gliding at constant velocity (arms hanging),
    the left forearm starts to swing after 1 s; all 31 joints tracked."""
    from dataclasses import replace

    from scipy.spatial.transform import Rotation

    from rlfd_study.mocap.load import load_motion

    rest = load_motion(cmu_dir / "13.asf")
    sk, frames = rest.skeleton, 90
    t = np.arange(frames) / FPS
    q = np.tile(rest.rotations[:1], (frames, 1, 1))
    q[:, sk.bone_nodes["lhumerus"]] = Rotation.from_euler("x", -90, degrees=True).as_quat()
    q[:, sk.bone_nodes["rhumerus"]] = Rotation.from_euler("x", 90, degrees=True).as_quat()
    swing = np.where(t >= 1, 50 * np.abs(np.sin(2 * np.pi * (t - 1))), 0) + 10  # degrees, elbow forward
    q[:, sk.bone_nodes["lradius"]] = Rotation.from_euler("y", -swing[:, None], degrees=True).as_quat()
    root = rest.root_positions[:1] + np.array([0.8, 0.3, 0.0]) * t[:, None]
    pos, _ = replace(rest, root_positions=root, rotations=q).forward_kinematics()
    names = sorted(sk.canonical_points, key=sk.canonical_points.get)
    assert len(names) == 31
    points = pos[:, [sk.point_index(n) for n in names]]
    forearm = [names.index(n) for n in ("lradius", "lwrist", "lhand", "lfingers", "lthumb")]
    for seed in (0, 1):
        cm = instant_attention(points, names, FilterSettings(length_unit="cm"), seed=seed)
        m = instant_attention(points, names, FilterSettings(length_unit="m"), seed=seed)
        assert np.isin(cm.joint[31], forearm)  # the first frame the forearm moves
        assert np.mean(np.isin(cm.joint[31:], forearm)) > 0.9
        assert np.mean(np.isin(m.joint[31:], forearm)) < 0.5


def test_same_seed_same_trace_other_seed_other_draws():
    pos = gliding_body()
    a = instant_attention(pos, NAMES, seed=7)
    b = instant_attention(pos, NAMES, seed=7)
    c = instant_attention(pos, NAMES, seed=8)
    np.testing.assert_array_equal(a.joint, b.joint)
    np.testing.assert_array_equal(a.sigma, b.sigma)
    assert a.switches == b.switches
    assert not np.array_equal(a.sigma, c.sigma)


def test_switch_count_matches_the_joint_sequence():
    trace = instant_attention(gliding_body(), NAMES, seed=3)
    assert trace.switches == int(np.sum(trace.joint[1:] != trace.joint[:-1]))
    assert trace.switches >= 1  # ties among the calm joints before the swing, then the swing


def test_resampling_keeps_the_cloud_on_a_still_joint():
    bank = ParticleFilterBank(
        np.array([[0.1, 0.2, 1.0], [0.0, 0.0, 0.5]]), FilterSettings(particles=300), seed=0
    )
    for _ in range(20):
        bank.step(np.array([[0.1, 0.2, 1.0], [0.0, 0.0, 0.5]]))
    world = bank.particles_world()
    assert world.shape == (2, 300, 3)
    np.testing.assert_allclose(world.mean(axis=1), [[0.1, 0.2, 1.0], [0.0, 0.0, 0.5]], atol=0.003)


def test_sigma_options_change_the_filter():
    pos = gliding_body()
    base = instant_attention(pos, NAMES, seed=0)
    pred = instant_attention(pos, NAMES, FilterSettings(measure="predicted"), seed=0)
    std = instant_attention(pos, NAMES, FilterSettings(noise="std"), seed=0)
    assert not np.array_equal(base.sigma, pred.sigma)
    assert not np.array_equal(base.sigma, std.sigma)
    # whatever the option, the swing wins
    for tr in (pred, std):
        assert np.mean(tr.joint[40:] == SWING) > 0.9


def test_particles_kept_for_the_overlay():
    trace = instant_attention(
        gliding_body(20), NAMES, FilterSettings(particles=50), seed=0, keep_particles=True
    )
    assert trace.particles.shape == (20, 10, 50, 3)
    assert np.abs(trace.particles[10].mean(axis=1) - gliding_body(20)[10]).max() < 0.05


@pytest.mark.parametrize(
    "kwargs", [{"length_unit": "km"}, {"particles": 0}, {"alpha": 0.0}, {"noise": "x"}, {"kernel": "cuda"}]
)
def test_bad_settings(kwargs):
    with pytest.raises(InputError):
        instant_attention(gliding_body(5), NAMES, FilterSettings(**kwargs))


def test_bad_positions():
    with pytest.raises(InputError):
        instant_attention(np.zeros((5, 3, 3)), NAMES)
    pos = gliding_body(5)
    pos[2, 1, 0] = np.nan
    with pytest.raises(InputError):
        instant_attention(pos, NAMES)
    pos[2, 1, 0] = 3e38  # finite in float64, infinite in the filter's float32 centimetres
    with pytest.raises(InputError, match="metres"):
        instant_attention(pos, NAMES)


ARMS = [
    f"{s}{b}" for s in "lr" for b in ("clavicle", "humerus", "radius", "wrist", "hand", "fingers", "thumb")
]
HIPS = ["root", "lhipjoint", "rhipjoint"]
UPPER = HIPS + ["lowerback", "upperback", "thorax", "lowerneck", "upperneck", "head"] + ARMS


@pytest.fixture(scope="module")
def boxing(cmu_dir):
    from rlfd_study.mocap.load import load_motion

    motion = load_motion(cmu_dir / "13_17.amc", cmu_dir / "13.asf").resample(FPS)
    pos, _ = motion.forward_kinematics()
    return motion, pos


def test_boxing_attention_on_hands_and_arms(boxing):
    motion, pos = boxing
    idx = [motion.skeleton.point_index(n) for n in UPPER]
    trace = instant_attention(pos[:, idx], UPPER, seed=0)
    names = np.array(trace.joint_names)
    arms, hips = np.mean(np.isin(names, ARMS)), np.mean(np.isin(names, HIPS))
    assert arms > 0.75, trace.share()
    assert hips < 0.1, trace.share()


def test_boxing_all_joints_arms_far_above_hips(boxing):
    motion, pos = boxing
    names = sorted(motion.skeleton.canonical_points, key=motion.skeleton.canonical_points.get)
    assert len(names) == 31
    idx = [motion.skeleton.point_index(n) for n in names]
    trace = instant_attention(pos[:, idx], names, seed=0)
    attended = np.array(trace.joint_names)
    assert np.mean(np.isin(attended, ARMS)) > 10 * max(np.mean(np.isin(attended, HIPS)), 0.005)


def test_prediction_noise_is_normal_with_the_joint_spread():
    from rlfd_study.engagement.attention import _scaled_normal

    z = _scaled_normal(np.random.default_rng(0), np.array([1.0, 2.0], dtype=np.float32), 100001)
    assert z.shape == (3, 2, 100001)
    for k, sd in enumerate((1.0, 2.0)):
        x = z[:, k].ravel()
        assert abs(x.mean()) < 0.01 * sd and abs(x.std() - sd) < 0.01 * sd
        assert abs(np.mean(np.abs(x) > 2 * sd) - 0.0455) < 0.002  # Gaussian tails


def test_prediction_noise_odd_block_and_given_buffer():
    """An odd number of samples (3 * P * M odd) still fills every slot from its own draw,
    the buffer passed in is the one filled, and the same seed gives the same noise."""
    from rlfd_study.engagement.attention import _scaled_normal

    out = np.full((3, 1, 5), np.nan, dtype=np.float32)
    z = _scaled_normal(np.random.default_rng(3), np.array([2.0], dtype=np.float32), 5, out=out)
    assert z is out and np.all(np.isfinite(z)) and len(np.unique(z)) == 15
    np.testing.assert_array_equal(
        z, _scaled_normal(np.random.default_rng(3), np.array([2.0], dtype=np.float32), 5)
    )


@pytest.mark.parametrize("kernel", KERNELS)
def test_resampling_never_mixes_filters(kernel):
    """Many far-apart joints resampled together: every filter keeps exactly M particles,
    all near its own joint (a slip in the per-filter offsets would copy a neighbour's)."""
    rng = np.random.default_rng(5)
    base = rng.uniform(-1.0, 1.0, size=(40, 3)) + np.arange(40)[:, None] * np.array([1.0, 0.0, 0.0])
    bank = ParticleFilterBank(base, FilterSettings(particles=64, kernel=kernel), seed=1)
    for _ in range(15):
        bank.step(base + rng.normal(0.0, 0.03, size=base.shape))
        counts = bank._counts
        assert counts.min() >= 0 and np.all(counts.sum(axis=1) == 64)
    world = bank.particles_world()
    assert np.max(np.linalg.norm(world - base[:, None, :], axis=-1)) < 0.3


def _synced(src: ParticleFilterBank, dst: ParticleFilterBank) -> None:
    """Give ``dst`` the state of ``src``: cloud, sizes, last observations, generator."""
    dst.e[:] = src.e
    dst.sigma = src.sigma.copy()
    dst._prev, dst._delta = src._prev.copy(), src._delta.copy()
    dst.rng.bit_generator.state = src.rng.bit_generator.state


@pytest.mark.parametrize("particles", [500, 64, 7])  # 7: odd M takes the other noise layout
@pytest.mark.parametrize("measure", ["resampled", "predicted"])
def test_compiled_step_is_the_numpy_reference_bit_for_bit(cmu_dir, particles, measure):
    """From the same state, the compiled loops give the reference's new cloud, copy counts
    and sigma exactly (same float32 operations in the same order); on real boxing frames,
    the hard case for resampling (a few heavy particles, many copies)."""
    from rlfd_study.mocap.load import load_motion

    motion = load_motion(cmu_dir / "13_17.amc", cmu_dir / "13.asf").clip_seconds(0, 2).resample(FPS)
    pos, _ = motion.forward_kinematics()
    fast = ParticleFilterBank(
        pos[0], FilterSettings(particles=particles, measure=measure, kernel="numba"), seed=4
    )
    ref = ParticleFilterBank(
        pos[0], FilterSettings(particles=particles, measure=measure, kernel="numpy"), seed=4
    )
    uneven = 0
    for t in range(len(pos)):
        _synced(fast, ref)
        sigma_fast, sigma_ref = fast.step(pos[t]), ref.step(pos[t])
        np.testing.assert_array_equal(fast.e, ref.e)
        np.testing.assert_array_equal(fast._counts, ref._counts)
        np.testing.assert_array_equal(sigma_fast, sigma_ref)
        uneven += int(fast._counts.max() > 3)
    assert uneven > len(pos) // 2  # the resampling really was uneven, not a copy-through


@pytest.mark.parametrize("kernel", KERNELS)
def test_a_blown_up_cloud_stays_in_bounds(kernel):
    """Infinite cloud sizes give NaN weights; resampling must still pick particles of the
    filter (the compiled loop indexes without bounds checks)."""
    bank = ParticleFilterBank(np.zeros((4, 3)), FilterSettings(particles=32, kernel=kernel), seed=0)
    bank.sigma = np.array([np.inf, 1.0, 1.0, 1.0])
    with np.errstate(all="ignore"):
        bank.step(np.zeros((4, 3)))
    assert np.all(bank._counts >= 0) and np.all(bank._counts.sum(axis=1) == 32)
    assert np.all(np.isfinite(bank.e[:, 1:]))  # the other filters are untouched by it


def test_both_kernels_give_the_same_trace(boxing):
    """Three seconds of boxing, all 31 joints, each kernel on its own from the seed: the
    same trace."""
    motion, pos = boxing
    names = sorted(motion.skeleton.canonical_points, key=motion.skeleton.canonical_points.get)
    points = pos[:90, [motion.skeleton.point_index(n) for n in names]]
    fast = instant_attention(points, names, FilterSettings(kernel="numba"), seed=2)
    ref = instant_attention(points, names, FilterSettings(kernel="numpy"), seed=2)
    np.testing.assert_array_equal(fast.sigma, ref.sigma)
    np.testing.assert_array_equal(fast.joint, ref.joint)
