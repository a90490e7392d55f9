"""Synthetic MTurk results: the download format, the requested means, the paper's study."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from analysis_design import design

from rlfd_study.analysis import qc, simulate, stats
from rlfd_study.analysis import results as res
from rlfd_study.analysis.paper_means import paper_means
from rlfd_study.errors import InputError
from rlfd_study.platforms.mturk import results as mturk_results
from rlfd_study.study.config import load_study

MODES = ["N", "A", "I", "AI"]
SKILLS = ["boxing", "rowing", "swimming", "frisbee"]
FIVE = ["engagement", "acceptability", "capability", "expectation", "appropriateness"]
# Paper Section 4.3: every measure N < A < I < AI (appropriateness: N < A < AI reported).
PAPER_ORDER = {m: ["N", "A", "I", "AI"] for m in FIVE}


def study(tmp_path: Path, extra: str = "", seed: int = 7):
    path = tmp_path / "study.yaml"
    path.write_text(
        f"name: sim-test\nseed: {seed}\nskills:\n"
        + "".join(f"  {s}: {{clip: '13_{17 + i}'}}\n" for i, s in enumerate(SKILLS))
        + extra
    )
    return load_study(path)


def load(tmp_path: Path, cfg, frame: pd.DataFrame, phase="main", name="results.csv"):
    path = res.write_csv(tmp_path / name, frame)
    return res.load_results(path, cfg, design(), phase)


def analysed(r: res.Results, excluded: pd.DataFrame) -> pd.DataFrame:
    keep = qc.kept_assignments(r, excluded)
    return r.ratings[r.ratings["AssignmentId"].isin(keep)].rename(columns={"item": "measure"})


def test_download_format(tmp_path):
    cfg = study(tmp_path)
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means())
    )
    cols = list(frame.columns)
    assert cols[: len(mturk_results.STANDARD_COLUMNS)] == mturk_results.STANDARD_COLUMNS
    assert cols[-2:] == ["Approve", "Reject"]
    inputs = [c for c in cols if c.startswith("Input.")]
    from rlfd_study.platforms.mturk.question import batch_variables

    assert inputs == [f"Input.{c}" for c in batch_variables(cfg, "main")]  # the one batch builder
    answers = [c for c in cols if c.startswith("Answer.")]
    assert answers == sorted(answers)  # the requester site sorts the answer fields
    expected = {f"Answer.s{k}_{i.id}" for k in range(1, 5) for i in cfg.items("main")}
    assert expected | {
        "Answer.age",
        "Answer.gender",
        "Answer.participant_id",
        "Answer.screen_taught_robot",
        "Answer.screen_took_pilot",
    } == set(answers)
    likert = [f"Answer.s{k}_{i.id}" for k in range(1, 5) for i in cfg.items("main") if i.kind == "likert"]
    assert set(np.unique(frame[likert].to_numpy())) <= {str(v) for v in range(1, 8)}
    accept = frame["AcceptTime"].map(mturk_results.parse_mturk_time)
    submit = frame["SubmitTime"].map(mturk_results.parse_mturk_time)
    assert ((submit - accept).dt.total_seconds() == frame["WorkTimeInSeconds"].astype(float)).all()
    assert frame["AcceptTime"].str.fullmatch(r"\w{3} \w{3} \d{2} \d{2}:\d{2}:\d{2} P[SD]T \d{4}").all()
    assert frame["AssignmentId"].is_unique and len(frame) == 48 + len(planted)
    # marked as simulated: SIM ids, no believable batch id
    for column in ("WorkerId", "AssignmentId", "HITId", "HITTypeId"):
        assert frame[column].str.startswith("SIM").all(), column
    assert set(frame["RequesterAnnotation"]) == {simulate.SIM_ANNOTATION}
    assert not frame["RequesterAnnotation"].str.contains("BatchId").any()
    assert set(frame["AssignmentStatus"]) == {"Submitted", "Rejected"}
    # every participant of the design answers once honestly; the URLs name its stimuli
    honest = frame[~frame["AssignmentId"].isin(planted["AssignmentId"])]
    assert sorted(honest["Input.participant_id"]) == sorted(
        design().query("phase == 'main'")["participant_id"].unique()
    )
    d = design().query("phase == 'main'").set_index(["participant_id", "session"])["stimulus_id"]
    for _, row in honest.head(5).iterrows():
        assert (
            row["Input.video_url_2"]
            == f"{cfg.output.stimuli_base_url}{d[(row['Input.participant_id'], 2)]}.mp4"
        )
    reasons = honest[[c for c in answers if c.endswith("_reason")]].to_numpy().ravel()
    assert min(len(t) for t in reasons) >= cfg.survey.min_reason_chars


def test_deterministic_from_the_study_seed(tmp_path):
    cfg = study(tmp_path)
    a, pa = simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=paper_means()))
    b, pb = simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=paper_means()))
    pd.testing.assert_frame_equal(a, b)
    pd.testing.assert_frame_equal(pa, pb)
    c, _ = simulate.simulate_results(
        simulate.SimulationSpec(study(tmp_path, seed=8), design(), "main", means=paper_means())
    )
    assert not a["Answer.s1_engagement"].equals(c["Answer.s1_engagement"])


def test_latent_parameters_reproduce_the_moments():
    for mean, sd in [(2.53, 1.83), (1.88, 1.57), (6.17, 1.11), (4.0, 2.5), (5.93, 1.0)]:
        mu, sigma = simulate.latent_parameters(mean, sd)
        assert simulate.discrete_moments(mu, sigma) == pytest.approx((mean, sd), abs=1e-4)
    # clipping at 1 makes the latent mean of a low rating lower than the rating's mean
    assert simulate.latent_parameters(1.88, 1.57)[0] < 1.0


@pytest.mark.parametrize("seed", [7, 1, 2])
def test_paper_study_df_and_mode_order(tmp_path, seed):
    cfg = study(tmp_path, seed=seed)
    frame, _ = simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=paper_means()))
    r = load(tmp_path, cfg, frame)
    data = analysed(r, qc.exclusions(r, cfg.qc, cfg.survey))
    assert data["AssignmentId"].nunique() == 48
    aov = stats.anova_table(
        stats.LongTable(data[data["measure"].isin(FIVE)], "rating", "mode", "AssignmentId", levels=MODES)
    )
    assert set(aov["measure"]) == set(FIVE)
    assert (aov["df1"] == 3).all() and (aov["df2"] == 141).all()
    assert (aov["p"] < 0.01).all()
    desc = stats.descriptives_table(stats.LongTable(data, "rating", "mode", "AssignmentId", levels=MODES))
    for measure, order in PAPER_ORDER.items():
        means = desc[desc["measure"] == measure].set_index("mode")["mean"]
        assert list(means.loc[order].sort_values().index) == order, (measure, means.to_dict())


def test_simulated_moments_and_f_near_the_paper(tmp_path):
    cfg = study(tmp_path)
    spec = paper_means()["main"]["items"]
    frame, _ = simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=paper_means()))
    r = load(tmp_path, cfg, frame)
    data = analysed(r, qc.exclusions(r, cfg.qc, cfg.survey))
    desc = stats.descriptives_table(
        stats.LongTable(data, "rating", "mode", "AssignmentId", levels=MODES)
    ).set_index(["measure", "mode"])
    for item, entry in spec.items():
        for mode, target in entry["levels"].items():
            got = desc.loc[(item, mode)]
            assert got["mean"] == pytest.approx(target["mean"], abs=0.2), (item, mode)
            assert got["sd"] == pytest.approx(target["sd"], abs=0.3), (item, mode)
    aov = stats.anova_table(stats.LongTable(data, "rating", "mode", "AssignmentId", levels=MODES)).set_index(
        "measure"
    )
    for item in ["engagement", "acceptability", "capability", "expectation"]:
        # the random effect is calibrated from the paper's F; sampling leaves +-30 %
        assert aov.loc[item, "F"] == pytest.approx(spec[item]["F"], rel=0.3), item


def test_pilot_delays(tmp_path):
    cfg = study(tmp_path)
    frame, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "pilot", means=paper_means())
    )
    # one Likert item, no reasons, no checks: duplicates, rejections and a failed screening are planted
    assert set(planted["kind"]) == {"duplicate_worker", "rejected", "screening"}
    assert set(planted.loc[planted["kind"] == "screening", "detail"]) == {"screen_robot_experience = yes"}
    r = load(tmp_path, cfg, frame, "pilot")
    assert r.factor == "delay_s" and r.levels == [0.5, 1.0, 2.0]
    data = analysed(r, qc.exclusions(r, cfg.qc, cfg.survey))
    aov = stats.rm_anova(data, "rating", "delay_s", "AssignmentId").iloc[0]
    assert (aov["df1"], aov["df2"]) == (2, 58)
    means = stats.descriptives(data, "rating", "delay_s").set_index("delay_s")["mean"]
    assert means[1.0] > means[2.0] > means[0.5]  # 1.0 s best (paper Section 4.2)


def test_planted_kinds_follow_the_qc_config(tmp_path):
    cfg = study(tmp_path, "qc: {manipulation_checks: true, duplicate_workers: false}\n")
    _, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means(), bad_per_kind=3)
    )
    counts = planted["kind"].value_counts().to_dict()
    assert counts == {
        "straight_lining": 3,
        "short_reason": 3,
        "rejected": 3,
        "manipulation_check": 3,
        "screening": 3,
    }
    cfg = study(tmp_path, "qc: {screening: false}\n")
    _, planted = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means())
    )
    assert "screening" not in set(planted["kind"])


def test_batch_file_gives_the_input_columns(tmp_path):
    cfg = study(tmp_path)
    d = design().query("phase == 'main'")
    batch = d.pivot(index="participant_id", columns="session", values="stimulus_id")
    batch = pd.DataFrame(
        {
            "participant_id": batch.index,
            **{f"video_url_{k}": "https://cdn.example.com/v/" + batch[k] + ".mp4" for k in range(1, 5)},
        }
    )
    frame, _ = simulate.simulate_results(
        simulate.SimulationSpec(cfg, design(), "main", means=paper_means(), batch=batch)
    )
    assert frame["Input.video_url_1"].str.startswith("https://cdn.example.com/v/").all()
    with pytest.raises(InputError, match="not in the batch file"):
        simulate.simulate_results(
            simulate.SimulationSpec(cfg, design(), "main", means=paper_means(), batch=batch.iloc[1:])
        )


def test_means_file_problems(tmp_path):
    cfg = study(tmp_path)
    means = paper_means()
    del means["main"]["items"]["capability"]
    with pytest.raises(InputError, match="capability"):
        simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=means))
    means = paper_means()
    means["main"]["items"]["engagement"]["levels"]["N"] = {"mean": 9, "sd": 1}
    with pytest.raises(InputError, match="1..7"):
        simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=means))
    means = paper_means()
    del means["main"]["items"]["engagement"]["levels"]["AI"]
    with pytest.raises(InputError, match="AI"):
        simulate.simulate_results(simulate.SimulationSpec(cfg, design(), "main", means=means))


def test_paper_means_mark_their_assumptions():
    spec = paper_means()
    assumed = {
        (item, str(level))
        for phase in spec.values()
        for item, e in phase["items"].items()
        for level, v in e["levels"].items()
        if "assumed" in v
    }
    # the values Section 4.3 does not report
    assert {("attention_check", "I"), ("imitation_check", "A"), ("appropriateness", "I")} <= assumed
    assert {("learning", "0.5"), ("learning", "1.0"), ("learning", "2.0")} <= assumed
    assert spec["main"]["items"]["engagement"]["levels"]["A"] == {"mean": 5.53, "sd": 1.85}
