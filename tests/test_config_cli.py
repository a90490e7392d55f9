"""`init` (the bundled paper study), `config --schema` (the settings reference) and docs/SETTINGS.md."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Annotated, Literal, Optional, Union

from pydantic import BaseModel, Field
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.data import PAPER_STUDY
from rlfd_study.study.config import StudyConfig
from rlfd_study.study.schema_doc import sections, settings_markdown

REPO = Path(__file__).resolve().parents[1]
SETTINGS_PAGE = REPO / "docs" / "SETTINGS.md"
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_the_bundled_study_is_configs_study_yaml_byte_for_byte():
    assert PAPER_STUDY.read_bytes() == (REPO / "configs" / "study.yaml").read_bytes(), (
        "rlfd_study/data/configs/study.yaml differs from configs/study.yaml (the one that is edited): "
        "cp configs/study.yaml rlfd_study/data/configs/study.yaml"
    )


def test_init_writes_the_paper_study_and_says_what_to_run_next(tmp_path):
    res = invoke("init", tmp_path / "lab")
    assert res.exit_code == 0, res.output
    study = tmp_path / "lab" / "configs" / "study.yaml"
    assert study.read_bytes() == PAPER_STUDY.read_bytes()
    assert sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")) == [
        "lab",
        "lab/configs",
        "lab/configs/study.yaml",
    ]
    lines = res.output.splitlines()
    assert lines[0] == f"wrote {study} (the paper's study; Section 4)"
    assert lines[1] == "next:"
    assert lines[2].startswith(f"  rlfd-study mocap fetch --dest {tmp_path / 'lab' / 'mocap'} ")
    assert lines[3] == f"  rlfd-study validate {study}"
    assert (
        lines[4].startswith(f"  rlfd-study render {study} ")
        and str(tmp_path / "lab" / "out" / "study") in lines[4]
    )
    assert lines[5:] == ["every setting: rlfd-study config --schema"]


def test_init_refuses_to_overwrite_unless_forced(tmp_path):
    study = tmp_path / "configs" / "study.yaml"
    study.parent.mkdir()
    study.write_text("name: mine\n")
    res = invoke("init", tmp_path)
    assert res.exit_code == 2, res.output
    assert res.output.strip() == (
        f"error: {study}: already exists; not overwritten (give --force to replace it)"
    )
    assert study.read_text() == "name: mine\n"
    res = invoke("init", tmp_path, "--force")
    assert res.exit_code == 0, res.output
    assert study.read_bytes() == PAPER_STUDY.read_bytes()


def test_the_written_study_without_clips_reports_only_the_missing_clips(tmp_path, monkeypatch):
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    assert invoke("init", tmp_path).exit_code == 0
    study = tmp_path / "configs" / "study.yaml"
    res = invoke("validate", study)
    assert res.exit_code == 2
    pattern = re.compile(
        rf"(?:error: )?{re.escape(str(study))}:\d+: skills\.(\w+)\.clip: motion clip of \S+ .+: \S+ not found "
        rf"in {re.escape(str(tmp_path / 'mocap'))}; download it with `rlfd-study mocap fetch` "
        r"\(or set RLFD_MOCAP_DIR to a folder holding it\)"
    )
    lines = res.output.splitlines()
    matched = [pattern.fullmatch(line) for line in lines]
    assert all(matched), res.output
    assert [m.group(1) for m in matched] == ["boxing", "rowing", "swimming", "frisbee"]


def test_the_written_study_finds_clips_in_dir_mocap(tmp_path, monkeypatch, cmu_dir):
    """mocap.dir of the written study is DIR/mocap: with the clips this checkout has placed
    there, only the two trials ../shared lacks are missing."""
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    assert invoke("init", tmp_path).exit_code == 0
    (tmp_path / "mocap").mkdir()
    for name in ("13.asf", "13_17.amc", "126_10.bvh"):
        (tmp_path / "mocap" / name).symlink_to(cmu_dir / name)
    res = invoke("validate", tmp_path / "configs" / "study.yaml")
    assert res.exit_code == 2
    fields = re.findall(r":\d+: (skills\.\w+\.clip): ", res.output)
    assert fields == ["skills.rowing.clip", "skills.frisbee.clip"], res.output


def test_config_schema_prints_the_reference_and_the_docs_page_is_up_to_date():
    res = invoke("config", "--schema")
    assert res.exit_code == 0, res.output
    assert res.output == settings_markdown()
    assert SETTINGS_PAGE.read_text(encoding="utf-8") == res.output, (
        "docs/SETTINGS.md is out of date: rlfd-study config --schema > docs/SETTINGS.md"
    )


def test_config_schema_json_is_the_pydantic_schema_and_config_alone_is_an_error():
    res = invoke("config", "--schema", "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output) == StudyConfig.model_json_schema()
    res = invoke("config")
    assert res.exit_code == 2 and "give --schema" in res.output, res.output


def test_every_setting_of_the_schema_has_an_entry():
    from rlfd_study.study import config

    page = settings_markdown()
    entries = re.findall(r"^- \*\*`([^`]+)`\*\* ", page, flags=re.M)
    found = sections(StudyConfig)

    # every model of the schema module has a section, and every section lists each of its fields
    def subclasses(cls):
        return {c for sub in cls.__subclasses__() for c in {sub} | subclasses(sub)}

    assert {m for m in subclasses(config._Strict) if m.__module__.startswith("rlfd_study")} == {
        s.model for s in found
    }
    for s in found:
        prefix = f"{s.path}." if s.path else ""
        names = [n for n, f in s.model.model_fields.items() if not f.exclude]
        assert [x.key for x in s.settings] == [prefix + n for n in names]
    assert sorted(entries) == sorted(x.key for s in found for x in s.settings)
    assert "engagement.gaze.min_fixation_s" in entries and "skills.<name>.support.size" in entries
    assert "survey.main_items[].id" in entries and "base_dir" not in entries
    assert (
        "- **`engagement.gaze.min_fixation_s`** (`float`, default `0.3`, `>= 0, <= 60`): minimum fixation "
        "before the next gaze shift" in page
    )
    assert "- **`render.antialias`** (`'fxaa' | 'msaa4' | 'none'`, default `\"fxaa\"`): edge" in page
    assert "- **`name`** (`str`, required)\n" in page
    assert "- **`seed`** (`int`, default `0`, `>= 0, <= 4294967295`): the study seed" in page


class _Leaf(BaseModel):
    """A leaf model."""

    level: int = Field(3, ge=1, lt=10, description="how deep")


class _Branch(BaseModel):
    tag: Literal["a", "b"] = "a"
    leaves: dict[str, _Leaf] = Field(default_factory=dict)
    many: list[_Leaf] = Field(default_factory=lambda: [_Leaf()])
    either: Optional[_Leaf] = None
    ratio: float = Field(0.5, gt=0, le=1)


class _Root(BaseModel):
    branch: _Branch = _Branch()
    size: tuple[int, int] = (2, 4)
    picks: list[Annotated[Union[_Leaf, int], Field(union_mode="left_to_right")]] = []


def test_the_generator_walks_any_models_it_is_given():
    """A field added anywhere (a mapping's values, a list's items, an optional section) appears."""
    page = settings_markdown(_Root)
    assert [s.path for s in sections(_Root)] == [
        "",
        "branch",
        "branch.leaves.<name>",
        "branch.many[]",
        "branch.either",
        "picks[]",
    ]
    assert "- **`branch.leaves.<name>.level`** (`int`, default `3`, `>= 1, < 10`): how deep\n" in page
    assert "- **`branch.ratio`** (`float`, default `0.5`, `> 0, <= 1`)\n" in page
    assert "- **`branch.tag`** (`'a' | 'b'`, default `\"a\"`)\n" in page
    assert "- **`branch.leaves`** (`{<name>: mapping}`, default `{}`)\n" in page
    assert "- **`branch.many`** (`list[mapping]`, default: 1 item)\n" in page
    assert "- **`branch.either`** (`mapping | null`, default `null`)\n" in page
    assert "- **`size`** (`[int, int]`, default `[2, 4]`)\n" in page
    assert "- **`picks`** (`list[mapping | int]`, default `[]`)\n" in page
    assert "## `branch.many[]`\n\nA leaf model.\n" in page
