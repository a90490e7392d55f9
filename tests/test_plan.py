"""The stimulus plan: the paper's 19 stimuli, blinded ids, input hashes, stand-in labels."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from rlfd_study.study.config import load_study
from rlfd_study.study.plan import plan_study
from rlfd_study.study.skills import resolve_skill, skill_motion

REPO = Path(__file__).resolve().parents[1]

#: what would unblind a name: a skill, a mode token, a delay
SKILL_WORDS = ("boxing", "rowing", "swimming", "frisbee", "wave", "pilot", "main", "mode", "delay")
MODE_TOKEN = re.compile(r"(^|[^a-z0-9])(n|a|i|ai)([^a-z0-9]|$)", re.I)
DELAY_TOKEN = re.compile(r"\d[._]\d|\d+ms|\d+s\b")


def assert_blind(name: str) -> None:
    low = name.lower()
    assert not any(w in low for w in SKILL_WORDS), name
    stem = low.rsplit("/", 1)[-1]
    assert not MODE_TOKEN.search(stem.replace(".mp4", "")), name
    assert not DELAY_TOKEN.search(stem.replace(".mp4", "")), name


@pytest.fixture()
def offline(cmu_dir, monkeypatch):
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    return load_study(REPO / "configs" / "study-offline.yaml")


def test_paper_study_has_19_stimuli_with_blinded_unique_ids(offline):
    everything = plan_study(offline)
    inst = [s for s in everything if s.role == "instructor"]  # one per (phase, skill), played first
    assert sorted((s.phase, s.skill) for s in inst) == [
        ("main", k) for k in ("boxing", "frisbee", "rowing", "swimming")
    ] + [("pilot", "boxing")]
    assert {s.mode for s in inst} == {""} and {s.key for s in inst} >= {"pilot:boxing:instructor"}
    assert {s.clip for s in inst} == {"13_17", "124_01", "126_03", "126_10"} or len(
        {s.clip for s in inst}
    ) == 4
    plan = [s for s in everything if s.role == "robot"]
    assert len(plan) == 19 and len({s.stimulus_id for s in everything}) == 24
    assert sorted((s.phase, s.delay_s) for s in plan if s.phase == "pilot") == [
        ("pilot", 0.5),
        ("pilot", 1.0),
        ("pilot", 2.0),
    ]
    main = {(s.mode, s.skill) for s in plan if s.phase == "main"}
    assert main == {
        (m, k) for m in ("N", "A", "I", "AI") for k in ("boxing", "rowing", "swimming", "frisbee")
    }
    assert all(s.delay_s == 1.0 for s in plan if s.phase == "main")
    ids = [s.stimulus_id for s in plan]
    assert len(set(ids)) == 19 and all(re.fullmatch(r"[0-9a-f]{12}", i) for i in ids)
    for s in plan:
        assert s.file == f"videos/{s.stimulus_id}.mp4"
        assert_blind(s.file)


def test_ids_are_salted_by_the_study_secret(offline, tmp_path):
    from rlfd_study.study.blinding import SECRET, study_secret

    plain = [s.stimulus_id for s in plan_study(offline, hash_inputs=False)]
    one = study_secret(tmp_path / "a")
    assert (tmp_path / "a" / SECRET).stat().st_mode & 0o077 == 0 and study_secret(tmp_path / "a") == one
    salted = [s.stimulus_id for s in plan_study(offline, hash_inputs=False, secret=one)]
    other = [
        s.stimulus_id for s in plan_study(offline, hash_inputs=False, secret=study_secret(tmp_path / "b"))
    ]
    assert not set(plain) & set(salted) and not set(salted) & set(other)
    assert salted == [s.stimulus_id for s in plan_study(offline, hash_inputs=False, secret=one)]


def test_stand_ins_are_labelled(offline):
    plan = plan_study(offline)
    labels = {s.skill: s.stand_in for s in plan}
    assert labels["boxing"] is None and labels["swimming"] is None
    assert "frisbee" in labels["frisbee"] and "124_01" in labels["frisbee"]
    assert "rowing" in labels["rowing"] and "126_03" in labels["rowing"]
    assert "stand-in" in resolve_skill(offline, "rowing").label.lower()


def test_ids_depend_on_the_seed_and_config_and_inputs_on_the_clip_bytes(tmp_path, monkeypatch):
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)  # the study's own mocap.dir is the point here
    clips = tmp_path / "clips"
    clips.mkdir()
    shutil.copy(REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh", clips / "demo_wave.bvh")
    shutil.copy(REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh", clips / "other.bvh")
    text = (REPO / "configs" / "smoke.yaml").read_text()
    text = text.replace("dir: ../mocap", f"dir: {clips}").replace(
        "catalog: ../mocap/catalog.yaml",
        f"catalog: {REPO / 'rlfd_study' / 'data' / 'mocap' / 'catalog.yaml'}",
    )
    text = text.replace("skills:\n  wave:", "skills:\n  other: {file: other.bvh}\n  wave:")
    text = text.replace("pilot:\n  mode: I\n  skills: [wave]", "pilot:\n  mode: I\n  skills: [other]")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    base = {s.key: s for s in plan_study(load_study(path))}
    reseeded = {s.key: s for s in plan_study(load_study(_edit(path, "seed: 1", "seed: 2")))}
    assert all(base[k].stimulus_id != reseeded[k].stimulus_id for k in base)
    # a frame range on the skill: new ids and inputs for that skill only
    framed = {
        s.key: s
        for s in plan_study(
            load_study(_edit(path, "file: demo_wave.bvh", "file: demo_wave.bvh\n    frames: [1, 60]"))
        )
    }
    main_keys = {k for k in base if k.startswith("main:")}  # 4 modes and the instructor clip
    assert len(main_keys) == 5 and len(base) == 8
    assert {k for k in base if base[k].stimulus_id != framed[k].stimulus_id} == main_keys
    assert {k for k in base if base[k].inputs_sha256 != framed[k].inputs_sha256} == main_keys
    # clip bytes change: same ids (URLs stay), new inputs hash
    with open(clips / "demo_wave.bvh", "a") as fh:
        fh.write("\n")
    changed = {s.key: s for s in plan_study(load_study(path))}
    assert all(changed[k].stimulus_id == base[k].stimulus_id for k in base)
    assert {
        k for k in base if changed[k].inputs_sha256 != base[k].inputs_sha256
    } == main_keys  # wave's file only


def test_an_edit_of_the_bundled_correspondence_changes_the_inputs_not_the_ids(tmp_path, monkeypatch):
    from dataclasses import replace

    from rlfd_study.robot import registry

    pepper = registry.load_robot("pepper")
    corr = tmp_path / "correspondence.yaml"
    shutil.copy(pepper.correspondence, corr)
    monkeypatch.setattr(registry, "load_robot", lambda name: replace(pepper, correspondence=corr))
    path = tmp_path / "s.yaml"
    path.write_text((REPO / "configs" / "smoke.yaml").read_text().replace("../mocap", str(REPO / "mocap")))
    base = plan_study(load_study(path))
    with open(corr, "a") as fh:
        fh.write("# edited\n")
    edited = plan_study(load_study(path))
    assert [s.stimulus_id for s in edited] == [s.stimulus_id for s in base]
    assert all(a.inputs_sha256 != b.inputs_sha256 for a, b in zip(base, edited))


def _edit(path: Path, old: str, new: str) -> Path:
    text = path.read_text()
    assert old in text
    out = path.with_name(f"e{abs(hash((old, new)))}.yaml")
    out.write_text(text.replace(old, new, 1))
    return out


def test_plan_without_clips_gives_the_same_ids(tmp_path, cmu_dir, monkeypatch):
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    cfg = load_study(REPO / "configs" / "study-offline.yaml")
    with_files = [s.stimulus_id for s in plan_study(cfg)]
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(tmp_path))  # no clips at all
    assert [s.stimulus_id for s in plan_study(cfg, hash_inputs=False)] == with_files


def test_skill_motion_range_rate_repeat_and_cut(cmu_dir, tmp_path, monkeypatch):
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    path = tmp_path / "s.yaml"
    path.write_text(
        f"name: s\nmocap: {{catalog: {REPO / 'rlfd_study' / 'data' / 'mocap' / 'catalog.yaml'}}}\n"
        "skills:\n  boxing: {clip: '13_17', frames: [121, 480], start_s: 0.5, repeat: 3}\n"
        "  swim: {clip: '126_10'}\n"
        "render: {fps: 25, seconds: 7.0}\npilot: null\nmain: {skills: [boxing]}\n"
    )
    cfg = load_study(path)
    m = skill_motion(cfg, "boxing")
    # 360 source frames at 120 fps = 3 s, minus 0.5 s, at 25 fps = 62.5 -> 62 or 63 frames, x3, cut to 7 s
    assert m.fps == 25 and m.n_frames == 175
    assert (
        resolve_skill(cfg, "swim").stand_in == "STAND-IN for swim: 126_10 Free Style"
    )  # clip used for another skill
    full = skill_motion(load_study(_edit(path, "seconds: 7.0", "seconds: 60.0")), "boxing")
    assert full.n_frames in (3 * 62, 3 * 63)


def test_seconds_override_lengthens_or_cuts_the_skill_motion(repo):
    """`render-one --seconds N` overrides render.seconds both ways (smoke cuts to 2 s; the demo is 8 s)."""
    from rlfd_study.study.skills import skill_motion

    cfg = load_study(repo / "configs" / "smoke.yaml")
    assert skill_motion(cfg, "wave").duration == pytest.approx(cfg.render.seconds)
    assert skill_motion(cfg, "wave", seconds=6.0).duration == pytest.approx(6.0)
    assert skill_motion(cfg, "wave", seconds=60.0).duration == pytest.approx(8.0)  # the whole clip
    assert skill_motion(cfg, "wave", seconds=1.0).duration == pytest.approx(1.0)


def test_preset_paper_and_the_same_settings_spelled_out_hash_alike(tmp_path, monkeypatch):
    """The ids and the inputs hash cover the effective engagement settings: preset: paper and
    its keys written out give the same videos, so the same hashes; natural gives others."""
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    text = (REPO / "configs" / "smoke.yaml").read_text().replace("dir: ../mocap", f"dir: {REPO / 'mocap'}")
    spelled = (
        "engagement:\n  particles: 200\n  draws: 1\n  imitation_torso_reference: world\n"
        "  imitation_elbow_yaw_hold: false\n  imitation_body_clearance: false\n  n_mode_head: still\n"
        "  gaze: {controller: paper}\n"
    )
    variants = {
        "paper": "engagement:\n  preset: paper\n  particles: 200\n",
        "spelled": spelled,
        "natural": "engagement:\n  particles: 200\n",
    }
    plans = {}
    for name, eng in variants.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text(text.replace("engagement:\n  particles: 200\n", eng))
        plans[name] = [(s.stimulus_id, s.inputs_sha256) for s in plan_study(load_study(path))]
    assert plans["paper"] == plans["spelled"] != plans["natural"]
