"""Gaze controller: smoothing, the largest cloud, hysteresis, minimum fixation, the named
acceleration tie-break, minimum-jerk shifts, pursuit."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from rlfd_study.engagement import gaze_controller as GC
from rlfd_study.engagement.attention import FilterSettings, instant_attention
from rlfd_study.engagement.settings import DEFAULT_GAZE, GazeSettings
from rlfd_study.robot.registry import load_robot
from rlfd_study.study.config import GazeConfig

PEPPER = load_robot("pepper")
HEAD_VELOCITY = GC.head_velocity(PEPPER)
FPS = 30.0
G = DEFAULT_GAZE


def g(**change) -> GazeSettings:
    """The default gaze settings with some changed."""
    return replace(G, **change)


def swing_clip(frames=120, on=30, off=90, limb=5):
    """10 joints gliding at constant velocity; ``limb`` swings (two incommensurate sines)
    from frame ``on`` to ``off``, then glides still again."""
    t = np.arange(frames) / FPS
    base = np.random.default_rng(1).normal(size=(10, 3)) * 0.3
    pos = base[None] + np.array([1.0, 0.2, 0.0])[None, None] * t[:, None, None]
    s = np.clip(t - on / FPS, 0, (off - on) / FPS)
    pos[:, limb, 2] += 0.25 * np.sin(2 * np.pi * 1.5 * s)
    pos[:, limb, 0] += 0.15 * np.sin(2 * np.pi * 2.3 * s)
    return pos


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_limb_that_starts_to_swing_takes_the_attention_and_holds_it(kernel, seed):
    pos = swing_clip()
    trace = instant_attention(pos, [f"j{i}" for i in range(10)], FilterSettings(kernel=kernel), seed=seed)
    sel = GC.select_attention(trace.sigma, pos, FPS, G)
    during = sel.joint[30:90] == 5
    assert during.any() and np.argmax(during) <= 0.5 * FPS  # taken within 0.5 s
    assert during.mean() >= 0.8  # held for at least 80 % of the swing
    # before the swing every cloud is the same up to the draw: joint 5 is one of 10 equals
    assert np.mean(sel.joint[:30] == 5) < 0.5


def test_minimum_fixation_is_kept():
    rng = np.random.default_rng(0)
    sigma = np.exp(rng.normal(size=(300, 6)) * 2)  # clouds that swap rank every frame
    pos = np.zeros((300, 6, 3))
    plain = dict(sigma_tau_s=0.0, tie_ratio=1.0, switch_ratio=1.0)
    sel = GC.select_attention(sigma, pos, FPS, g(**plain, return_fixation_s=G.min_fixation_s))
    runs = np.diff(np.flatnonzero(sel.shifts))
    assert len(runs) > 10 and runs.min() >= round(G.min_fixation_s * FPS)
    # the default: a shift back to the joint just left may come sooner, after return_fixation_s
    back = GC.select_attention(sigma, pos, FPS, g(**plain))
    at = np.flatnonzero(back.shifts)
    short = [i for i, r in enumerate(np.diff(at)) if r < round(G.min_fixation_s * FPS)]
    assert short and G.return_fixation_s < G.min_fixation_s
    for i in short:  # each short fixation ended by a return to the joint before it
        assert i >= 1 and back.joint[at[i + 1]] == back.joint[at[i - 1]]
        assert at[i + 1] - at[i] >= round(G.return_fixation_s * FPS)
    free = GC.select_attention(
        sigma, pos, FPS, g(sigma_tau_s=0.0, tie_ratio=1.0, switch_ratio=1.0, min_fixation_s=0.0)
    )
    assert free.switches > 3 * sel.switches
    np.testing.assert_array_equal(free.joint, np.argmax(sigma, axis=1))  # everything off: the argmax


def test_hysteresis_a_rival_must_be_clearly_larger():
    sigma = np.ones((60, 2))
    sigma[:, 0] = 2.0
    sigma[20:, 1] = 2.3  # 1.15 x the holder: below a switch ratio of 1.2
    sigma[40:, 1] = 2.6  # 1.3 x: above it
    pos = np.zeros((60, 2, 3))
    kw = dict(sigma_tau_s=0.0, tie_ratio=1.0, min_fixation_s=0.0)
    sel = GC.select_attention(sigma, pos, FPS, g(**kw, switch_ratio=1.2))
    assert np.all(sel.joint[:40] == 0) and np.all(sel.joint[40:] == 1)
    plain = GC.select_attention(sigma, pos, FPS, g(**kw, switch_ratio=1.0))
    assert np.all(plain.joint[20:] == 1)


def accelerating_pair(n=90):
    """Joint 0 at constant velocity (predictable), joint 1 accelerating (a 2 Hz sway)."""
    t = np.arange(n) / FPS
    pos = np.zeros((n, 2, 3))
    pos[:, 0, 0] = 0.5 * t
    pos[:, 1, 0] = 0.05 * np.sin(2 * np.pi * 2 * t)
    return pos


def test_the_largest_cloud_wins_where_the_acceleration_rule_picks_another():
    """Joint 1 (accelerating) has the larger cloud for 1 s, then joint 0's (constant velocity)
    is 1.8 times joint 1's, within tie_ratio 3, a 'tie': the default moves to joint 0,
    Algorithm 1's choice, within half a second; the named option tie_break_acceleration stays
    on joint 1, the accelerating one, to the end (once its acceleration has registered)."""
    pos = accelerating_pair()
    sigma = np.ones((len(pos), 2))
    sigma[:, 1] = 1.1
    sigma[30:, 0] = 2.0
    sel = GC.select_attention(sigma, pos, FPS, G)
    assert G.selection == "largest_cloud" and np.all(sel.joint[:30] == 1) and np.all(sel.joint[45:] == 0)
    accel = GC.select_attention(sigma, pos, FPS, g(selection="tie_break_acceleration"))
    assert np.all(accel.joint[15:] == 1)  # once its acceleration has registered


def test_a_rival_takes_over_once_its_smoothed_cloud_leads_by_the_margin():
    """Joint 1's cloud grows past joint 0's at frame 30: the attention moves once the
    0.5 s average of log sigma leads by switch_ratio, and stays there."""
    n = 120
    sigma = np.ones((n, 2))
    sigma[:, 0] = 2.0
    sigma[30:, 1] = 4.0
    log_s = GC.smooth_log_sigma(sigma, G.sigma_tau_s, FPS)
    lead = np.flatnonzero(log_s[:, 1] > log_s[:, 0] + math.log(G.switch_ratio))[0]
    sel = GC.select_attention(sigma, np.zeros((n, 2, 3)), FPS, G)
    assert np.all(sel.joint[:lead] == 0) and np.all(sel.joint[lead:] == 1)
    assert 30 < lead < 30 + G.sigma_tau_s * FPS  # within one time constant of the change


def test_tied_clouds_go_to_the_joint_moving_out_of_expectation():
    """selection: tie_break_acceleration (a named option): two clouds the same size up to
    noise: the joint whose motion departs from constant velocity wins whichever cloud the
    random draw makes larger; without ties, the draw decides."""
    pos = accelerating_pair()
    n = len(pos)
    rng = np.random.default_rng(3)
    tie = dict(selection="tie_break_acceleration", min_fixation_s=0.0, sigma_tau_s=0.0, switch_ratio=1.2)
    for _ in range(3):
        sigma = np.exp(rng.normal(scale=0.1, size=(n, 2)))
        sel = GC.select_attention(sigma, pos, FPS, g(**tie))
        assert np.all(sel.joint[15:] == 1)  # once the surprise has built up (0.4 s average)
        raw = GC.select_attention(sigma, pos, FPS, g(**tie | dict(tie_ratio=1.0, switch_ratio=1.0)))
        assert 0.2 < np.mean(raw.joint == 1) < 0.8


def test_ema_and_surprise():
    x = np.random.default_rng(0).normal(size=(50, 3))
    a = 1 - math.exp(-1 / (FPS * 0.2))
    ref = np.empty_like(x)
    ref[0] = x[0]
    for k in range(1, 50):
        ref[k] = ref[k - 1] + a * (x[k] - ref[k - 1])
    np.testing.assert_allclose(GC.ema(x, 0.2, FPS), ref, atol=1e-12)
    np.testing.assert_array_equal(GC.ema(x, 0.0, FPS), x)
    pos = np.zeros((10, 1, 3))
    pos[:, 0, 0] = 0.01 * np.arange(10) ** 2  # constant acceleration 0.02 m per frame^2
    np.testing.assert_allclose(GC.surprise(pos, 0.0, FPS)[2:, 0], 4.0)  # (2 cm)^2 in cm^2
    assert np.all(GC.surprise(pos, 0.0, FPS)[:2] == 0)


def test_gaze_shift_is_minimum_jerk_within_the_limits():
    n = 40
    target = np.zeros((n, 2))
    target[5:] = [0.6, -0.2]  # a 36 degree shift at frame 5 to a still target
    shifts = np.zeros(n, dtype=bool)
    shifts[[0, 5]] = True
    head = GC.head_motion(target, shifts, FPS, G, start=np.zeros(2), robot=PEPPER)
    speed = np.hypot(*np.diff(np.vstack([np.zeros(2), head]), axis=0).T) * FPS
    dur = GC.shift_duration(
        np.array([0.6, -0.2]),
        base_s=G.saccade_base_s,
        s_per_deg=G.saccade_s_per_deg,
        speed_fraction=G.speed_fraction,
        velocity=HEAD_VELOCITY,
    )
    assert dur == pytest.approx(0.1 + 0.004 * math.degrees(math.hypot(0.6, 0.2)))
    frames = math.ceil(dur * FPS)
    moving = speed[5 : 5 + frames]
    peak = int(np.argmax(moving))
    assert 0 < peak < frames - 1  # bell-shaped: rises to one peak, falls
    assert np.all(np.diff(moving[: peak + 1]) > 0) and np.all(np.diff(moving[peak:]) < 0)
    np.testing.assert_allclose(head[5 + frames - 1 :], np.tile([0.6, -0.2], (n - 4 - frames, 1)), atol=1e-12)
    assert np.all(speed[:5] == 0)
    step = np.abs(np.diff(head, axis=0))
    assert np.all(step <= G.speed_fraction * HEAD_VELOCITY / FPS * 1.875 / 1.5)  # far from the limit


def test_a_large_shift_is_slowed_to_the_velocity_limit():
    amp = np.array([3.5, 0.0])  # 200 degrees of yaw: the main sequence alone would pass 7.34 rad/s
    dur = GC.shift_duration(amp, base_s=0.1, s_per_deg=0.004, speed_fraction=0.8, velocity=HEAD_VELOCITY)
    assert 1.875 * 3.5 / dur == pytest.approx(0.8 * HEAD_VELOCITY[0])


def test_pursuit_follows_a_moving_joint_and_catches_up():
    n = 120
    t = np.arange(n) / FPS
    slow = np.stack([0.3 * np.sin(2 * np.pi * 0.5 * t), np.zeros(n)], axis=1)  # ~54 deg/s peak
    shifts = np.zeros(n, dtype=bool)
    shifts[0] = True
    head = GC.head_motion(slow, shifts, FPS, G, start=slow[0], robot=PEPPER)
    lag_err = np.degrees(np.abs(head[10:, 0] - slow[10:, 0]))
    assert lag_err.max() < 8.0 and np.median(lag_err) < 4.0  # pursuit lag ~ speed x pursuit_tau_s
    fast = np.stack([0.6 * np.sin(2 * np.pi * 0.7 * t), np.zeros(n)], axis=1)  # ~150 deg/s: beyond pursuit
    head = GC.head_motion(fast, shifts, FPS, G, start=fast[0], robot=PEPPER)
    assert np.all(np.abs(np.diff(head, axis=0)) <= HEAD_VELOCITY / FPS + 1e-12)
    err = np.degrees(np.abs(head[:, 0] - fast[:, 0]))
    assert np.median(err) < 8.0  # predictive catch-up shifts keep it near
    stale = GC.head_motion(fast, shifts, FPS, g(predict_s=0.0), start=fast[0], robot=PEPPER)
    assert np.median(np.degrees(np.abs(stale[:, 0] - fast[:, 0]))) > np.median(err) + 3.0


def test_draws_make_seeds_agree_and_the_selection_stays_on_the_largest_cloud(cmu_dir):
    """Real boxing, the study's tracked joints: with one filter of 500 particles the per-frame
    argmax depends on the random draw (two seeds agree on ~60 % of frames); 16 averaged draws
    (the default) make it depend on the demonstration (~83 %); the selection keeps to the
    largest 0.5 s-averaged cloud with at most 3 switches/s."""
    from rlfd_study.mocap.load import load_motion

    motion = load_motion(cmu_dir / "13_17.amc", cmu_dir / "13.asf").clip_seconds(0, 10).resample(FPS)
    names = ["head", "lhumerus", "rhumerus", "lwrist", "rwrist", "lhand", "rhand"]
    pos, _ = motion.forward_kinematics()
    pts = pos[:, [motion.skeleton.point_index(j) for j in names]]
    one = [instant_attention(pts, names, FilterSettings(particles=500, draws=1), seed=s) for s in (11, 12)]
    raw = np.mean(one[0].joint == one[1].joint)
    traces = [instant_attention(pts, names, seed=s) for s in (11, 12)]
    drawn = np.mean(traces[0].joint == traces[1].joint)
    assert drawn > raw + 0.15, (raw, drawn)
    sel = [GC.select_attention(tr.sigma, pts, FPS, G).joint for tr in traces]
    assert max(GC.Selection(j, j).switches for j in sel) / 10.0 <= 3.0
    for tr, j in zip(traces, sel):
        alg1 = np.argmax(GC.smooth_log_sigma(tr.sigma, 0.5, FPS), axis=1)
        assert np.mean(j == alg1) > 0.7


def test_gaze_settings_in_the_study_yaml(tmp_path):
    """engagement.gaze reaches the schema: a bad value is an InputError with its line and field."""
    from rlfd_study.errors import InputError
    from rlfd_study.study.config import load_study

    good = tmp_path / "good.yaml"
    good.write_text(
        "name: s\nskills: {boxing: {clip: '13_17'}}\npilot: null\nmain: {skills: [boxing]}\n"
        "engagement:\n  gaze:\n    controller: paper\n    min_fixation_s: 0.5\n"
    )
    g = load_study(good).engagement.gaze
    assert g.controller == "paper" and g.min_fixation_s == 0.5 and g.tie_ratio == GazeConfig().tie_ratio
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: s\nskills: {boxing: {clip: '13_17'}}\nengagement:\n  gaze:\n    tie_ratio: 0.5\n"
        "    controller: literal\n"
    )
    with pytest.raises(InputError) as exc:
        load_study(bad)
    text = str(exc.value)
    assert "engagement.gaze.tie_ratio" in text and "engagement.gaze.controller" in text and ":5" in text, text


def test_the_head_counter_rotates_a_moving_torso():
    """AI: the torso sways (the moving-frame angles swing by 15 deg at 1 Hz) while the joint is
    still: the head follows the sway as it happens (not after a pursuit lag), within limits."""
    n = 90
    t = np.arange(n) / FPS
    still = np.tile([0.2, -0.1], (n, 1))
    moving = still + np.stack([np.radians(15) * np.sin(2 * np.pi * t), np.zeros(n)], axis=1)
    shifts = np.zeros(n, dtype=bool)
    shifts[0] = True
    head = GC.compensated_head_motion(still, moving, shifts, FPS, G, start=moving[0], robot=PEPPER)
    assert np.degrees(np.abs(head[15:] - moving[15:])).max() < 1.0
    lagging = GC.head_motion(moving, shifts, FPS, G, start=moving[0], robot=PEPPER)  # pursuit alone
    assert np.degrees(np.abs(lagging[15:] - moving[15:])).max() > 3.0
    assert np.all(np.abs(np.diff(head, axis=0)) <= HEAD_VELOCITY / FPS + 1e-12)
    fast = still + np.stack([np.radians(40) * np.sin(2 * np.pi * 3 * t), np.zeros(n)], axis=1)  # 750 deg/s
    head = GC.compensated_head_motion(still, fast, shifts, FPS, G, start=fast[0], robot=PEPPER)
    speed = np.abs(np.diff(head[:, 0])) * FPS
    assert speed.max() <= G.counter_rotation_fraction * HEAD_VELOCITY[0] + 1e-9


def test_preset_paper_expands_in_one_place_and_a_contradicting_key_is_an_error(tmp_path):
    """engagement.preset: paper makes every deviation literal; particles stay the user's
    (the paper leaves M open); a key that contradicts the preset is an error with its line."""
    from rlfd_study.errors import InputError
    from rlfd_study.study.config import EngagementConfig, load_study

    eff = EngagementConfig(preset="paper", particles=300).effective()
    assert (eff.draws, eff.particles, eff.gaze.controller) == (1, 300, "paper")
    assert (eff.imitation_torso_reference, eff.imitation_elbow_yaw_hold, eff.n_mode_head) == (
        "world",
        False,
        "still",
    )
    assert EngagementConfig(preset="paper").effective().particles == 2000
    assert eff.effective() == eff and EngagementConfig().effective() == EngagementConfig()
    back = eff.with_preset("natural")
    assert (back.draws, back.gaze.controller, back.imitation_torso_reference) == (16, "natural", "clip")
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: s\nskills: {boxing: {clip: '13_17'}}\nengagement:\n  preset: paper\n"
        "  imitation_elbow_yaw_hold: true\n  gaze:\n    controller: natural\n"
    )
    with pytest.raises(InputError) as err:
        load_study(bad)
    text = str(err.value)
    assert "imitation_elbow_yaw_hold: True" in text and "gaze.controller: 'natural'" in text, text
    assert "bad.yaml:3" in text or "bad.yaml:4" in text, text
