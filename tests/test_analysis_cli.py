"""``rlfd-study simulate-responses`` and ``rlfd-study analyze`` end to end (CliRunner)."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest
from analysis_design import design
from PIL import Image
from typer.testing import CliRunner

from rlfd_study.analysis import results as res
from rlfd_study.cli import app
from rlfd_study.csvfile import read_csv_records
from rlfd_study.study.manifest import write_manifest

MODES = ["N", "A", "I", "AI"]
SKILLS = ["boxing", "rowing", "swimming", "frisbee"]
runner = CliRunner()


@pytest.fixture()
def files(tmp_path: Path) -> dict[str, Path]:
    study = tmp_path / "study.yaml"
    study.write_text(
        "name: cli-test\nseed: 3\nskills:\n"
        + "".join(f"  {s}: {{clip: '13_{17 + i}'}}\n" for i, s in enumerate(SKILLS))
    )
    assignments = tmp_path / "assignments.csv"
    design().to_csv(assignments, index=False)
    return {"study": study, "assignments": assignments, "dir": tmp_path}


def invoke(*args) -> object:
    return runner.invoke(app, [str(a) for a in args])


def run_simulate(study, assignments, out, *extra):
    """``rlfd-study simulate-responses`` of these files."""
    return invoke("simulate-responses", "--study", study, "--assignments", assignments, "--out", out, *extra)


def run_analyze(results_csv, study, assignments, out, *extra):
    """``rlfd-study analyze`` of these files."""
    return invoke(
        "analyze", results_csv, "--study", study, "--assignments", assignments, "--out", out, *extra
    )


def simulate(files, phase="main", name="results.csv", *extra):
    """Simulated results of the fixture's study (must succeed), as a file in its folder."""
    out = files["dir"] / name
    result = run_simulate(files["study"], files["assignments"], out, "--phase", phase, *extra)
    assert result.exit_code == 0, result.output
    return out


def analyze(files, results_csv, out="report", *extra):
    return run_analyze(results_csv, files["study"], files["assignments"], files["dir"] / out, *extra)


def test_main_study_end_to_end(files):
    results_csv = simulate(files)
    planted = pd.read_csv(results_csv.with_name("results.planted.csv"))
    assert len(planted) == 10 and (planted["kind"] == "screening").sum() == 2
    result = analyze(files, results_csv)
    assert result.exit_code == 0, result.output
    assert "48 responses analysed, 10 excluded" in result.output
    out = files["dir"] / "report"
    anova = pd.read_csv(out / "anova.csv")
    assert list(anova.columns) == [
        "measure",
        "F",
        "df1",
        "df2",
        "p",
        "eta2",
        "eta2_kind",
        "sphericity_W",
        "sphericity_p",
        "gg_epsilon",
        "p_gg",
    ]
    assert anova["measure"].tolist() == [
        "engagement",
        "acceptability",
        "capability",
        "expectation",
        "appropriateness",
        "attention_check",
        "imitation_check",
    ]
    assert set(anova["eta2_kind"]) == {"partial"}
    assert (anova[["df1", "df2"]].to_numpy() == [3, 141]).all()
    post = pd.read_csv(out / "posthoc.csv")
    assert list(post.columns) == ["measure", "mode_a", "mode_b", "t", "df", "p_unc", "p_bonf", "mean_diff"]
    assert len(post) == 7 * 6
    desc = pd.read_csv(out / "descriptives.csv")
    assert list(desc.columns) == ["measure", "mode", "mean", "sd", "n"]
    assert (desc["n"] == 48).all()
    excl = pd.read_csv(out / "exclusions.csv")
    assert set(excl["AssignmentId"]) == set(planted["AssignmentId"])
    report = (out / "report.md").read_text()
    eng = anova.set_index("measure").loc["engagement"]
    assert f"F(3, 141) = {eng['F']:.2f}, p < .001, η² = {eng['eta2']:.2f}".replace("0.", ".") in report
    assert "p < .01" not in report
    row = desc[(desc["measure"] == "engagement") & (desc["mode"] == "AI")].iloc[0]
    assert f"AI-mode (M = {row['mean']:.2f}, SD = {row['sd']:.2f})" in report
    assert "The manipulation check shows that the manipulation is effective" in report
    assert "Bonferroni" in report and "AI-mode is rated significantly higher than N-mode" in report
    for name in ["means_engagement.png", "distribution_engagement.png", "means_all.png"]:
        assert f"]({name})" in report
        with Image.open(out / name) as im:
            assert im.format == "PNG" and im.width > 300 and im.height > 200
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))


def test_pilot_end_to_end(files):
    results_csv = simulate(files, "pilot", "pilot.csv")
    result = analyze(files, results_csv, "pilot_report", "--phase", "pilot")
    assert result.exit_code == 0, result.output
    out = files["dir"] / "pilot_report"
    assert "F(2, 58) = " in (out / "report.md").read_text()
    assert "1.0 s delay is rated significantly higher than 0.5 s delay" in (out / "report.md").read_text()
    post = pd.read_csv(out / "posthoc.csv")
    assert list(post.columns)[:3] == ["measure", "delay_s_a", "delay_s_b"]
    assert pd.read_csv(out / "descriptives.csv")["delay_s"].tolist() == [0.5, 1.0, 2.0]
    hyp = pd.read_csv(out / "hypotheses.csv")
    assert hyp["hypothesis"].tolist() == ["P1"] and hyp["contrasts"].iloc[0] == "1 s > 0.5 s; 1 s > 2 s"
    # the phase is inferred when --phase is left out
    again = analyze(files, results_csv, "pilot_again")
    assert again.exit_code == 0 and "\npilot: 30 responses" in again.output


def test_simulate_is_reproducible(files):
    a = simulate(files, name="a.csv").read_bytes()
    b = simulate(files, name="b.csv").read_bytes()
    assert a == b
    assert simulate(files, "main", "c.csv", "--seed", "99").read_bytes() != a


def _bad(files, edit, tmp_name="bad.csv"):
    frame, _ = read_csv_records(simulate(files))
    frame = edit(frame.copy())
    path = files["dir"] / tmp_name
    frame.to_csv(path, index=False)
    return analyze(files, path, "bad_out")


def _assert_clean_error(result, *needles):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    for needle in needles:
        assert needle in result.output, result.output


def test_missing_answer_columns(files):
    result = _bad(files, lambda f: f.drop(columns=["Answer.s2_engagement", "Answer.s4_capability"]))
    _assert_clean_error(result, "missing answer columns", "Answer.s2_engagement", "Answer.s4_capability")


def test_results_without_screening_answers(files):
    result = _bad(files, lambda f: f.drop(columns=["Answer.screen_taught_robot", "Answer.screen_took_pilot"]))
    _assert_clean_error(result, "no answers to the screening questions", "screening: []")


def test_missing_standard_columns(files):
    result = _bad(files, lambda f: f.drop(columns=["WorkerId"]))
    _assert_clean_error(result, "missing columns ['WorkerId']", "bad.csv:1")


def test_answer_outside_the_scale(files):
    def edit(f):
        f.loc[3, "Answer.s2_engagement"] = "8"
        f.loc[7, "Answer.s1_acceptability"] = "4.5"
        return f

    result = _bad(files, edit)
    _assert_clean_error(
        result,
        "bad.csv:5: Answer.s2_engagement: expected one of the ASCII digits 1 to 7, got '8'",
        "bad.csv:9: Answer.s1_acceptability",
        "'4.5'",
    )


@pytest.mark.parametrize("value", ["\u0665", "1e0", "7.0", "\uff15", "+5"])
def test_likert_answers_are_ascii_digits_only(files, value):
    def edit(f):
        f.loc[3, "Answer.s2_engagement"] = value
        return f

    _assert_clean_error(_bad(files, edit), "bad.csv:5: Answer.s2_engagement", repr(value))


def test_unknown_status_and_submit_before_accept(files):
    def edit(f):
        f.loc[1, "AssignmentStatus"] = "Pending"
        f.loc[4, "SubmitTime"], f.loc[4, "AcceptTime"] = f.loc[4, "AcceptTime"], f.loc[4, "SubmitTime"]
        return f

    _assert_clean_error(
        _bad(files, edit),
        "bad.csv:3: AssignmentStatus: unknown AssignmentStatus 'Pending'",
        "bad.csv:6: SubmitTime",
        "is before AcceptTime",
    )


def test_participant_unknown_to_the_assignments(files):
    def edit(f):
        f.loc[2, "Input.participant_id"] = "M999"
        return f

    result = _bad(files, edit)
    _assert_clean_error(
        result, "bad.csv:4: Input.participant_id: participant 'M999' is not in the main assignments"
    )


def test_results_of_another_design(files):
    def edit(f):
        f.loc[0, "Input.video_url_1"] = "https://example.org/stimuli/zzz.mp4"
        return f

    _assert_clean_error(_bad(files, edit), "Input.video_url_1", "is not stimulus")


def test_bad_options_and_files(files):
    results_csv = simulate(files)
    _assert_clean_error(
        analyze(files, results_csv, "o", "--phase", "final"), "'final' is not one of 'pilot', 'main'"
    )
    _assert_clean_error(analyze(files, files["dir"] / "nope.csv", "o"), "cannot read the file")
    bad_assign = files["dir"] / "bad_assign.csv"
    bad_assign.write_text("participant_id,phase,session\nM001,main,1\n")
    result = run_analyze(results_csv, files["study"], bad_assign, files["dir"] / "o")
    _assert_clean_error(result, "missing columns", "stimulus_id")
    means = files["dir"] / "means.yaml"
    means.write_text("main:\n  items:\n    engagement:\n      levels: {N: {mean: 2, sd: 1}}\n")
    result = run_simulate(files["study"], files["assignments"], files["dir"] / "x.csv", "--means", means)
    _assert_clean_error(result, "means.yaml", "engagement")


def test_reader_never_crashes_on_odd_cells(files):
    """Whatever lands in an answer or time cell: a Results or an InputError, nothing else."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from rlfd_study.errors import InputError
    from rlfd_study.study.config import load_study

    cfg = load_study(files["study"])
    assignments = res.read_assignments(files["assignments"])
    frame, _ = read_csv_records(simulate(files, "pilot", "pilot.csv"))
    path = files["dir"] / "odd.csv"
    cells = st.one_of(
        st.text(max_size=12), st.sampled_from(["7", "0", "-1", "3.0", "1e400", "nan", "{}", " 4 "])
    )

    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(answer=cells, submit=st.one_of(st.text(max_size=30), st.just("Mon Mar 04 09:12:00 PST 2024")))
    def check(answer, submit):
        odd = frame.copy()
        odd.loc[1, "Answer.s2_learning"] = answer
        odd.loc[2, "SubmitTime"] = submit
        odd.to_csv(path, index=False)
        try:
            loaded = res.load_results(path, cfg, assignments, "pilot")
        except InputError as exc:
            # edited row 1 or 2 (line 3 or 4; line breaks in row 1's answer move row 2 down)
            breaks = len(re.findall(r"\r\n|\r|\n", answer))
            assert exc.file == str(path) and exc.line in (3, 4 + breaks)
            return
        r = loaded.ratings
        rating = r.loc[(r["session"] == 2) & (r["AssignmentId"] == odd.loc[1, "AssignmentId"]), "rating"]
        assert len(rating) == 1
        assert rating.isna().all() or rating.isin(range(1, 8)).all()

    check()


def test_outputs_are_readable_by_others(files):
    """The atomic writer's temporary file is private (mkstemp); the renamed outputs are not."""
    results_csv = simulate(files)
    assert analyze(files, results_csv).exit_code == 0
    for path in [results_csv, *(files["dir"] / "report").iterdir()]:
        assert path.stat().st_mode & 0o777 == 0o644, path


def _with_design(files, edit):
    """Analyse good results against an edited assignments.csv."""
    results_csv = simulate(files)
    table = edit(design())
    edited = files["dir"] / "edited_assignments.csv"
    table.to_csv(edited, index=False)
    return run_analyze(results_csv, files["study"], edited, files["dir"] / "o")


def test_assignments_where_a_participant_sees_a_mode_twice(files):
    def edit(t):
        m001 = t["participant_id"] == "M001"
        t.loc[m001 & (t["session"] == 2), "mode"] = t.loc[m001 & (t["session"] == 1), "mode"].iloc[0]
        return t

    _assert_clean_error(_with_design(files, edit), "participant 'M001' sees a mode twice")


def test_assignments_with_a_session_outside_1_to_k(files):
    def edit(t):
        t.loc[(t["participant_id"] == "M001") & (t["session"] == 4), "session"] = 0
        return t

    _assert_clean_error(
        _with_design(files, edit), "participant 'M001' has sessions [0, 1, 2, 3]", "expected 1 to 4"
    )


def test_assignment_ids_with_spaces_around_them(files):
    """Cells are compared stripped everywhere, so QC still finds the planted rows."""
    results_csv = simulate(files)
    frame = pd.read_csv(results_csv, dtype=str, keep_default_na=False)
    frame["AssignmentId"] = " " + frame["AssignmentId"] + " "
    spaced = files["dir"] / "spaced.csv"
    frame.to_csv(spaced, index=False)
    result = analyze(files, spaced)
    assert result.exit_code == 0, result.output
    assert "48 responses analysed, 10 excluded" in result.output


# ------------------------------------------------------------ screening, worker lists, checks (#14, #15)


def test_screened_out_participants_are_excluded_with_the_criterion(files):
    results_csv = simulate(files)
    planted = pd.read_csv(results_csv.with_name("results.planted.csv"))
    screened = planted[planted["kind"] == "screening"]
    assert analyze(files, results_csv).exit_code == 0
    excl = pd.read_csv(files["dir"] / "report" / "exclusions.csv")
    got = excl[excl["reason"] == "screening"]
    assert set(got["AssignmentId"]) == set(screened["AssignmentId"])
    # each planted response breaks exactly its own rule, nothing else
    assert excl.groupby("AssignmentId")["reason"].count().eq(1).all()
    assert (
        got["detail"]
        .str.contains("no prior experience of teaching robots|did not take part in the preliminary")
        .all()
    )


def test_exclude_workers_from_the_pilot_results_and_a_text_file(files):
    pilot_csv = simulate(files, "pilot", "pilot_results.csv")
    pilot_worker = pd.read_csv(pilot_csv, dtype=str)["WorkerId"].iloc[0]
    main = pd.read_csv(simulate(files), dtype=str, keep_default_na=False)
    planted = pd.read_csv(files["dir"] / "results.planted.csv")
    honest = main.index[~main["AssignmentId"].isin(planted["AssignmentId"])]
    main.loc[honest[0], "WorkerId"] = pilot_worker
    main.loc[honest[1], "WorkerId"] = "A2TEXTLISTED"
    mixed = files["dir"] / "main_results.csv"
    main.to_csv(mixed, index=False)
    listed = files["dir"] / "blocked.txt"
    listed.write_text("# workers of an earlier lab study\nA2TEXTLISTED\n\n")
    result = analyze(files, mixed, "report", "--exclude-workers", pilot_csv, "--exclude-workers", listed)
    assert result.exit_code == 0, result.output
    assert "46 responses analysed, 12 excluded" in result.output
    excl = pd.read_csv(files["dir"] / "report" / "exclusions.csv")
    rows = excl[excl["reason"] == "excluded_worker"].set_index("WorkerId")["detail"]
    assert rows[pilot_worker] == f"worker {pilot_worker} is listed in pilot_results.csv"
    assert rows["A2TEXTLISTED"] == "worker A2TEXTLISTED is listed in blocked.txt"
    assert "`pilot_results.csv`" in (files["dir"] / "report" / "report.md").read_text()
    bad = files["dir"] / "bad.txt"
    bad.write_text("A1 GOOD\n")
    _assert_clean_error(
        analyze(files, mixed, "r2", "--exclude-workers", bad), "bad.txt:1", "expected a WorkerId"
    )


def test_a_response_with_no_worker_or_assignment_id_is_excluded_and_a_lower_case_list_matches(files):
    main = pd.read_csv(simulate(files), dtype=str, keep_default_na=False)
    planted = pd.read_csv(files["dir"] / "results.planted.csv")
    honest = main.index[~main["AssignmentId"].isin(planted["AssignmentId"])]
    no_worker, no_assignment, both = honest[0], honest[1], honest[2]
    worker_again = main.loc[no_worker, "WorkerId"]
    main.loc[no_worker, "WorkerId"] = ""
    main.loc[no_assignment, "AssignmentId"] = " "
    main.loc[both, ["WorkerId", "AssignmentId"]] = ""
    listed_worker = main.loc[honest[3], "WorkerId"]
    odd = files["dir"] / "odd.csv"
    main.to_csv(odd, index=False)
    listed = files["dir"] / "blocked.txt"
    listed.write_text(f"{listed_worker.lower()}\nA9NEVERTOOKPART\n")
    result = analyze(files, odd, "report", "--exclude-workers", listed)
    assert result.exit_code == 0, result.output
    assert "44 responses analysed, 14 excluded" in result.output  # 10 planted + 3 without identity + 1 listed
    assert (
        "--exclude-workers (blocked.txt): 1 of the 2 listed workers answered this batch (1 of them listed "
        "in another case" in result.output
    )
    excl = pd.read_csv(files["dir"] / "report" / "exclusions.csv", dtype=str, keep_default_na=False)
    lines = {int(i) + 2 for i in (no_worker, no_assignment, both)}  # header is line 1
    none = excl[excl["reason"] == "no_identity"]
    assert {int(v) for v in none["line"]} == lines
    detail = dict(zip(none["line"].astype(int), none["detail"]))
    assert detail[no_worker + 2] == "the response has no WorkerId: it cannot be told apart from another"
    assert detail[both + 2].startswith("the response has no WorkerId and no AssignmentId")
    assert set(none["AssignmentId"]) >= {f"(no AssignmentId, line {no_assignment + 2})"}
    assert worker_again not in set(excl[excl["reason"] == "duplicate_worker"]["WorkerId"])
    rows = excl[excl["reason"] == "excluded_worker"]
    assert list(rows["WorkerId"]) == [listed_worker] and "blocked.txt" in rows["detail"].iloc[0]


def test_qualify_workers_writes_the_requester_upload_csv(files):
    pilot_csv = simulate(files, "pilot", "pilot_results.csv")
    out = files["dir"] / "workers.csv"
    result = invoke("qualify-workers", pilot_csv, "--qualification", "rlfd pilot participant", "--out", out)
    assert result.exit_code == 0, result.output
    upload = pd.read_csv(out, dtype=str)
    assert list(upload.columns) == ["Worker ID", "UPDATE-rlfd pilot participant"]
    workers = pd.read_csv(pilot_csv, dtype=str)["WorkerId"]
    assert list(upload["Worker ID"]) == list(dict.fromkeys(workers)) and set(upload.iloc[:, 1]) == {"1"}
    _assert_clean_error(
        invoke("qualify-workers", pilot_csv, "--qualification", "a,b", "--out", out), "--qualification"
    )


def test_a_participant_answered_by_two_workers_counts_once(files):
    main = pd.read_csv(simulate(files), dtype=str, keep_default_na=False)
    planted = pd.read_csv(files["dir"] / "results.planted.csv")
    honest = main[~main["AssignmentId"].isin(planted["AssignmentId"])]
    second = honest.iloc[[5]].copy()
    second["AssignmentId"], second["WorkerId"] = "A3SECONDASSIGNMENT", "A9OTHERWORKER"
    second["AcceptTime"] = second["SubmitTime"]  # accepted when the first was submitted: later
    twice = files["dir"] / "twice.csv"
    pd.concat([main, second]).to_csv(twice, index=False)
    result = analyze(files, twice)
    assert result.exit_code == 0, result.output
    assert "48 responses analysed, 11 excluded" in result.output
    excl = pd.read_csv(files["dir"] / "report" / "exclusions.csv")
    dup = excl[excl["reason"] == "duplicate_participant"]
    assert list(dup["AssignmentId"]) == ["A3SECONDASSIGNMENT"]
    pid = second["Input.participant_id"].iloc[0]
    assert (
        f"participant {pid} was already answered by worker {honest.iloc[5]['WorkerId']}"
        in dup["detail"].iloc[0]
    )
    assert "which is kept" in dup["detail"].iloc[0]


def test_implausible_ages_are_flagged(files):
    def edit(f):
        f.loc[2, "Answer.age"] = "500"
        f.loc[3, "Answer.age"] = "-3"
        return f

    frame, _ = read_csv_records(simulate(files))
    path = files["dir"] / "ages.csv"
    edit(frame.copy()).to_csv(path, index=False)
    result = analyze(files, path)
    assert result.exit_code == 0, result.output
    assert (
        "2 implausible ages" in result.output and "line 4: '500'" in result.output and "'-3'" in result.output
    )
    report = (files["dir"] / "report" / "report.md").read_text()
    assert "2 implausible ages" in report


def test_turkle_export_reads_like_mturk(files):
    """No AssignmentStatus column, integer ids: read, with one note."""
    frame, _ = read_csv_records(simulate(files))
    planted = pd.read_csv(files["dir"] / "results.planted.csv")
    frame = frame[~frame["AssignmentId"].isin(planted["AssignmentId"])].drop(columns=["AssignmentStatus"])
    frame["AssignmentId"] = [str(i) for i in range(1, len(frame) + 1)]
    frame["HITId"] = [str(i) for i in range(1, len(frame) + 1)]
    frame["WorkerId"] = [str(100 + i) for i in range(len(frame))]
    path = files["dir"] / "turkle.csv"
    frame.to_csv(path, index=False)
    result = analyze(files, path)
    assert result.exit_code == 0, result.output
    assert result.output.count("no AssignmentStatus column") == 1
    assert "48 responses analysed, 0 excluded" in result.output
    assert "SIMULATED" not in (files["dir"] / "report" / "report.md").read_text()


def test_wrong_phase_and_other_studies_are_said_in_one_line(files):
    pilot_csv = simulate(files, "pilot", "pilot.csv")
    result = analyze(files, pilot_csv, "o", "--phase", "main")
    _assert_clean_error(result, "this looks like the pilot's results", "drop --phase")
    assert result.output.count("\n") <= 2
    other = files["dir"] / "other.yaml"
    other.write_text(
        "name: other\nskills:\n"
        + "".join(f"  {s}: {{clip: '13_1{i}'}}\n" for i, s in enumerate(["a", "b", "c", "d"]))
        + "main: {skills: [a, b, c, d]}\npilot: {skills: [a]}\n"
    )
    result = run_analyze(simulate(files), other, files["assignments"], files["dir"] / "o")
    _assert_clean_error(result, "is not a main skill of this study", "'other'", "another study")


def test_unknown_mode_in_the_assignments_is_an_input_error(files):
    def edit(t):
        t.loc[0, "mode"] = "X"
        return t

    _assert_clean_error(_with_design(files, edit), "edited_assignments.csv:2: mode: unknown mode 'X'")


def test_assignments_cross_checked_against_stimuli_csv(files, manifest_row):
    results_csv = simulate(files)
    table = design().query("phase == 'main'")
    stim = table.drop_duplicates("stimulus_id")[["stimulus_id", "phase", "skill", "mode", "delay_s"]].copy()
    stim = stim.assign(file="videos/" + stim["stimulus_id"] + ".mp4", role="robot", clip="13_17", stand_in="")
    stim.loc[stim["skill"] == "rowing", "stand_in"] = "breast stroke (126_03) stands in for rowing"
    stim = pd.DataFrame(
        [manifest_row(r["stimulus_id"], **r) for r in stim.to_dict("records")]
    )  # the render's cells: any valid
    stimuli = files["dir"] / "stimuli.csv"
    write_manifest(stimuli, stim.to_dict("records"))
    result = analyze(files, results_csv)
    assert result.exit_code == 0, result.output
    report = (files["dir"] / "report" / "report.md").read_text()
    assert "Stand-in clips were used for rowing" in report and "126_03" in report
    swapped = stim.copy()
    first = swapped.index[0]
    swapped.loc[first, "mode"] = "AI" if swapped.loc[first, "mode"] != "AI" else "N"
    write_manifest(stimuli, swapped.to_dict("records"))
    _assert_clean_error(analyze(files, results_csv), "stimuli.csv", "no longer match")


def test_a_stimuli_csv_that_is_not_a_render_manifest_is_an_input_error(files):
    stimuli = files["dir"] / "stimuli.csv"
    stimuli.write_text("stimulus_id,phase,skill,mode,delay_s\nm_boxing,main,boxing,N,1.0\n")
    _assert_clean_error(analyze(files, simulate(files)), "stimuli.csv:1", "expected the header")


def test_report_banner_and_hypotheses(files):
    results_csv = simulate(files)
    assert analyze(files, results_csv).exit_code == 0
    out = files["dir"] / "report"
    report = (out / "report.md").read_text()
    assert report.splitlines()[2].startswith("> **SIMULATED DATA.**")
    hyp = pd.read_csv(out / "hypotheses.csv")
    assert list(hyp["hypothesis"]) == [
        "H1a",
        "H1b",
        "H1c",
        "H1d",
        "H1e",
        "H1f",
        "H2a",
        "H2b",
        "H2c",
        "H2d",
        "H2e",
        "H2f",
        "H3a",
        "H3b",
    ]
    assert set(hyp["verdict"]) <= {"supported", "partially supported", "not supported"}
    for h in hyp.itertuples():
        assert f"| {h.hypothesis} | {h.statement} |" in report and f"**{h.verdict}**" in report
    # the paper's means: cued > N holds for engagement
    assert hyp.set_index("hypothesis").loc["H1a", "verdict"] == "supported"
    # real (non-SIM) worker ids: no banner
    frame = pd.read_csv(results_csv, dtype=str, keep_default_na=False)
    frame["WorkerId"] = frame["WorkerId"].str.replace("SIM", "A1X", regex=False)
    real = files["dir"] / "real.csv"
    frame.to_csv(real, index=False)
    assert analyze(files, real, "real").exit_code == 0
    assert "SIMULATED" not in (files["dir"] / "real" / "report.md").read_text()
    # the same ratings drawn: only the mark across the simulated figures tells them apart
    for name in ("means_engagement.png", "distribution_engagement.png", "means_all.png"):
        assert (out / name).read_bytes() != (files["dir"] / "real" / name).read_bytes(), name


def test_simulated_figures_carry_the_mark():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from rlfd_study.analysis.report import mark_simulated

    fig = plt.figure()
    mark_simulated(fig)
    assert [t.get_text() for t in fig.texts] == ["SIMULATED DATA"]
    plt.close(fig)


def test_a_two_mode_study_names_what_it_cannot_test_in_one_line(tmp_path, monkeypatch):
    monkeypatch.setenv("RLFD_MOCAP_DIR", str(tmp_path / "no-clips"))
    study = tmp_path / "two.yaml"
    study.write_text(
        "name: two\nseed: 3\nskills:\n  boxing: {clip: '13_17'}\n  rowing: {clip: '79_95'}\n"
        "pilot: null\nmain: {modes: [N, AI], skills: [boxing, rowing], participants: 8}\n"
        f"output: {{dir: {tmp_path / 'out'}, stimuli_base_url: 'https://example.org/two/'}}\n"
    )
    for args in (("counterbalance", study), ("simulate-responses", study)):
        res = invoke(*args)
        assert res.exit_code == 0, res.output
    res = invoke("analyze", study, tmp_path / "out" / "simulated_results_main.csv")
    assert res.exit_code == 0, res.output
    assert "hypotheses: 14 not testable in this design (H1a, H1b" in res.output
    report = (tmp_path / "out" / "analysis" / "report.md").read_text()
    hypotheses = report.split("## Hypotheses")[1].split("## ")[0].strip()
    assert hypotheses == (
        "Not testable in this design: H1a, H1b, H1c, H1d, H1e, H1f, H2a, H2b, H2c, H2d, H2e, H2f, "
        "H3a, H3b (the design has no A-mode or I-mode)."
    )
    assert "[" not in hypotheses and "not tested" not in report


def test_another_studys_yaml_is_refused_by_its_stimulus_ids(tmp_path):
    """Same skills and modes, another seed: only the (salted) stimulus ids tell them apart."""
    skills = "".join(f"  {s}: {{file: x.bvh}}\n" for s in SKILLS)
    study = tmp_path / "study.yaml"
    study.write_text(
        f"name: ours\nseed: 3\nskills:\n{skills}pilot: null\nmain: {{participants: 8}}\n"
        "output: {dir: out}\n"
    )
    other = tmp_path / "other.yaml"
    other.write_text(study.read_text().replace("seed: 3", "seed: 4").replace("name: ours", "name: theirs"))
    assert invoke("counterbalance", study).exit_code == 0
    out = tmp_path / "out"
    assert (out / "blinding.secret").exists()
    results_csv = tmp_path / "results.csv"
    assert run_simulate(study, out / "assignments.csv", results_csv).exit_code == 0
    ok = run_analyze(results_csv, study, out / "assignments.csv", tmp_path / "a")
    assert (
        ok.exit_code == 0 and "blinding.secret" not in ok.output and "ids were not checked" not in ok.output
    ), ok.output
    bad = run_analyze(results_csv, other, out / "assignments.csv", tmp_path / "b")
    _assert_clean_error(bad, "other.yaml", "study 'theirs'", "belong to another study YAML")


def test_the_study_is_the_first_argument_as_everywhere_or_still_study(files):
    """``simulate-responses STUDY`` and ``analyze STUDY RESULTS`` read as ``--study STUDY`` does."""
    study, assignments, out = files["study"], files["assignments"], files["dir"]
    old = invoke("simulate-responses", "--study", study, "--assignments", assignments, "-o", out / "old.csv")
    new = invoke("simulate-responses", study, "--assignments", assignments, "-o", out / "new.csv")
    assert old.exit_code == 0 and new.exit_code == 0, (old.output, new.output)
    assert (out / "old.csv").read_bytes() == (out / "new.csv").read_bytes()
    reports = {}
    for name, args in {
        "option": (out / "new.csv", "--study", study),
        "first": (study, out / "new.csv"),
        "second": (out / "new.csv", study),  # the YAML is the study, whichever comes first
        "both": (study, out / "new.csv", "--study", study),
    }.items():
        res = invoke("analyze", *args, "--assignments", assignments, "--out", out / name)
        assert res.exit_code == 0, (name, res.output)
        reports[name] = (out / name / "report.md").read_text()
    assert len(set(reports.values())) == 1


def test_the_study_named_twice_or_not_at_all_is_one_line(files, tmp_path):
    study, results = files["study"], files["dir"] / "x.csv"
    other = tmp_path / "other.yaml"
    other.write_text(study.read_text())
    for args, needle in [
        (("analyze", results), "name the study YAML (usage: rlfd-study analyze STUDY RESULTS"),
        (("analyze", study), "is a study YAML; name the results file too"),
        (("analyze", results, results), "neither is a study YAML"),
        (("analyze", study, other), "both are a study YAML"),
        (("analyze", study, results, "--study", other), "two studies named"),
        (("simulate-responses",), "name the study YAML (usage: rlfd-study simulate-responses STUDY"),
        (("simulate-responses", study, "--study", other), "two studies named"),
    ]:
        res = invoke(*args)
        assert res.exit_code == 2 and needle in res.output and "Traceback" not in res.output, (
            args,
            res.output,
        )
