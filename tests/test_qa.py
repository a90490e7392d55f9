"""Behaviour QA: metric functions on built cases, and `rlfd-study qa` on a short real study."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.qa import metrics as M
from rlfd_study.robot.registry import load_robot

PEPPER = load_robot("pepper")
STAND_INIT, VELOCITY, GROUPS = PEPPER.rest_pose, PEPPER.velocity, PEPPER.groups


def test_fixations_and_switches():
    j = [0, 0, 0, 1, 1, 2, 0, 0]
    np.testing.assert_array_equal(M.fixations(j), [3, 2, 1, 2])
    assert M.switches_per_s(j, 8.0) == pytest.approx(3.0)


def test_velocity_and_joint_limits():
    a = np.tile(STAND_INIT, (5, 1))
    a[2:, 0] += VELOCITY[0] / 30  # one frame at HeadYaw's full speed
    a[4, 2] = 2.0857  # LShoulderPitch at the end of its range
    np.testing.assert_array_equal(
        M.at_velocity_limit(PEPPER, a, 30.0, GROUPS["head"], STAND_INIT), [0, 0, 1, 0, 0]
    )
    np.testing.assert_array_equal(M.at_joint_limit(PEPPER, a, GROUPS["larm"]), [0, 0, 0, 0, 1])
    assert not M.at_velocity_limit(PEPPER, a, 30.0, GROUPS["rarm"], STAND_INIT).any()


def test_measured_lag_finds_the_shift():
    t = np.arange(200) / 30
    human = np.stack([np.sin(2 * np.pi * 0.4 * t), np.cos(2 * np.pi * 0.7 * t)], axis=1)
    robot = np.vstack([np.zeros((17, 2)), human[:-17]])
    lag, r = M.measured_lag(human, robot, 60)
    assert lag == 17 and r > 0.99
    lag0, _ = M.measured_lag(human, human, 60)
    assert lag0 == 0


def _smooth_noise(n: int, k: int, seed: int) -> np.ndarray:
    """(n, k) band-limited random signals (a moving average of white noise), no period."""
    x = np.random.default_rng(seed).normal(size=(n + 20, k))
    return np.stack([np.convolve(x[:, j], np.ones(9) / 9, "valid")[:n] for j in range(k)], axis=1)


@pytest.mark.parametrize("delay", [1, 2, 15, 30, 31, 60])
def test_measured_lag_is_exact_for_a_signal_delayed_by_whole_frames(delay):
    """The robot holds its rest value until the buffer fills, then plays the instructor's
    frames ``delay`` late, as delay_and_limit does: the lag is exactly the delay (an
    off-by-one in the window would read delay +- 1), the correlation 1."""
    human = _smooth_noise(600, 6, seed=delay)
    robot = np.vstack([np.full((delay, 6), 0.3), human[:-delay]])
    lag, r = M.measured_lag(human, robot, 120)
    assert lag == float(delay) and r == pytest.approx(1.0, abs=1e-12)


def test_measured_lag_resolves_part_of_a_frame_and_the_trail_of_a_velocity_limit():
    """Half a frame more (linear interpolation between frames) reads within 0.1 of 30.5; the
    same delayed signal through a velocity limit it often reaches trails it: more than 30."""
    from rlfd_study.robot.joints import rate_limit

    human = _smooth_noise(600, 4, seed=3)
    late = 0.5 * (human[:-31] + human[1:-30])  # human at t - 30.5
    robot = np.vstack([np.zeros((31, 4)), late])
    assert abs(M.measured_lag(human, robot, 90)[0] - 30.5) <= 0.1
    delayed = np.vstack([np.zeros((30, 4)), human[:-30]])
    steps = np.abs(np.diff(human, axis=0))
    limited = rate_limit(delayed, np.quantile(steps, 0.5, axis=0) * 30.0, 30.0)
    assert M.measured_lag(human, limited, 90)[0] >= 30.5


def test_gaze_miss_is_zero_when_aimed_and_grows_when_not():
    from rlfd_study.engagement.gaze import gaze_angles

    pose = PEPPER.base_pose(2.0)
    points = np.array([[0.2, 0.3, 1.2], [0.0, -0.4, 1.6], [0.3, 0.0, 0.9]])
    angles = np.tile(STAND_INIT, (3, 1))
    angles[:, :2] = gaze_angles(PEPPER, points, None, pose.pos, pose.yaw)
    assert M.gaze_miss_deg(PEPPER, angles, points, 2.0).max() < 0.5
    angles[:, 0] += np.radians(10)  # turned 10 degrees away
    np.testing.assert_allclose(M.gaze_miss_deg(PEPPER, angles, points, 2.0), 10, atol=3)


def test_head_speed():
    h = np.array([[0.0, 0.0], [0.03, 0.04]])
    np.testing.assert_allclose(M.head_speed_dps(h, 30.0), [0.0, np.degrees(0.05) * 30])


def test_register_adds_a_column():
    def seam(run):
        return {"seam_jump_m": 0.0}

    try:
        M.register(seam)
        assert M.METRICS[-1] is seam
        M.register(seam)
        assert M.METRICS.count(seam) == 1
    finally:
        M.METRICS.remove(seam)


def _study(tmp_path, cmu_dir):
    study = tmp_path / "study.yaml"
    study.write_text(
        f"name: qa-test\nseed: 4\nmocap: {{dir: '{cmu_dir}'}}\noutput: {{dir: out}}\n"
        "skills: {boxing: {file: 13_17.amc, asf: 13.asf, start_s: 1, end_s: 5, "
        "tracked: [lwrist, rwrist, lhand, rhand, head]}}\n"
        "pilot: null\nmain: {skills: [boxing], modes: [A, AI], delay: 0.5}\n"
    )
    return study


#: the manifest columns of a robot video of the CMU clip 13_17
_CLIP = dict(role="robot", clip="13_17.amc", stand_in="")


def test_qa_command_writes_beside_stimuli_csv(tmp_path, cmu_dir, manifest_row):
    pytest.importorskip("rlfd_study.study.skills")
    from rlfd_study.study.manifest import write_manifest

    study = _study(tmp_path, cmu_dir)
    out = tmp_path / "out"
    (out / "videos").mkdir(parents=True)
    video = dict(sha256="0" * 64, bytes=0, width=640, height=360, duration_s=4.0, inputs_sha256="")
    rows = [
        manifest_row(
            sid, file=f"videos/{sid}.mp4", frames=120, skill="boxing", mode=mode, seed=4, **video, **_CLIP
        )
        for sid, mode in (("aaaaaaaaaaaa", "A"), ("bbbbbbbbbbbb", "AI"))
    ]
    write_manifest(out / "stimuli.csv", rows)
    res = CliRunner().invoke(app, ["qa", str(study)])
    assert res.exit_code == 0, res.output
    assert not list((out / "videos").iterdir())  # nothing into videos/
    table = list(csv.DictReader(open(out / "qa.csv")))
    assert [r["stimulus_id"] for r in table] == ["aaaaaaaaaaaa", "bbbbbbbbbbbb"]
    a, ai = table
    assert a["imitation_lag_frames"] == "" and 0 < float(a["attention_switches_per_s"]) <= 3
    assert float(a["fixation_median_s"]) >= 0.3
    assert float(a["gaze_miss_median_deg"]) < 10 and ai["gaze_miss_p90_deg"] != ""
    assert abs(float(ai["imitation_lag_frames"]) - 15) <= 2  # measured, the configured delay is 15
    assert float(ai["imitation_fidelity_r"]) > 0.5
    shares = sum(float(a[f"share_{j}"]) for j in ("lwrist", "rwrist", "lhand", "rhand", "head"))
    assert shares == pytest.approx(1.0, abs=1e-3)  # qa.csv keeps 4 significant digits
    md = (out / "qa.md").read_text()
    assert "aaaaaaaaaaaa" in md and "(qa/aaaaaaaaaaaa.png)" in md
    assert (out / "qa" / "aaaaaaaaaaaa.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # one stimulus only, and an id that is not there
    res = CliRunner().invoke(app, ["qa", str(study), "--stimulus", "bbbbbbbbbbbb", "--no-timelines"])
    assert res.exit_code == 0, res.output
    assert [r["stimulus_id"] for r in csv.DictReader(open(out / "qa.csv"))] == ["bbbbbbbbbbbb"]
    res = CliRunner().invoke(app, ["qa", str(study), "--stimulus", "cccccccccccc"])
    assert res.exit_code == 2 and "cccccccccccc" in res.output and "Traceback" not in res.output


def test_qa_without_a_rendered_study_is_exit_2(tmp_path, cmu_dir):
    res = CliRunner().invoke(app, ["qa", str(_study(tmp_path, cmu_dir))])
    assert res.exit_code == 2 and "stimuli.csv" in res.output and "Traceback" not in res.output


def test_qa_md_flags_what_is_off_target():
    from rlfd_study.qa.report import _flags

    nan = float("nan")
    good = {
        "attention_switches_per_s": 1.0,
        "fixation_median_s": 0.6,
        "head_at_velocity_limit": 0.0,
        "head_at_joint_limit": 0.0,
        "imitation_lag_frames": 31.0,
        "imitation_delay_frames": 30.0,
        "imitation_fidelity_r": 0.9,
    }
    assert _flags(good) == []
    assert _flags({k: nan for k in good}) == []  # figures that do not apply flag nothing
    bad = good | {"attention_switches_per_s": 12.0, "head_at_joint_limit": 0.5, "imitation_lag_frames": 45.0}
    text = "; ".join(_flags(bad))
    assert (
        "switches > 3/s" in text
        and "end of its range in 50%" in text
        and "lag 45 frames vs configured 30" in text
    )


def test_qa_md_is_narrow_tables_of_rounded_figures_with_percentages():
    from rlfd_study.qa.report import markdown, significant

    assert [significant(v) for v in (0.0001681, 16.47, 129.04, 0.9927, 1.0, 1234.5, -0.5)] == [
        "0.000168",
        "16.5",
        "129",
        "0.993",
        "1",
        "1230",
        "-0.5",
    ]
    nan = float("nan")
    ident = {"phase": "main", "skill": "wave", "delay_s": "0.5", "frames": "60"}
    rows = [
        ident
        | {
            "stimulus_id": "aaa",
            "mode": "I",
            "head_at_velocity_limit": 0.008333,
            "imitation_lag_frames": 16.0,
        }
        | {"attention_switches_per_s": nan, "actors_span": 0.6571},
        ident
        | {"stimulus_id": "bbb", "mode": "A", "head_at_velocity_limit": 0.0, "imitation_lag_frames": nan}
        | {"attention_switches_per_s": 0.5, "actors_span": 0.6571},
    ]
    header = [
        *ident,
        "stimulus_id",
        "mode",
        *(k for k in rows[0] if k not in ident and k not in ("stimulus_id", "mode")),
    ]
    md = markdown(header, rows, {}, "s")
    assert "0.008333" not in md and "| 0.83 % |" in md and "| 66 % |" in md and "issue" not in md
    sections = md.split("## ")
    gaze = next(s for s in sections if s.startswith("Gaze"))
    imitation = next(s for s in sections if s.startswith("Imitation"))
    assert "| bbb |" in gaze and "| aaa |" not in gaze  # a stimulus a table does not apply to is left out
    assert "| aaa |" in imitation and "| bbb |" not in imitation
    assert "| switches (1/s) |" in gaze and "<= 2 %" in md
    assert max(line.count("|") for line in md.splitlines()) <= 12  # no table wider than 10 columns


def test_arms_through_the_robots_own_body_are_counted():
    from rlfd_study.qa.body_contact import arm_in_body
    from rlfd_study.robot.registry import load_robot

    pepper = load_robot("pepper")
    rest = pepper.rest_pose.copy()
    folded = rest.copy()  # forearms bent across the chest: through the tablet
    for side, sign in (("L", -1.0), ("R", 1.0)):
        pitch, roll, yaw, elbow = pepper.arms[side]
        folded[[pitch, roll, yaw, elbow]] = (0.3, 0.0, 0.0, sign * 1.56)
    forward = rest.copy()  # both arms straight ahead, a little apart: clear of the body
    for side, sign in (("L", 1.0), ("R", -1.0)):
        pitch, roll, yaw, elbow = pepper.arms[side]
        forward[[pitch, roll, yaw, elbow]] = (0.0, sign * 0.3, 0.0, 0.0)
    assert arm_in_body(pepper, np.stack([rest, folded, forward, folded])).tolist() == [
        False,
        True,
        False,
        True,
    ]
