"""Quality control: each planted bad response is caught for its reason, nothing else is."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from analysis_design import design

from rlfd_study.analysis import qc, simulate
from rlfd_study.analysis import results as res
from rlfd_study.analysis.paper_means import paper_means
from rlfd_study.study.config import load_study

MODES = ["N", "A", "I", "AI"]
SKILLS = ["boxing", "rowing", "swimming", "frisbee"]


def study(tmp_path: Path, extra: str = ""):
    path = tmp_path / "study.yaml"
    path.write_text(
        "name: qc-test\nseed: 11\nskills:\n"
        + "".join(f"  {s}: {{clip: '13_{17 + i}'}}\n" for i, s in enumerate(SKILLS))
        + extra
    )
    return load_study(path)


def clear_checks() -> dict:
    """Paper means, but manipulation checks every honest worker passes (cued ~6.6)."""
    means = paper_means()
    for item, letter in (("attention_check", "A"), ("imitation_check", "I")):
        means["main"]["items"][item]["levels"] = {
            m: ({"mean": 6.6, "sd": 0.5} if letter in m else {"mean": 2.0, "sd": 1.0}) for m in MODES
        }
    return means


def mapped(tmp_path, cfg, frame, phase="main"):
    path = res.write_csv(tmp_path / f"{phase}.csv", frame)
    return res.load_results(path, cfg, design(), phase)


def by_reason(excluded: pd.DataFrame) -> dict[str, set[str]]:
    return {r: set(g["AssignmentId"]) for r, g in excluded.groupby("reason")}


def by_kind(planted: pd.DataFrame) -> dict[str, set[str]]:
    return {k: set(g["AssignmentId"]) for k, g in planted.groupby("kind")}


def test_every_planted_kind_is_caught_and_nothing_else(tmp_path):
    cfg = study(tmp_path, "qc: {manipulation_checks: true}\n")
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=clear_checks(), bad_per_kind=3)
    )
    assert set(planted["kind"]) == set(simulate.KINDS)
    r = mapped(tmp_path, cfg, frame)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    assert by_reason(excluded) == by_kind(planted)
    assert excluded["AssignmentId"].is_unique  # each planted row breaks exactly one rule
    kept = qc.kept_assignments(r, excluded)
    assert len(kept) == 48
    assert r.responses.set_index("AssignmentId").loc[kept, "participant_id"].is_unique


def test_default_config_plants_and_catches_the_five_default_kinds(tmp_path):
    cfg = study(tmp_path)
    assert cfg.qc.manipulation_checks is False
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means())
    )
    r = mapped(tmp_path, cfg, frame)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    assert set(excluded["reason"]) == {
        "rejected",
        "screening",
        "duplicate_worker",
        "straight_lining",
        "short_reason",
    }
    assert by_reason(excluded) == by_kind(planted)
    row = excluded[excluded["reason"] == "short_reason"].iloc[0]
    assert "characters (at least 15)" in row["detail"]
    # the line points at the record in the results file
    assert frame.iloc[row["line"] - 2]["AssignmentId"] == row["AssignmentId"]


def test_every_reason_that_applies_is_reported(tmp_path):
    cfg = study(tmp_path)
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means(), bad_per_kind=0)
    )
    assert planted.empty
    frame = frame.copy()
    likert = [f"Answer.s{k}_{i.id}" for k in range(1, 5) for i in cfg.items("main") if i.kind == "likert"]
    frame.loc[0, likert] = "4"
    frame.loc[0, "AssignmentStatus"] = "Rejected"
    frame.loc[0, "Answer.s3_expectation_reason"] = "   no idea    "  # 7 characters once stripped
    r = mapped(tmp_path, cfg, frame)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    assert excluded["reason"].tolist() == ["rejected", "straight_lining", "short_reason"]
    assert set(excluded["AssignmentId"]) == {frame.loc[0, "AssignmentId"]}
    assert "s3_expectation_reason has 7 characters" in excluded["detail"].iloc[2]


def test_duplicate_keeps_the_first_submission_not_the_first_line(tmp_path):
    cfg = study(tmp_path)
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(
            cfg, design(), "main", means=paper_means(), kinds=["duplicate_worker"], bad_per_kind=1
        )
    )
    dup = planted.iloc[0]
    both = frame[frame["WorkerId"] == dup["WorkerId"]]
    assert len(both) == 2
    # put the later submission at the top of the file
    frame = pd.concat(
        [
            frame[frame["AssignmentId"] == dup["AssignmentId"]],
            frame[frame["AssignmentId"] != dup["AssignmentId"]],
        ],
        ignore_index=True,
    )
    r = mapped(tmp_path, cfg, frame)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    assert excluded["AssignmentId"].tolist() == [dup["AssignmentId"]]
    assert excluded["reason"].tolist() == ["duplicate_worker"]


def test_manipulation_rule_on_the_paper_means(tmp_path):
    """Cued sessions (A, AI for attention; I, AI for imitation) must rate the check above 4."""
    cfg = study(tmp_path, "qc: {manipulation_checks: true}\n")
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means(), kinds=[])
    )
    r = mapped(tmp_path, cfg, frame)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    ratings = r.ratings
    cued = ((ratings["item"] == "attention_check") & ratings["mode"].isin(["A", "AI"])) | (
        (ratings["item"] == "imitation_check") & ratings["mode"].isin(["I", "AI"])
    )
    failing = set(ratings.loc[cued & (ratings["rating"] <= 4), "AssignmentId"])
    assert failing  # the paper's check means are not far above 4: honest workers fail too
    assert set(excluded.loc[excluded["reason"] == "manipulation_check", "AssignmentId"]) == failing
    # an uncued low rating is fine
    uncued_low = set(
        ratings.loc[~cued & ratings["item"].str.endswith("_check") & (ratings["rating"] <= 2), "AssignmentId"]
    )
    assert uncued_low - failing


def test_rules_can_be_switched_off_and_limits_set(tmp_path):
    cfg = study(
        tmp_path, "qc: {rejected_assignments: false, straight_lining: false, duplicate_workers: false}\n"
    )
    frame, _ = simulate.simulate_results(
        simulate.SimulationSpec(
            cfg,
            design(),
            "main",
            means=paper_means(),
            kinds=["rejected", "straight_lining", "duplicate_worker"],
        )
    )
    r = mapped(tmp_path, cfg, frame)
    # with those rules off, the planted second assignments of a participant still count once
    extra = qc.exclusions(r, cfg.qc, cfg.survey)
    assert set(extra["reason"]) == {"duplicate_participant"} and len(extra) == len(frame) - 48
    assert (extra["detail"].str.contains("which is kept")).all()
    cfg = cfg.model_copy(update={"qc": cfg.qc.model_copy(update={"duplicate_participants": False})})
    assert qc.exclusions(r, cfg.qc, cfg.survey).empty
    strict = cfg.qc.model_copy(update={"min_reason_chars": 500})
    excluded = qc.exclusions(r, strict, cfg.survey)
    assert set(excluded["reason"]) == {"short_reason"} and len(excluded) == len(frame)


def test_unanswered_likert_item_is_incomplete(tmp_path):
    cfg = study(tmp_path)
    frame, _ = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means(), kinds=[])
    )
    frame = frame.copy()
    frame.loc[5, "Answer.s2_capability"] = ""
    r = mapped(tmp_path, cfg, frame)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    assert excluded[["reason", "detail"]].values.tolist() == [["incomplete", "unanswered: s2_capability"]]


def test_pilot_equal_ratings_are_not_straight_lining(tmp_path):
    cfg = study(tmp_path)
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "pilot", means=paper_means())
    )
    frame = frame.copy()
    honest = frame.index[~frame["AssignmentId"].isin(planted["AssignmentId"])][0]
    frame.loc[honest, ["Answer.s1_learning", "Answer.s2_learning", "Answer.s3_learning"]] = "5"
    r = mapped(tmp_path, cfg, frame, "pilot")
    assert not qc.straight_lining_applies(r)
    excluded = qc.exclusions(r, cfg.qc, cfg.survey)
    assert by_reason(excluded) == by_kind(planted)
    assert frame.loc[honest, "AssignmentId"] not in set(excluded["AssignmentId"])


def test_crowd_html_radio_columns_are_read(tmp_path):
    """crowd-radio-group answers arrive as Answer.<name>.<value> = true/false."""
    cfg = study(tmp_path)
    frame, _ = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "pilot", means=paper_means(), kinds=[])
    )
    wide = frame.copy()
    for k in (1, 2, 3):
        col = f"Answer.s{k}_learning"
        for v in range(1, 8):
            wide[f"{col}.{v}"] = (frame[col] == str(v)).map({True: "true", False: "false"})
        wide = wide.drop(columns=col)
    a = mapped(tmp_path, cfg, frame, "pilot").ratings
    b = mapped(tmp_path / "wide", cfg, wide, "pilot").ratings
    pd.testing.assert_frame_equal(a, b)
