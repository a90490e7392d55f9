"""The ``rlfd-study`` command as a whole (CliRunner): how it is composed and its manners
(-h, --version, choices, "did you mean", defaults from the study YAML)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

import rlfd_study
import rlfd_study.cli as cli
from rlfd_study.cli import app

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "configs" / "smoke.yaml"
runner = CliRunner()

#: every command a user can type today; a renamed or dropped layer fails here
EXPECTED = {
    "version",
    "init",
    "config",
    "trace",
    "render-one",
    "validate",
    "render",
    "counterbalance",
    "upload-list",
    "sbatch",
    "survey",
    "analyze",
    "qualify-workers",
    "simulate-responses",
    "publish",
    "collect",
    "qa",
    "manifest check",
    "manifest merge",
    "mocap info",
    "mocap positions",
    "mocap fetch",
}


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def _commands(group, prefix: str = "") -> set[str]:
    names = set()
    for name, command in group.commands.items():
        sub = getattr(command, "commands", None)
        names |= _commands(command, f"{prefix}{name} ") if sub else {prefix + name}
    return names


def _study(tmp_path: Path) -> Path:
    """The smoke study with output.dir pointing into tmp_path/out."""
    text = SMOKE.read_text().replace("dir: ../out/smoke", "dir: out")
    text = text.replace("dir: ../mocap", f"dir: {ROOT / 'mocap'}")
    assert "dir: out\n" in text
    path = tmp_path / "study.yaml"
    path.write_text(text)
    return path


def test_every_command_is_registered():
    assert _commands(typer.main.get_command(app)) == EXPECTED


def test_a_layer_that_fails_to_import_is_an_error_not_missing_commands(monkeypatch):
    monkeypatch.setitem(sys.modules, "rlfd_study.qa.cli", None)  # as if the module were renamed or broken
    spec = importlib.util.spec_from_file_location("rlfd_cli_copy", cli.__file__)
    with pytest.raises(ImportError):
        spec.loader.exec_module(importlib.util.module_from_spec(spec))


@pytest.mark.parametrize(
    "args", [["-h"], ["--help"], ["render", "-h"], ["mocap", "info", "-h"], ["manifest", "merge", "-h"]]
)
def test_help(args):
    res = invoke(*args)
    assert res.exit_code == 0, res.output
    assert res.output.startswith("Usage: rlfd-study") and "-h, --help" in res.output
    assert "<bool>" not in res.output


def test_every_command_has_an_example():
    for name in sorted(EXPECTED | {"", "mocap", "manifest"}):
        res = invoke(*name.split(), "-h")
        assert res.exit_code == 0, (name, res.output)
        assert "Example" in res.output and f"rlfd-study {name}".strip() in res.output, name


def test_out_is_a_folder_and_output_a_file_everywhere():
    root = typer.main.get_command(app)

    def params(group, prefix=""):
        for name, command in group.commands.items():
            if getattr(command, "commands", None):
                yield from params(command, f"{prefix}{name} ")
            else:
                for p in command.params:
                    yield prefix + name, p

    seen = {"--out": set(), "--output": set()}
    for name, p in params(root):
        for opt in ("--out", "--output"):
            if opt in p.opts and not p.hidden:
                assert p.metavar == ("DIR" if opt == "--out" else "FILE"), (name, opt, p.metavar)
                seen[opt].add(name)
    assert {"render", "counterbalance", "survey", "analyze", "qa", "sbatch"} <= seen["--out"]
    assert {
        "render-one",
        "trace",
        "mocap positions",
        "manifest merge",
        "qualify-workers",
        "simulate-responses",
    } <= seen["--output"]
    assert not seen["--out"] & seen["--output"]


def test_version():
    res = invoke("--version")
    assert res.exit_code == 0 and res.output.strip() == f"rlfd-study {rlfd_study.__version__}"
    assert invoke("version").output.strip() == rlfd_study.__version__


def test_a_bad_mode_is_a_usage_error_naming_the_choices(tmp_path):
    res = invoke("render-one", SMOKE, "--skill", "wave", "--mode", "X", "--output", tmp_path / "a.mp4")
    assert res.exit_code == 2, res.output
    assert "--mode" in res.output and "'X' is not one of 'N', 'A', 'I', 'AI'" in res.output
    assert "Traceback" not in res.output and not list(tmp_path.iterdir())
    assert "<N|A|I|AI>" in invoke("render-one", "-h").output


def test_a_misspelt_skill_or_setting_gets_did_you_mean(tmp_path):
    res = invoke("trace", SMOKE, "--skill", "wav", "--mode", "A", "--output", tmp_path / "t.csv")
    assert res.exit_code == 2 and "unknown skill 'wav'; did you mean 'wave'?" in res.output, res.output
    res = invoke("render-one", SMOKE, "--skill", "wavee", "--mode", "A", "--output", tmp_path / "a.mp4")
    assert res.exit_code == 2 and "did you mean 'wave'?" in res.output, res.output
    assert not (tmp_path / "a.mp4").exists()
    res = invoke("trace", SMOKE, "--skill", "boxing", "--mode", "A", "--output", tmp_path / "t.csv")
    assert res.exit_code == 2 and "did you mean" not in res.output and "the study defines: wave" in res.output
    study = tmp_path / "s.yaml"
    text = SMOKE.read_text().replace("  width: 320", "  widht: 320")
    study.write_text(text.replace("skills: [wave]", "skills: [wav]"))
    res = invoke("validate", study)
    assert res.exit_code == 2
    assert (
        "render.widht: unknown setting (did you mean 'width'? see `rlfd-study config --schema` or "
        "docs/SETTINGS.md for every setting)" in res.output
    ), res.output
    assert "unknown skill 'wav'; did you mean 'wave'?" in res.output


def test_defaults_from_the_study_yaml(tmp_path):
    study = _study(tmp_path)
    out = tmp_path / "out"
    res = invoke("survey", study)  # no --out: <output.dir>/survey
    assert res.exit_code == 0, res.output
    assert (out / "survey" / "hit_layout_main.html").is_file()
    assert (out / "survey" / "hit_question_pilot.xml").is_file()
    assert invoke("counterbalance", study).exit_code == 0 and (out / "assignments.csv").is_file()
    res = invoke("simulate-responses", "--study", study, "--phase", "pilot")  # no --assignments, no --output
    assert res.exit_code == 0, res.output
    assert (out / "simulated_results_pilot.csv").is_file()
    assert (out / "simulated_results_pilot.planted.csv").is_file()


def test_a_missing_output_file_says_how_to_give_it(tmp_path):
    res = invoke("trace", SMOKE, "--skill", "wave", "--mode", "N")
    assert res.exit_code == 2 and "give --output FILE" in res.output, res.output
    res = invoke(
        "trace",
        SMOKE,
        "--skill",
        "wave",
        "--mode",
        "N",
        "--output",
        tmp_path / "a.csv",
        "--out",
        tmp_path / "b.csv",
    )
    assert res.exit_code == 2 and "give --output once" in res.output


def test_render_one_creates_its_output_folder(tmp_path):
    target = tmp_path / "new" / "folder" / "clip.mp4"
    res = invoke(
        "render-one",
        SMOKE,
        "--skill",
        "wave",
        "--mode",
        "N",
        "--seconds",
        "0.2",
        "--size",
        "64x36",
        "-o",
        target,
    )
    assert res.exit_code == 0, res.output
    assert target.is_file() and target.stat().st_size > 0
