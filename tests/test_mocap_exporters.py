"""BVH files from every common exporter read right without flags.

Each file of the corpus (tests/mocap_corpus.py: one human written under an exporter's
names, channel orders, unit, up axis, rest-pose convention and line endings) goes through
``rlfd-study mocap positions --fps source`` with no flags; its columns must equal an
independent forward kinematics of the written text (pairwise distances, so the reader's
axis change and heading do not matter) times the file's unit, stand 1.2-2.1 m tall and
upright along z on frame 1, and keep every real frame.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mocap_corpus import NAMINGS, OVERSIZED, TRAITS, UNIT_M, Trait, build, pairwise, reference_positions
from typer.testing import CliRunner

from rlfd_study.errors import InputError
from rlfd_study.mocap.cli import app
from rlfd_study.mocap.load import load_motion

runner = CliRunner()
BY_NAME = {t.name: t for t in TRAITS}


def _write(tmp_path: Path, trait: Trait, seed: int = 0) -> tuple[Path, str]:
    text, _ = build(trait, seed)
    f = tmp_path / f"{trait.name}.bvh"
    f.write_bytes(text.encode())
    return f, text


def _csv(tmp_path: Path, f: Path, *extra: str) -> pd.DataFrame:
    out = tmp_path / (f.stem + ("_c" if extra else "") + ".csv")
    res = runner.invoke(app, ["positions", str(f), "--fps", "source", "--out", str(out), *extra])
    assert res.exit_code == 0, res.output
    return pd.read_csv(out)


def _points(df: pd.DataFrame, names: list[str]) -> np.ndarray:
    return np.stack([df[[f"{n}_{a}" for a in "xyz"]].to_numpy(float) for n in names], axis=1)


def _info(f: Path, *extra: str) -> dict:
    res = runner.invoke(app, ["info", str(f), "--json", *extra])
    assert res.exit_code == 0, res.output
    return json.loads(res.output)


@pytest.mark.parametrize("trait", TRAITS, ids=[t.name for t in TRAITS])
def test_exporter_file_matches_independent_fk_without_flags(tmp_path, trait):
    f, text = _write(tmp_path, trait)
    names, ref = reference_positions(text)
    df = _csv(tmp_path, f)
    kept = ref[1:] if trait.tpose_first else ref
    # every real frame, and only those
    assert len(df) == len(kept) == trait.frames - int(trait.tpose_first)
    # the file's own names, in file order, with the reader's points at the FK's places
    cols = [c[:-2] for c in df.columns[2::3]]
    assert cols == names
    got = _points(df, names)
    np.testing.assert_allclose(pairwise(got), pairwise(kept) * UNIT_M[trait.unit], atol=2e-5)
    # first frame: an adult, upright along z (head top above the pelvis above the feet)
    info = _info(f)
    reading = info["reading"]
    assert reading["unit"] == trait.unit and reading["up"] == trait.up, reading
    assert info["naming"] == trait.expect_label
    assert reading["first_frame"].startswith("dropped" if trait.tpose_first else "kept"), reading[
        "first_frame"
    ]
    assert 1.2 <= reading["height_m"] <= 2.1
    can = _csv(tmp_path, f, "--canonical")
    head, pelvis = _points(can, ["head"])[0, 0], _points(can, ["root"])[0, 0]
    feet = _points(can, ["ltoes", "rtoes", "ltibia", "rtibia"])[0]
    assert head[2] - pelvis[2] > 0.5 and pelvis[2] - feet[:, 2].max() > 0.5
    z = got[0, :, 2]
    assert 1.2 <= z.max() - z.min() <= 2.1
    # facing +x: the left hip at +y, the right at -y
    hips = _points(can, ["lhipjoint", "rhipjoint"])[0]
    assert hips[0, 1] - hips[1, 1] > 0.1 and abs(hips[0, 0] - hips[1, 0]) < 0.05
    if trait.expect_unmapped:
        assert set(reading["unmapped"]) == trait.expect_unmapped


def _file_name(trait: Trait, role: str, side: str = "l") -> str:
    from mocap_corpus import _side_names

    return trait.prefix + _side_names(NAMINGS[trait.naming][role], side)


@pytest.mark.parametrize("trait", TRAITS, ids=[t.name for t in TRAITS])
def test_canonical_joints_land_on_the_exporters_joints(tmp_path, trait):
    """The joints a study YAML names (CMU bones, by their end points) are the file's
    elbow, wrist, knee, ankle, shoulder, pelvis and head top, whatever the naming."""
    f, _ = _write(tmp_path, trait)
    df, can = _csv(tmp_path, f), _csv(tmp_path, f, "--canonical")
    expect = {  # CMU point (bone end) -> the file joint at that place
        "lhumerus": "s_radius",
        "rhumerus": "s_radius",
        "lradius": "s_wrist",
        "lwrist": "s_wrist",
        "lclavicle": "s_humerus",
        "lfemur": "s_tibia",
        "ltibia": "s_foot",
        "rtibia": "s_foot",
        "lhipjoint": "s_femur",
        "root": "pelvis",
        "thorax": "neck1",
    }
    for cmu, role in expect.items():
        side = cmu[0] if cmu[0] in "lr" and cmu != "root" else "l"
        name = _file_name(trait, role, side)
        np.testing.assert_allclose(
            _points(can, [cmu]), _points(df, [name]), atol=1e-6, err_msg=f"{cmu} vs {name}"
        )
    np.testing.assert_allclose(
        _points(can, ["head"]), _points(df, [_file_name(trait, "head") + "_end"]), atol=1e-6
    )
    m = load_motion(f)
    for bone in ("lhumerus", "lradius", "lwrist", "rhumerus", "rradius", "rwrist", "thorax", "head", "root"):
        assert bone in m.skeleton.bone_nodes, bone


def test_file_view_is_never_shadowed_by_cmu_names_on_126_10(cmu_dir, tmp_path):
    """126_10.bvh has joints called lowerback, lowerneck, lhand and rhand, which are CMU
    bone names of *other* points; the file view keeps the file's joints."""
    f = cmu_dir / "126_10.bvh"
    names, ref = reference_positions(f.read_text())
    df = _csv(tmp_path, f)
    cols = [c[:-2] for c in df.columns[2::3]]
    assert cols == names
    got = _points(df, names)
    scale = UNIT_M["cmu"]
    np.testing.assert_allclose(pairwise(got[:240]), pairwise(ref[:240]) * scale, atol=2e-5)
    i = {n: k for k, n in enumerate(names)}
    d = np.linalg.norm(got[:, i["lhand"]] - got[:, i["LFingers"]], axis=-1)
    assert d.min() > 0.02  # the lhand column is the file's lhand, not the end of CMU's lhand bone
    np.testing.assert_allclose(
        got[:, i["lowerback"]], got[:, i["Hips"]], atol=1e-6
    )  # zero OFFSET in the file
    assert set(_info(f)["name_collisions"]) == {"lowerback", "lowerneck", "lhand", "rhand"}


def test_tpose_drop_is_reported_and_overridable(tmp_path):
    trait = BY_NAME["cgspeed_motionbuilder_tpose"]
    f, text = _write(tmp_path, trait)
    reading = _info(f)["reading"]
    assert reading["first_frame"].startswith("dropped: a rest pose")
    kept = _info(f, "--first-frame", "keep")
    assert kept["frames"] == trait.frames and kept["reading"]["first_frame"] == "kept (asked for)"
    res = runner.invoke(app, ["info", str(f)])
    assert res.exit_code == 0 and "first frame: dropped" in res.output


def test_lafan1_style_first_frame_is_kept_and_rest_is_the_first_frame(tmp_path):
    f, _ = _write(tmp_path, BY_NAME["lafan1"])
    reading = _info(f)["reading"]
    assert reading["first_frame"].startswith("kept") and reading["rest"] == "first frame"
    m = load_motion(f)
    q = m.rotations[0]
    np.testing.assert_allclose(np.abs(q[:, 3]), 1.0, atol=1e-9)  # frame 1 is the rest pose


def test_up_override_and_unit_error_name_the_cli_flags(tmp_path):
    f, _ = _write(tmp_path, BY_NAME["blender_z_up"])
    forced = _info(f, "--up", "y")
    assert forced["reading"]["up"] == "y" and "--up y given" in forced["reading"]["axes_reason"]
    res = runner.invoke(app, ["info", str(f), "--up", "x"])
    assert res.exit_code == 2 and "--up" in res.output
    tiny = Path(__file__).parent / "fixtures" / "mocap" / "tiny.bvh"
    res = runner.invoke(app, ["info", str(tiny)])
    assert res.exit_code == 2 and "--scale" in res.output and "scale=" not in res.output
    ok = runner.invoke(app, ["info", str(tiny), "--scale", "decimetre", "--json"])
    assert ok.exit_code == 0 and json.loads(ok.output)["reading"]["unit"] == "dm"


def _head_to_ankle_m(trait: Trait, df: pd.DataFrame) -> float:
    """The stature the output positions give (frame 1): head top to the left ankle along the
    file's bones, through every joint between them."""
    _, data = build(trait)
    head = data.names.index(_file_name(trait, "head") + "_end")
    ankle = data.names.index(_file_name(trait, "s_foot"))

    def up(j: int) -> list[int]:
        return [j] + (up(data.parents[j]) if data.parents[j] >= 0 else [])

    a, b = up(head), up(ankle)
    top = next(j for j in a if j in b)
    path = a[: a.index(top) + 1] + b[: b.index(top)][::-1]
    p = _points(df, [data.names[j] for j in path])[0]
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


@pytest.mark.parametrize("trait, tall_m", list(zip(OVERSIZED, [3.9, 2.47])), ids=[t.name for t in OVERSIZED])
def test_a_figure_of_no_standard_size_is_read_in_the_nearest_unit_and_scaled_to_the_stated_stature(
    tmp_path, trait, tall_m
):
    """A Mixamo character 3.9 m tall in cm and a cgspeed Daz-friendly file 2.47 m tall in cm:
    no unit makes them an adult, cm comes nearest, the figure is scaled to 1.70 m and every
    command that reads it says so; --scale still overrides."""
    from rlfd_study.mocap.bvh import STATURE_M

    f, text = _write(tmp_path, trait)
    info = _info(f)
    reading, fit = info["reading"], info["reading"]["rescaled"]
    assert info["naming"] == trait.expect_label and reading["unit"] == fit["unit"] == "cm"
    # merged joints (a neck of one joint) shorten the path along the bones by under 0.1 %
    assert fit["measured"] == pytest.approx(100 * tall_m, rel=1e-3)
    assert fit["measured_m"] == pytest.approx(tall_m, rel=1e-3)
    assert STATURE_M == fit["stature_m"] == 1.70
    assert fit["scale"] == pytest.approx(1.70 / fit["measured_m"], rel=1e-12)
    assert reading["scale_m"] == pytest.approx(0.01 * fit["scale"], rel=1e-12)
    assert fit["measure"] == "head-to-ankle length along the bones"
    assert (
        reading["unit_reason"]
        == fit["reason"]
        == (
            f"RESCALED: head-to-ankle length along the bones {fit['measured']:.4g} file units is an adult's "
            f"1.2-2.1 m in no unit of m, dm, cm, mm, in, cmu; cm comes nearest ({tall_m:.2f} m), so the figure "
            f"is scaled by {fit['scale']:.4g} to 1.70 m (--scale, or a skill's `scale:`, overrides)"
        )
    )
    assert 1.2 <= reading["height_m"] <= 2.1
    text_out = runner.invoke(app, ["info", str(f)])
    assert f"unit: cm ({reading['scale_m']:.6g} m per file unit): RESCALED: " in text_out.output
    # positions: the independent FK times the scale, a note on stderr, the stature 1.70 m
    out = tmp_path / "p.csv"
    res = runner.invoke(app, ["positions", str(f), "--fps", "source", "--out", str(out)])
    assert res.exit_code == 0 and f"note: {f}: {fit['reason']}\n" in res.output, res.output
    df = pd.read_csv(out)
    assert _head_to_ankle_m(trait, df) == pytest.approx(1.70, abs=1e-5)
    names, ref = reference_positions(text)
    got = _points(df, names)
    np.testing.assert_allclose(pairwise(got), pairwise(ref) * reading["scale_m"], atol=2e-5)
    # --scale overrides: the file's own 3.9 m in cm, nothing rescaled, no note
    forced = _info(f, "--scale", "cm")["reading"]
    assert forced["unit"] == "cm" and forced["scale_m"] == 0.01 and "rescaled" not in forced
    assert forced["height_m"] > 2.1
    res = runner.invoke(app, ["positions", str(f), "--scale", "cm", "--out", str(out)])
    assert res.exit_code == 0 and "RESCALED" not in res.output


@pytest.mark.parametrize("name", ["mixamo7_inch_mixed_newlines", "biped_truebones_z_up_mm", "lafan1"])
def test_broken_exporter_files_exit_2_with_file_and_line(tmp_path, name):
    text, _ = build(BY_NAME[name])
    lines = text.splitlines(keepends=True)
    cut = tmp_path / "cut.bvh"
    cut.write_bytes("".join(lines[:-2]).encode())  # truncated: the last two frames lost
    res = runner.invoke(app, ["positions", str(cut), "--out", str(tmp_path / "x.csv")])
    assert res.exit_code == 2 and f"cut.bvh:{len(lines) - 2}" in res.output and "truncated" in res.output
    motion_at = next(i for i, ln in enumerate(lines) if ln.strip() == "MOTION")
    bad = list(lines)
    bad[motion_at + 4] = bad[motion_at + 4].replace(bad[motion_at + 4].split()[3], "1.2.3", 1)
    garbled = tmp_path / "garbled.bvh"
    garbled.write_bytes("".join(bad).encode())
    res = runner.invoke(app, ["info", str(garbled)])
    assert res.exit_code == 2 and f"garbled.bvh:{motion_at + 5}" in res.output and "'1.2.3'" in res.output
    assert not (tmp_path / "x.csv").exists()


def _namespaced(trait: Trait) -> Trait:
    """Mixamo's joints carry its namespace prefix."""
    return replace(trait, prefix="mixamorig:" if trait.naming == "mixamo" else "")


#: any exporter: every naming, unit, up axis and channel order, with or without per-joint
#: position channels and bone-axis offsets, any line ending; 5 frames
_ANY_TRAIT = st.builds(
    Trait,
    st.just("h"),
    st.sampled_from(sorted(NAMINGS)),
    unit=st.sampled_from(sorted(UNIT_M)),
    up=st.sampled_from(["y", "z"]),
    order=st.sampled_from(["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]),
    six_channels=st.booleans(),
    bone_axis_offsets=st.booleans(),
    newline=st.sampled_from(["\n", "\r\n", "mixed"]),
    frames=st.just(5),
).map(_namespaced)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(trait=_ANY_TRAIT, seed=st.integers(0, 2**16))
def test_any_combination_of_traits_reads_right(trait, seed):
    unit, up = trait.unit, trait.up
    text, _ = build(trait, seed)
    from rlfd_study.mocap.bvh import bvh_to_motion, parse_bvh

    m = bvh_to_motion(parse_bvh(text, "h.bvh"), "h.bvh")
    names, ref = reference_positions(text)
    _, got = m.positions(names, view="file")
    assert m.n_frames == 5 and m.notes.unit == unit and m.notes.up == up
    np.testing.assert_allclose(pairwise(got), pairwise(ref) * UNIT_M[unit], atol=1e-9)
    _, p = m.positions(["head", "root", "ltibia", "rtibia"])
    assert p[0, 0, 2] > p[0, 1, 2] + 0.4 > p[0, 2:, 2].max() + 0.4
    assert 1.2 <= np.ptp(got[0, :, 2]) <= 2.1


def test_unmapped_joints_are_named_when_the_study_needs_them(tmp_path):
    """A skeleton without arms has no counterpart for Pepper's arms: one clear InputError."""
    from rlfd_study.engagement import imitation as imit
    from rlfd_study.robot.registry import load_robot

    text, _ = build(BY_NAME["mixamo"])
    keep = [ln for ln in text.splitlines()]
    f = tmp_path / "armless.bvh"
    # the same figure with its arms renamed out of every scheme
    f.write_text(
        "\n".join(ln.replace("LeftArm", "LeftWing").replace("RightArm", "RightWing") for ln in keep) + "\n"
    )
    m = load_motion(f)
    assert "lhumerus" in m.notes.unmapped and "rhumerus" in m.notes.unmapped
    with pytest.raises(InputError) as info:
        imit.check_skeleton(imit.load_correspondence(load_robot("pepper")), m)
    assert "lhumerus" in str(info.value) and "rhumerus" in str(info.value)


def test_mixamo_named_copy_of_the_demo_drives_pepper_exactly_like_the_original(repo, tmp_path):
    """Imitation and attention resolve through the canonical names: the bundled demo and the
    same motion under Mixamo names (cm, mixamorig: prefix) give Pepper the same angles."""
    from mocap_corpus import mixamo_from

    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.bvh import parse_bvh

    demo = repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"
    f = tmp_path / "wave_mixamo.bvh"
    f.write_text(mixamo_from(parse_bvh(demo.read_text(), str(demo))))
    a = load_motion(demo).clip_seconds(0, 3)
    b = load_motion(f).clip_seconds(0, 3)
    assert b.notes.naming == "mixamo" and b.notes.unit == "cm"
    tracked = ["head", "lhand", "rhand", "lwrist", "rwrist"]
    np.testing.assert_allclose(b.positions(tracked)[1], a.positions(tracked)[1], atol=1e-6)
    ta = robot_trajectory(a, "AI", TrajectorySettings(tracked=tracked, delay_s=0.5, seed=3))
    tb = robot_trajectory(b, "AI", TrajectorySettings(tracked=tracked, delay_s=0.5, seed=3))
    np.testing.assert_allclose(tb.angles, ta.angles, atol=1e-6)
    assert np.ptp(ta.angles, axis=0).max() > 0.5  # the arms really move


STUDY = """name: mocap-check
seed: 1
mocap:
  catalog: {catalog}
  dir: .
skills:
  wave:
    file: {file}
    stand_in: generated test motion
    tracked: [head, lhand, rhand]
{extra}render:
  width: 320
  height: 180
  fps: 30
  seconds: 1.0
pilot: null
main:
  modes: [N, AI]
  skills: [wave]
  delay: 0.5
  participants: 2
output:
  dir: out
  stimuli_base_url: https://example.org/x/
"""


def test_study_skill_up_and_scale_reach_the_reader(repo, tmp_path, monkeypatch):
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)  # it would replace the study's mocap.dir
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import skill_motion

    trait = Trait("z", "blender", unit="m", up="z", frames=40)
    f, _ = _write(tmp_path, trait)
    yaml = tmp_path / "study.yaml"
    catalog = repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml"
    yaml.write_text(STUDY.format(catalog=catalog, file=f.name, extra=""))
    m = skill_motion(load_study(yaml), "wave")
    assert m.notes.up == "z" and m.notes.unit == "m" and m.notes.naming == "blender"
    yaml.write_text(STUDY.format(catalog=catalog, file=f.name, extra="    up: y\n    scale: cm\n"))
    m = skill_motion(load_study(yaml), "wave")
    assert m.notes.up == "y" and m.notes.unit == "cm" and m.notes.scale_m == 0.01


def test_a_study_skill_of_no_standard_size_is_rescaled_with_a_note_unless_it_gives_scale(
    repo, tmp_path, monkeypatch
):
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    from rlfd_study.cli import app as main_app

    trait = replace(OVERSIZED[0], frames=40)
    f, _ = _write(tmp_path, trait)
    yaml = tmp_path / "study.yaml"
    catalog = repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml"
    yaml.write_text(STUDY.format(catalog=catalog, file=f.name, extra=""))
    res = runner.invoke(main_app, ["validate", str(yaml)])
    assert res.exit_code == 0, res.output
    reason = load_motion(f).notes.rescaled.reason
    assert f"    wave: 1.0 s (clip 1.3 s; cut from 1.3 s); {reason}\n" in res.output, res.output
    yaml.write_text(STUDY.format(catalog=catalog, file=f.name, extra="    scale: cm\n"))
    res = runner.invoke(main_app, ["validate", str(yaml)])
    assert res.exit_code == 0 and "RESCALED" not in res.output, res.output


def test_render_and_qa_print_the_rescale_note_of_a_study_clip(repo, tmp_path, monkeypatch):
    """`render` and `qa` say so when a clip's figure was scaled to a stature, in the words
    `trace` and `positions` use (Motion.rescale_note), once."""
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    from rlfd_study.cli import app as main_app

    f, _ = _write(tmp_path, replace(OVERSIZED[0], frames=40))
    yaml = tmp_path / "study.yaml"
    catalog = repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml"
    yaml.write_text(STUDY.format(catalog=catalog, file=f.name, extra=""))
    note = load_motion(f).rescale_note
    assert note == f"note: {f}: {load_motion(f).notes.rescaled.reason}"
    res = runner.invoke(
        main_app, ["render", str(yaml), "--only", "main:wave:N:*", "--no-progress", "--jobs", "1"]
    )
    assert res.exit_code == 0 and res.output.count(note + "\n") == 1, res.output
    res = runner.invoke(main_app, ["qa", str(yaml), "--no-timelines"])
    assert res.exit_code == 0 and res.output.count(note + "\n") == 1, res.output
    yaml.write_text(STUDY.format(catalog=catalog, file=f.name, extra="    scale: cm\n"))
    res = runner.invoke(
        main_app, ["render", str(yaml), "--only", "main:wave:N:*", "--no-progress", "--jobs", "1"]
    )
    assert res.exit_code == 0 and "RESCALED" not in res.output, res.output


def test_lafan1_style_copy_of_the_demo_drives_pepper_like_the_original(repo, tmp_path):
    """OFFSETs along each bone's own axis (LaFAN1): the rest frames are rebased to frame 1,
    which for the demo is its rest pose, so Pepper gets the original's angles."""
    from mocap_corpus import lafan_from

    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.bvh import parse_bvh

    demo = repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"
    f = tmp_path / "wave_lafan.bvh"
    f.write_text(lafan_from(parse_bvh(demo.read_text(), str(demo))))
    a = load_motion(demo).clip_seconds(0, 3)
    b = load_motion(f).clip_seconds(0, 3)
    assert b.notes.naming == "humanik" and b.notes.unit == "cm" and b.notes.rest == "first frame"
    tracked = ["head", "lhand", "rhand", "lwrist", "rwrist", "lhumerus", "ltibia"]
    np.testing.assert_allclose(b.positions(tracked)[1], a.positions(tracked)[1], atol=1e-6)
    # every joint frame turns as in the original (to the file's 6 digits)
    from scipy.spatial.transform import Rotation

    qa, qb = a.forward_kinematics()[1], b.forward_kinematics()[1]
    diff = (Rotation.from_quat(qa.reshape(-1, 4)).inv() * Rotation.from_quat(qb.reshape(-1, 4))).magnitude()
    assert np.degrees(diff).max() < 1e-4
    from rlfd_study.robot.registry import load_robot

    ta = robot_trajectory(a, "AI", TrajectorySettings(tracked=tracked[:5], delay_s=0.5, seed=3))
    tb = robot_trajectory(b, "AI", TrajectorySettings(tracked=tracked[:5], delay_s=0.5, seed=3))
    # ElbowYaw is ill-defined with the elbow straight (a 1e-6 deg input change moves it by
    # radians there), so it is left out; every other Pepper joint gets the original's angles
    keep = [k for k, n in enumerate(load_robot("pepper").joint_names) if not n.endswith("ElbowYaw")]
    np.testing.assert_allclose(tb.angles[:, keep], ta.angles[:, keep], atol=1e-4)


def test_instructor_draws_no_floor_pole_and_skins_unnamed_finger_joints(tmp_path):
    """Bandai-Namco's floor node joint_Root is above the pelvis: no geometry hangs from it;
    joints no scheme names (Mixamo's extra finger joints) take their parent bone's look."""
    import mujoco
    from mocap_corpus import mixamo_from

    from rlfd_study.mocap.bvh import parse_bvh
    from rlfd_study.render.instructor import instructor_xml

    f, _ = _write(tmp_path, BY_NAME["bandai_namco"])
    m = load_motion(f)
    assert m.skeleton.names[m.skeleton.bone_nodes["root"]] == "Hips" and m.skeleton.names[0] == "joint_Root"
    model = mujoco.MjModel.from_xml_string(instructor_xml(m.skeleton).standalone())
    floor_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "instructor/joint_Root")
    assert floor_body > 0 and not np.any(model.geom_bodyid == floor_body)
    demo = Path(__file__).resolve().parents[1] / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"
    g = tmp_path / "mixamo.bvh"
    g.write_text(mixamo_from(parse_bvh(demo.read_text(), str(demo))))
    xml = instructor_xml(load_motion(g).skeleton).body
    block = xml[xml.index('name="instructor/mixamorig:LeftHandMiddle1"') :]
    own = block[: block.index("<body", 1)]  # its own geoms, before its child body
    assert 'material="instructor/skin"' in own and "shirt" not in own


def test_render_one_on_a_study_whose_skill_is_a_mixamo_clip(repo, tmp_path):
    """`rlfd-study render-one` on a study whose skill points at a Mixamo-named BVH (the demo
    motion under `mixamorig7:` names, cm): exit 0, a playable MP4 of the asked length."""
    import os
    import subprocess
    import sys

    import av
    from mocap_corpus import mixamo_from

    from rlfd_study.mocap.bvh import parse_bvh

    demo = repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"
    (tmp_path / "wave_mixamo.bvh").write_text(
        mixamo_from(parse_bvh(demo.read_text(), str(demo)), "mixamorig7:")
    )
    yaml = tmp_path / "study.yaml"
    yaml.write_text(
        STUDY.format(
            catalog=repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml", file="wave_mixamo.bvh", extra=""
        )
    )
    out = tmp_path / "ai.mp4"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "rlfd_study.cli",
            "render-one",
            str(yaml),
            "--skill",
            "wave",
            "--mode",
            "AI",
            "--seconds",
            "0.5",
            "--size",
            "96x54",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env={k: v for k, v in os.environ.items() if k != "RLFD_MOCAP_DIR"},
    )  # keep mocap.dir
    assert res.returncode == 0, res.stdout + res.stderr
    with av.open(str(out)) as c:
        assert sum(1 for _ in c.decode(video=0)) == 15


@pytest.mark.parametrize("stretch,moving", [(0.01, True), (1e-7, False)])
def test_position_channels_that_move_are_kept_and_writer_noise_is_folded(tmp_path, stretch, moving):
    """6 channels on every joint: joints that really slide (1 % of their offset per frame)
    keep per-frame translations and match the independent FK; a writer's float noise
    (1e-7 relative per frame, visible in the 6 printed digits) is folded into the rest offsets."""
    trait = Trait("six", "humanik", unit="cm", order="ZYX", six_channels=True, stretch=stretch)
    f, text = _write(tmp_path, trait)
    names, ref = reference_positions(text)
    m = load_motion(f)
    assert (m.translations is not None) == moving
    _, got = m.positions(names, view="file")
    np.testing.assert_allclose(pairwise(got), pairwise(ref) * 0.01, atol=1e-8 if moving else 1e-6)


def test_a_reference_node_with_the_path_on_hips_becomes_a_pelvis_root(tmp_path):
    """MotionBuilder/Bandai layout: a static floor node, Hips with position channels
    carrying the path. The pelvis becomes the root (the floor node is dropped, said in
    info), every other joint where the independent FK puts it, and the instructor (which
    has rotational joints only) can play it."""
    from rlfd_study.render.instructor import instructor_qpos

    trait = Trait("ref", "bandai-namco", unit="cm", order="YXZ", floor_root="joint_Root", pelvis_path=True)
    f, text = _write(tmp_path, trait)
    names, ref = reference_positions(text)
    m = load_motion(f)
    assert m.translations is None and m.skeleton.names[0] == "Hips"
    assert "joint_Root (above the pelvis) dropped" in m.notes.rest_reason
    kept = [n for n in names if n != "joint_Root"]
    _, got = m.positions(kept, view="file")
    sub = ref[:, [names.index(n) for n in kept]]
    np.testing.assert_allclose(pairwise(got), pairwise(sub) * 0.01, atol=1e-8)
    assert instructor_qpos(m).shape[0] == trait.frames
    np.testing.assert_allclose(m.root_positions[0, :2], 0.0, atol=1e-12)
