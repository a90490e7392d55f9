"""The recruiting-platform seam: every registered platform implements the protocol, and MTurk's
files round-trip (its batch file; a simulate-responses export read into the results table)."""

from __future__ import annotations

import inspect
import typing
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from analysis_design import design

from rlfd_study.analysis import results as res
from rlfd_study.analysis import simulate
from rlfd_study.analysis.paper_means import paper_means
from rlfd_study.errors import InputError
from rlfd_study.platforms import PLATFORMS, get_platform
from rlfd_study.platforms.base import Platform
from rlfd_study.study.config import StudyConfig, load_study

SKILLS = ["boxing", "rowing", "swimming", "frisbee"]


def _study(tmp_path: Path, extra: str = ""):
    path = tmp_path / "study.yaml"
    path.write_text(
        "name: platform-test\nseed: 3\nskills:\n"
        + "".join(f"  {s}: {{clip: '13_{17 + i}'}}\n" for i, s in enumerate(SKILLS))
        + "output: {stimuli_base_url: 'https://host.example.org/stimuli/'}\n"
        + extra
    )
    return load_study(path)


def _protocol_methods() -> dict[str, inspect.Signature]:
    own = {n for n in vars(Platform) if not n.startswith("_") and callable(getattr(Platform, n))}
    inherited = {"participant_files", "read_participants"}
    return {n: inspect.signature(getattr(Platform, n)) for n in own | inherited}


def test_the_registry_and_the_study_yaml_choices_are_the_same_names():
    choices = typing.get_args(StudyConfig.model_fields["platform"].annotation)
    assert set(choices) == set(PLATFORMS)
    assert StudyConfig.model_fields["platform"].default == "mturk"
    assert all(get_platform(name).name == name for name in PLATFORMS)


@pytest.mark.parametrize("name", sorted(PLATFORMS))
def test_every_registered_platform_implements_each_method_of_the_protocol(name):
    platform = get_platform(name)
    assert isinstance(platform, Platform)
    assert isinstance(platform.participant_glob, str) and platform.participant_glob
    for method, signature in _protocol_methods().items():
        mine = inspect.signature(getattr(platform, method))
        expected = [p for p in signature.parameters if p != "self"]
        assert len(mine.parameters) == len(expected), (name, method, mine, signature)
        kw_only = [p.name for p in signature.parameters.values() if p.kind is p.KEYWORD_ONLY]
        assert [p.name for p in mine.parameters.values() if p.kind is p.KEYWORD_ONLY] == kw_only


def test_an_unknown_platform_is_an_input_error_at_the_field():
    with pytest.raises(InputError) as err:
        get_platform("qualtrics")
    assert err.value.problems[0].field == "platform" and "expected one of mturk, prolific" in str(err.value)


@pytest.mark.parametrize("instructor_first", [False, True])
def test_mturk_batch_file_round_trips(tmp_path, instructor_first):
    cfg = _study(tmp_path, f"survey: {{instructor_first: {str(instructor_first).lower()}}}\n")
    mturk = get_platform("mturk")
    rows = design().to_dict("records")
    instructor = {("main", s): f"inst_{s}" for s in SKILLS} if instructor_first else None
    header, batch = mturk.participant_rows(rows, cfg.output.stimuli_base_url, "main", instructor)
    assert header == mturk.participant_variables(cfg, "main")
    path = mturk.write_participants(mturk.participant_file(tmp_path, "main"), header, batch)
    assert path.name == "mturk_batch_main.csv"
    assert mturk.participant_files(tmp_path) == [path]
    table = mturk.read_participants(path)
    assert table.columns == header and table.rows() == batch
    assert table.lines == list(range(2, len(batch) + 2))
    first = design().query("participant_id == 'M001'").sort_values("session")
    assert [table.rows()[0][f"video_url_{k}"] for k in range(1, 5)] == [
        f"https://host.example.org/stimuli/{sid}.mp4" for sid in first["stimulus_id"]
    ]
    assert table.rows()[0]["poster_url_1"].endswith(f"{first['stimulus_id'].iloc[0]}.poster.png")
    if instructor_first:
        assert table.rows()[0]["instructor_url_1"].endswith(f"inst_{first['skill'].iloc[0]}.mp4")


def test_mturk_reads_a_simulated_export_into_the_results_table(tmp_path):
    cfg = _study(tmp_path)
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means())
    )
    path = res.write_csv(tmp_path / "results.csv", frame)
    results = res.load_results(path, cfg, design(), "main")
    # the study's platform is the default: naming it gives the same tables
    named = res.load_results(path, cfg, design(), "main", platform=get_platform("mturk"))
    pd.testing.assert_frame_equal(results.ratings, named.ratings)
    assert list(results.responses.columns[:6]) == [
        "line",
        "AssignmentId",
        "WorkerId",
        "HITId",
        "participant_id",
        "AssignmentStatus",
    ]
    assert list(results.responses["AssignmentId"]) == list(frame["AssignmentId"])
    assert list(results.responses["WorkerId"]) == list(frame["WorkerId"])
    assert list(results.responses["participant_id"]) == list(frame["Input.participant_id"])
    assert set(
        results.responses.loc[results.responses["AssignmentStatus"] == "Rejected", "AssignmentId"]
    ) == set(planted.loc[planted["kind"] == "rejected", "AssignmentId"])
    # every Likert answer of the export, built here from its Answer.* cells, with the assigned condition
    conditions = design().set_index(["participant_id", "session"])
    expected = []
    for _, row in frame.iterrows():
        for k in range(1, 5):
            cond = conditions.loc[(row["Input.participant_id"], k)]
            for item in cfg.items("main"):
                if item.kind == "likert":
                    expected.append(
                        (
                            row["AssignmentId"],
                            k,
                            item.id,
                            cond["mode"],
                            cond["stimulus_id"],
                            float(row[f"Answer.s{k}_{item.id}"]),
                        )
                    )
    got = results.ratings[["AssignmentId", "session", "item", "mode", "stimulus_id", "rating"]]
    assert sorted(map(tuple, got.itertuples(index=False))) == sorted(expected)
    times = results.responses["SubmitTime"] - results.responses["AcceptTime"]
    assert np.allclose(times.dt.total_seconds(), frame["WorkTimeInSeconds"].astype(float))


def test_turkles_export_is_read_as_an_mturk_dialect(tmp_path):
    cfg = _study(tmp_path)
    frame, _ = simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=paper_means()))
    turkle = frame.drop(columns=["AssignmentStatus"])
    export = get_platform("mturk").read_results(res.write_csv(tmp_path / "turkle.csv", turkle))
    assert set(export.frame["AssignmentStatus"]) == {"Submitted"}
    assert export.notes and "as Turkle's export" in export.notes[0]


PROLIFIC = (
    "platform: prolific\nprolific: {completion_code: C0DE42, turkle_url: 'https://turkle.lab.example.org/'}\n"
)


def test_prolific_task_file_is_the_mturk_layout_with_the_prolific_fields_and_the_completion_url(tmp_path):
    cfg = _study(tmp_path, PROLIFIC)
    prolific, mturk = get_platform("prolific"), get_platform("mturk")
    files = prolific.task_files(cfg, "main")
    assert list(files) == ["prolific_layout_main.html"] == [prolific.layout_file("main")]
    layout = files["prolific_layout_main.html"]
    # the same survey (gating, screening, items) as MTurk's layout, then Prolific's part
    assert layout.startswith(mturk.task_files(cfg, "main")["hit_layout_main.html"])
    for name in ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID"):
        assert f'<input type="hidden" name="{name}"' in layout
    assert "https://app.prolific.com/submissions/complete?cc=C0DE42" in layout
    assert cfg.prolific.turkle_url == "https://turkle.lab.example.org"
    # Turkle fills ${name} from the batch row: Prolific's part adds none
    assert prolific.participant_variables(cfg, "main") == mturk.participant_variables(cfg, "main")


def test_prolific_without_a_completion_code_is_an_input_error_at_its_field(tmp_path):
    cfg = _study(tmp_path, "platform: prolific\n")
    with pytest.raises(InputError) as err:
        get_platform("prolific").task_files(cfg, "main")
    assert err.value.problems[0].field == "prolific.completion_code"


def test_prolific_results_take_the_prolific_id_as_the_participant_and_lists_read_back(tmp_path):
    cfg = _study(tmp_path, PROLIFIC)
    prolific = get_platform("prolific")
    frame, _ = simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=paper_means()))
    assert "Answer.PROLIFIC_PID" in frame.columns
    frame["Answer.PROLIFIC_PID"] = [f"5f{i:022x}" for i in range(len(frame))]
    path = res.write_csv(tmp_path / "prolific_results_main.csv", frame.drop(columns=["AssignmentStatus"]))
    results = res.load_results(path, cfg, design(), "main")
    assert list(results.responses["WorkerId"]) == list(frame["Answer.PROLIFIC_PID"])
    assert prolific.read_worker_list(path) == list(dict.fromkeys(frame["Answer.PROLIFIC_PID"]))
    text = prolific.qualification_text(prolific.read_worker_list(path), "", 1)
    assert text.splitlines() == list(dict.fromkeys(frame["Answer.PROLIFIC_PID"]))
    plain = tmp_path / "ids.txt"
    plain.write_text(text)
    assert prolific.read_worker_list(plain) == text.split()
    # an MTurk export (no Prolific id) is said, at line 1
    mturk_path = res.write_csv(tmp_path / "mturk.csv", frame.drop(columns=["Answer.PROLIFIC_PID"]))
    with pytest.raises(InputError) as err:
        prolific.read_results(mturk_path)
    assert err.value.problems[0].line == 1 and "Answer.PROLIFIC_PID" in str(err.value)


def test_publish_and_collect_are_for_a_prolific_study(tmp_path):
    from typer.testing import CliRunner

    from rlfd_study.cli import app

    _study(tmp_path)
    for command in (["publish"], ["collect", "--out", str(tmp_path / "c")]):
        result = CliRunner().invoke(app, [command[0], str(tmp_path / "study.yaml"), *command[1:]])
        assert result.exit_code == 2 and "for platform: prolific" in result.output, result.output
