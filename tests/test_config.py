"""Study YAML validation: every problem at once, each with its file, line and field."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.errors import InputError
from rlfd_study.study.config import load_study
from rlfd_study.study.validation import validate_study

REPO = Path(__file__).resolve().parents[1]

BROKEN = """\
name: broken
seed: 1
mocap: {catalog: CATALOG, dir: MOCAP}
skills:
  wave:
    file: demo_wave.bvh
    tracked: [lhand, nose]
  boxing:
    clip: "13_17"
    frames: [10, 5]
render:
  width: 321
  fps: 30
  colour: red
pilot:
  skills: [wave, juggling]
  delays: [0.5, 1.01]
main:
  modes: [N, A, X]
  skills: [wave]
  delay: 1.0
output:
  stimuli_base_url: ftp://example.org
"""

# (line, field, words in the message)
EXPECTED = [
    (7, "skills.wave.tracked[1]", "nose"),
    (10, "skills.boxing.frames", "first <= last"),
    (12, "render.width", "even"),
    (
        14,
        "render.colour",
        "unknown setting (check the spelling; see `rlfd-study config --schema` or docs/SETTINGS.md for every setting)",
    ),
    (16, "pilot.skills[1]", "juggling"),
    (17, "pilot.delays[1]", "whole"),
    (19, "main.modes[2]", "'N', 'A', 'I' or 'AI'"),
    (23, "output.stimuli_base_url", "http"),
]


def _write(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    path = tmp_path / name
    catalog = REPO / "rlfd_study" / "data" / "mocap" / "catalog.yaml"
    path.write_text(text.replace("CATALOG", str(catalog)).replace("MOCAP", str(REPO / "mocap")))
    return path


def test_every_problem_is_reported_with_its_line_and_field(tmp_path):
    path = _write(tmp_path, BROKEN)
    with pytest.raises(InputError) as info:
        load_study(path)
    problems = info.value.problems
    got = {(p.line, p.field) for p in problems}
    for line, field, words in EXPECTED:
        assert (line, field) in got, (line, field, [str(p) for p in problems])
        (match,) = [p for p in problems if (p.line, p.field) == (line, field)]
        assert words in match.message, str(match)
        assert match.file == str(path)
    assert len(problems) == len(EXPECTED), [str(p) for p in problems]


def test_validate_command_prints_each_problem_as_file_line_field_and_exits_2(tmp_path):
    path = _write(tmp_path, BROKEN)
    res = CliRunner().invoke(app, ["validate", str(path)])
    assert res.exit_code == 2
    for line, field, _ in EXPECTED:
        assert f"{path}:{line}: {field}:" in res.output, res.output
    assert "Traceback" not in res.output


def test_duplicate_key_and_bad_yaml_have_lines(tmp_path):
    path = _write(
        tmp_path,
        "name: a\nseed: 1\nname: b\nskills: {w: {file: demo_wave.bvh}}\npilot: null\nmain: {skills: [w]}\n",
    )
    with pytest.raises(InputError) as info:
        load_study(path)
    assert [(p.line, p.field) for p in info.value.problems] == [(3, "name")]
    path = _write(tmp_path, "name: a\nskills: {w: [\n")
    with pytest.raises(InputError) as info:
        load_study(path)
    assert info.value.line is not None and "YAML" in str(info.value)


SMALL = """\
name: small
mocap: {catalog: CATALOG, dir: MOCAP}
skills:
  wave: {file: demo_wave.bvh}
  boxing: {clip: "13_17"}
pilot:
  skills: [wave]
  participants: 31
main:
  skills: [wave]
  participants: 30
"""


def test_validate_names_missing_clip_and_fetch_and_valid_participant_counts(tmp_path, monkeypatch):
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    empty = tmp_path / "clips"
    empty.mkdir()
    # wave_take2.bvh is neither in the clip folder nor among the project's bundled motions
    path = _write(
        tmp_path, SMALL.replace("dir: MOCAP", f"dir: {empty}").replace("demo_wave.bvh", "wave_take2.bvh")
    )
    problems = validate_study(path)
    text = "\n".join(map(str, problems))
    by_field = {p.field: p for p in problems}
    assert by_field["skills.wave.file"].line == 4 and "wave_take2.bvh" in text
    assert by_field["skills.boxing.clip"].line == 5 and "13_17.amc" in by_field["skills.boxing.clip"].message
    # a catalog clip is fetched; a file the catalog does not list cannot be
    assert "rlfd-study mocap fetch" in by_field["skills.boxing.clip"].message
    assert "mocap fetch" not in by_field["skills.wave.file"].message
    assert "wave_take2.bvh is not in the clip catalog" in by_field["skills.wave.file"].message
    pilot = by_field["pilot.participants"]
    assert pilot.line == 8 and "multiple of 6" in pilot.message and "30 or 36" in pilot.message
    main = by_field["main.participants"]
    assert main.line == 11 and "multiple of 4" in main.message and "28 or 32" in main.message
    assert len(problems) == 4


def test_bundled_demo_motion_is_found_whatever_the_clip_folder(tmp_path, monkeypatch):
    """RLFD_MOCAP_DIR points at the CMU clips in CI; the generated demo must still resolve."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import resolve_skill

    empty = tmp_path / "clips"
    empty.mkdir()
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(empty))
    path = _write(tmp_path, SMALL.replace("dir: MOCAP", f"dir: {empty}"))
    source = resolve_skill(load_study(path), "wave", check_files=True)
    assert source.motion_path.name == "demo_wave.bvh" and source.motion_path.is_file()
    assert source.motion_path.parent.name == "mocap" and source.motion_path.parent != empty


def test_a_clip_beside_the_study_resolves_while_rlfd_mocap_dir_points_elsewhere(
    tmp_path, monkeypatch, cmu_dir
):
    """RLFD_MOCAP_DIR at the shared CMU clips must not hide the study's own mocap.dir: the
    researcher's own file there is found, and a CMU clip still comes from the variable's folder."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import resolve_skill

    own = tmp_path / "my_clips"
    own.mkdir()
    (own / "wave_take2.bvh").write_bytes(
        (REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh").read_bytes()
    )
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    path = _write(
        tmp_path, SMALL.replace("dir: MOCAP", "dir: my_clips").replace("demo_wave.bvh", "wave_take2.bvh")
    )
    cfg = load_study(path)
    assert cfg.mocap_dirs()[:2] == [cmu_dir, own]
    assert resolve_skill(cfg, "wave", check_files=True).motion_path == own / "wave_take2.bvh"
    assert resolve_skill(cfg, "boxing", check_files=True).motion_path.parent == cmu_dir
    assert not [
        p for p in validate_study(path) if p.field.startswith("skills")
    ]  # SMALL's counts are off on purpose


def test_paths_resolve_against_the_yaml_and_env_overrides_mocap_dir(tmp_path, monkeypatch):
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    sub = tmp_path / "conf"
    sub.mkdir()
    path = sub / "s.yaml"
    path.write_text(
        "name: s\nmocap: {dir: ../clips}\nskills: {w: {file: x.bvh}}\npilot: null\nmain: {skills: [w]}\n"
    )
    cfg = load_study(path)
    assert cfg.mocap_dir() == tmp_path / "clips"
    assert cfg.resolve("a/b.yaml") == sub / "a" / "b.yaml"
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(tmp_path / "elsewhere"))
    assert cfg.mocap_dir() == tmp_path / "elsewhere"


def test_a_skill_count_that_cannot_be_shown_once_each_is_a_design_problem(tmp_path):
    path = _write(
        tmp_path,
        SMALL.replace("participants: 30", "participants: 8")
        .replace("main:\n  skills: [wave]", "main:\n  skills: [wave, boxing]")
        .replace("participants: 31", "participants: 6"),
    )
    problems = [p for p in validate_study(path) if p.field and p.field.startswith("main")]
    assert [p.field for p in problems] == ["main.skills"] and "1 skill or 4 skills" in problems[0].message
    assert problems[0].line == 10


@pytest.mark.parametrize("name", ["study.yaml", "study-offline.yaml", "smoke.yaml"])
def test_shipped_configs_load(name):
    cfg = load_study(REPO / "configs" / name)
    assert cfg.render.fps == 30
    assert cfg.main is not None and set(cfg.main.modes) == {"N", "A", "I", "AI"}


def test_smoke_config_validates_fully():
    assert validate_study(REPO / "configs" / "smoke.yaml") == []


def test_offline_study_validates_against_the_shared_clips(cmu_dir, monkeypatch):
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))
    assert validate_study(REPO / "configs" / "study-offline.yaml") == []
    # the paper's study needs the two trials that ../shared lacks, and says so
    missing = validate_study(REPO / "configs" / "study.yaml")
    assert sorted(p.field for p in missing) == ["skills.frisbee.clip", "skills.rowing.clip"]
    assert all("mocap fetch" in p.message for p in missing)


def test_default_phase_skills_that_the_study_lacks_are_explained(tmp_path):
    path = _write(tmp_path, "name: a\nskills:\n  boxing: {clip: '13_17'}\n")
    with pytest.raises(InputError) as info:
        load_study(path)
    fields = [p.field for p in info.value.problems]
    assert fields == ["main.skills[1]", "main.skills[2]", "main.skills[3]"]  # rowing, swimming, frisbee
    assert all("defaults to" in p.message and p.line == 1 for p in info.value.problems)


@pytest.mark.parametrize(
    "old, new, line, field",
    [
        ("delays: [0.5, 1.0]", "delays: [.nan, 1.0]", 8, "pilot.delays[0]"),
        ("delays: [0.5, 1.0]", "delays: [.inf, 1.0]", 8, "pilot.delays[0]"),
        ("fps: 30", "fps: .inf", 4, "render.fps"),
        ("delay: 1.0", "delay: .inf", 11, "main.delay"),
    ],
)
def test_nan_and_infinite_numbers_are_schema_errors_with_their_line(tmp_path, old, new, line, field):
    text = (
        "name: a\nmocap: {catalog: CATALOG, dir: MOCAP}\nrender:\n  fps: 30\nskills: {w: {file: demo_wave.bvh}}\n"
        "pilot:\n  skills: [w]\n  delays: [0.5, 1.0]\n  participants: 2\nmain:\n  delay: 1.0\n  skills: [w]\n"
        "  participants: 4\n"
    )
    assert old in text
    load_study(_write(tmp_path, text))  # the unbroken file is valid
    path = _write(tmp_path, text.replace(old, new))
    res = CliRunner().invoke(app, ["validate", str(path)])
    assert res.exit_code == 2, res.output
    assert f"{path}:{line}: {field}: Input should be a finite number" in res.output, res.output


def test_a_relative_correspondence_path_is_read_from_the_study_folder(tmp_path, monkeypatch):
    """Render, trace and the inputs hash must read the same correspondence file, whatever the cwd."""
    from rlfd_study.study.config import load_study

    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "s.yaml").write_text(
        "name: s\nskills: {w: {file: demo_wave.bvh}}\n"
        "engagement: {correspondence: robots/corr.yaml}\npilot: null\nmain: {skills: [w], participants: 8}\n"
    )
    monkeypatch.chdir(tmp_path)
    eng = load_study(folder / "s.yaml").engagement_resolved()
    assert eng.correspondence == str(folder / "robots" / "corr.yaml")
    assert (
        load_study(folder / "s.yaml").engagement.correspondence == "robots/corr.yaml"
    )  # the config itself unchanged


def test_the_robot_is_pepper_unless_named_and_is_registered_or_a_folder(tmp_path):
    body = "skills: {w: {file: demo_wave.bvh}}\npilot: null\nmain: {skills: [w], participants: 8}\n"
    (tmp_path / "s.yaml").write_text("name: s\n" + body)
    assert load_study(tmp_path / "s.yaml").robot == "pepper"
    (tmp_path / "n.yaml").write_text("name: s\nrobot: nao\n" + body)
    assert load_study(tmp_path / "n.yaml").robot == "nao"
    (tmp_path / "f.yaml").write_text("name: s\nrobot: ./robots/mine\n" + body)
    cfg = load_study(tmp_path / "f.yaml")
    assert cfg.robot == "./robots/mine" and cfg.robot_ref() == str(tmp_path / "robots" / "mine")
    (tmp_path / "x.yaml").write_text("name: s\nrobot: naoo\n" + body)
    with pytest.raises(InputError) as err:
        load_study(tmp_path / "x.yaml")
    problem = err.value.problems[0]
    assert (problem.line, problem.field) == (2, "robot") and "expected one of pepper, nao" in problem.message


def test_a_misspelt_file_outside_the_catalog_gets_the_nearest_names_not_fetch(tmp_path, monkeypatch):
    """`file: 126_11.bvh` (no such trial file, and none the catalog lists): `mocap fetch`
    cannot help, the nearest files of the searched folders are named; a catalog file that
    is missing (`13_17.amc`) is still to be fetched."""
    from rlfd_study.data import MOCAP_DIR as bundled

    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    clips = tmp_path / "clips"
    clips.mkdir()
    for name in ("126_10.bvh", "79_03.bvh", "notes.txt"):
        (clips / name).write_text("")
    text = SMALL.replace("dir: MOCAP", f"dir: {clips}").replace("demo_wave.bvh", "126_11.bvh")
    path = _write(tmp_path, text.replace('boxing: {clip: "13_17"}', "boxing: {file: 13_17.amc, asf: 13.asf}"))
    by_field = {p.field: p for p in validate_study(path)}
    assert str(by_field["skills.wave.file"]) == (
        f"{path}:4: skills.wave.file: motion clip 126_11.bvh not found in {clips}; did you mean "
        f"126_10.bvh? (searched {clips}, {bundled}; 126_11.bvh is not in the clip catalog)"
    )
    assert str(by_field["skills.boxing.file"]) == (
        f"{path}:5: skills.boxing.file: motion clip 13_17.amc not found in {clips}; download it with "
        "`rlfd-study mocap fetch` (or set RLFD_MOCAP_DIR to a folder holding it)"
    )
    res = CliRunner().invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and str(by_field["skills.wave.file"]) in res.output, res.output
    # no file of a similar name: said so, still no fetch
    path = _write(tmp_path, text.replace("126_11.bvh", "juggling.bvh"))
    (wave,) = [p for p in validate_study(path) if p.field == "skills.wave.file"]
    assert wave.message == (
        f"motion clip juggling.bvh not found in {clips}; no motion file of a similar name in {clips}, "
        f"{bundled} (juggling.bvh is not in the clip catalog)"
    )


def test_a_misspelt_tracked_joint_gets_did_you_mean_before_the_list(tmp_path):
    path = _write(
        tmp_path, SMALL.replace("{file: demo_wave.bvh}", "{file: demo_wave.bvh, tracked: [head, rwirst]}")
    )
    res = CliRunner().invoke(app, ["validate", str(path)])
    assert res.exit_code == 2
    from rlfd_study.mocap.names import CMU_BONES

    expected = (
        f"{path}:4: skills.wave.tracked[1]: unknown joint 'rwirst'; did you mean 'rwrist'? tracked joints "
        f"are CMU ASF bone names: {', '.join(sorted(CMU_BONES))}"
    )
    assert "error: " + expected in res.output.splitlines(), res.output


def test_plain_scalars_are_read_as_yaml_1_2():
    from rlfd_study.yamlload import load_yaml

    text = "a: 1:30\nb: 0x10\nc: no\nd: true\ne: 1e-3\nf: 2001-12-14\ng: 010\nh: " + "9" * 4301 + "\n"
    data, _ = load_yaml("x.yaml", text=text)
    assert data == {
        "a": "1:30",
        "b": "0x10",
        "c": "no",
        "d": True,
        "e": 0.001,
        "f": "2001-12-14",
        "g": 10,
        "h": "9" * 4301,
    }


SMOKE_HEAD = (
    "name: s\nseed: SEED\nskills:\n  wave: {file: demo_wave.bvh}\npilot: null\n"
    "main: {skills: [wave], participants: 4}\nrender: {crf: CRF}\n"
)


@pytest.mark.parametrize(
    "seed, crf, line, field, words",
    [
        (
            "1:30",
            "20",
            2,
            "seed",
            "'1:30' is text: this reader follows YAML 1.2, which has no base-60 numbers",
        ),
        ("0x10", "20", 2, "seed", "'0x10' is text: this reader follows YAML 1.2, which has no hexadecimal"),
        ("true", "20", 2, "seed", "expected a number, got a boolean (true/false)"),
        ("9" * 4301, "20", 2, "seed", "expected a number; a number of 4,301 digits is far outside"),
        ("1", "true", 7, "render.crf", "expected a number, got a boolean"),
        ("1", "0", 7, "render.crf", "greater than or equal to 1"),
    ],
)
def test_yaml_1_1_forms_and_booleans_are_not_numbers(tmp_path, seed, crf, line, field, words):
    path = _write(tmp_path, SMOKE_HEAD.replace("SEED", seed).replace("CRF", crf))
    with pytest.raises(InputError) as err:
        load_study(path)
    problem = err.value.problems[0]
    assert (problem.line, problem.field) == (line, field)
    assert words in problem.message


def test_a_yes_no_answer_false_says_it_is_a_boolean(tmp_path):
    text = SMOKE_HEAD.replace("SEED", "1").replace("CRF", "20") + (
        "survey:\n  screening:\n  - {id: x, text: t, phases: [main], criterion: c, eligible: false}\n"
    )
    with pytest.raises(InputError) as err:
        load_study(_write(tmp_path, text))
    assert "(false is read as a boolean: quote it where text is meant)" in str(err.value)
    assert load_study(_write(tmp_path, text.replace("false", "no"))).survey.screening[0].eligible == "no"


@pytest.mark.parametrize(
    "extra, field, words",
    [
        ("qc: {min_age: 90, max_age: 80}\n", "qc.min_age", "90 is above qc.max_age (80): no age could pass"),
        ("survey: {main_items: []}\n", "survey.main_items", "expected at least one survey item"),
        ("survey: {pilot_items: []}\n", None, None),  # no pilot phase: no pilot items needed
        ("render: {seconds: 1.0e-308}\n", "render.seconds", "less than one frame at 30 fps"),
        ("engagement: {gaze: {min_fixation_s: 1.0e+308}}\n", "engagement.gaze.min_fixation_s", "60"),
    ],
)
def test_cross_field_and_render_bounds(tmp_path, extra, field, words):
    text = SMOKE_HEAD.replace("SEED", "1").replace("render: {crf: CRF}\n", extra)
    if field is None:
        load_study(_write(tmp_path, text))
        return
    with pytest.raises(InputError) as err:
        load_study(_write(tmp_path, text))
    problem = err.value.problems[0]
    assert problem.field == field and words in problem.message, str(err.value)


@pytest.mark.parametrize(
    "file, words",
    [('"demo\\0wave.bvh"', "NUL byte"), ("a" * 300 + ".bvh", "a file or folder name of 304 bytes")],
)
def test_a_path_no_file_system_takes_is_a_schema_error(tmp_path, file, words):
    text = SMOKE_HEAD.replace("SEED", "1").replace("CRF", "20").replace("demo_wave.bvh", file)
    with pytest.raises(InputError) as err:
        load_study(_write(tmp_path, text))
    assert err.value.problems[0].field == "skills.wave.file" and words in str(err.value)


def test_validate_says_in_one_line_which_of_the_papers_phases_it_assumed(tmp_path, cmu_dir, monkeypatch):
    from rlfd_study.study.validation import assumed_lines

    monkeypatch.setenv("RLFD_MOCAP_DIR", str(cmu_dir))  # 13_17 for validate
    skills = "skills:\n  boxing: {clip: '13_17'}\n  wave: {file: demo_wave.bvh}\n"
    main = "main: {modes: [N, AI], skills: [boxing, wave], participants: 8}\n"
    left_out = load_study(_write(tmp_path, f"name: a\n{skills}{main}", "a.yaml"))
    assert assumed_lines(left_out) == [
        "pilot: not in the YAML, so the paper's pilot is assumed (I-mode, boxing, delays 0.5, 1, 2 s, "
        "30 participants); write `pilot: null` to leave it out"
    ]
    assert (
        assumed_lines(load_study(_write(tmp_path, f"name: a\n{skills}pilot: null\n{main}", "b.yaml"))) == []
    )
    given = f"name: a\n{skills}pilot: {{skills: [boxing]}}\n{main}"
    assert assumed_lines(load_study(_write(tmp_path, given, "c.yaml"))) == []  # named: nothing assumed
    res = CliRunner().invoke(app, ["validate", str(tmp_path / "a.yaml")])
    assert "note: pilot: not in the YAML, so the paper's pilot is assumed" in res.output, res.output
