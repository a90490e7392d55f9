"""Prolific through a Turkle server the lab hosts, end to end and offline.

Turkle (from PyPI, its own sqlite database in tmp, the project's middleware in its settings as
the README's local_settings.py line adds it) runs on 127.0.0.1; ``rlfd-study publish`` creates
the project and the batch through its REST API (twice: no second batch); four participants in
Debian's chromium open the printed study URL with made-up Prolific ids, watch the coach then
the robot in every session, answer everything, submit and land on a local stand-in for
Prolific's completion URL with the study's code; ``collect`` downloads the results and
``analyze`` reads them. A fifth arrival with an id that already submitted gets a page that
says so and no sequence; a phone-width viewport gets the device message and cannot
submit. About 2-3 minutes on two shared cores.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
from test_turkle_roundtrip import SKILLS, Turkle, analyze_export, answer_everything, tiny_mp4
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.survey.preview import LocalServer

pytestmark = [pytest.mark.browser, pytest.mark.timeout(600)]
pytest.importorskip("turkle", reason="Turkle is in the dev extra (pip install -e '.[dev]')")

CODE = "C0DE4TEST"
#: what the README tells a lab to add to Turkle's local_settings.py
MIDDLEWARE_LINE = 'MIDDLEWARE = (*MIDDLEWARE, "rlfd_study.platforms.turkle_prolific.ProlificMiddleware")\n'
#: the layout is above Turkle's default 64 KB; the README says to raise it
LOCAL_SETTINGS = MIDDLEWARE_LINE + "TURKLE_TEMPLATE_LIMIT = 256\n"
#: a phone's viewport (CSS pixels)
PHONE = {"width": 390, "height": 844}
PIDS = [f"5f{n:022x}" for n in (0xA1, 0xB2, 0xC3, 0xD4)]


def _study(tmp: Path, static_url: str, turkle_url: str) -> Path:
    skills = "\n".join(f"  {s}: {{file: x.bvh}}" for s in SKILLS)
    path = tmp / "study.yaml"
    path.write_text(
        f"name: prolific-e2e\nseed: 7\nskills:\n{skills}\npilot: null\nmain: {{participants: 8}}\n"
        f'output: {{dir: out, stimuli_base_url: "{static_url}/stimuli/"}}\n'
        "platform: prolific\n"
        f'prolific: {{completion_code: {CODE}, turkle_url: "{turkle_url}", completion_url: "{static_url}/complete"}}\n',
        encoding="utf-8",
    )
    return path


def _serve_stimuli(static: LocalServer, tmp: Path, batch: pd.DataFrame) -> None:
    from PIL import Image

    robot, coach, poster = tmp / "robot.mp4", tmp / "coach.mp4", tmp / "poster.png"
    tiny_mp4(robot, 40)
    tiny_mp4(coach, 160)
    Image.new("RGB", (64, 64), (90, 120, 200)).save(poster)
    for column in batch.columns[1:]:
        for url in batch[column]:
            static.files[url[len(static.url) :]] = (
                poster if url.endswith(".png") else coach if "instructor" in column else robot
            )


def _arrive(browser: Any, study_url: str, pid: str, viewport: dict) -> Any:
    context = browser.new_context(viewport=viewport)
    page = context.new_page()
    page.set_default_timeout(20000)
    url = (
        study_url.replace("{{%PROLIFIC_PID%}}", pid)
        .replace("{{%STUDY_ID%}}", "study0001")
        .replace("{{%SESSION_ID%}}", f"session-{pid[-4:]}")
    )
    page.goto(url)
    return context, page


def test_prolific_participants_through_turkle(tmp_path: Path, chromium_path: str) -> None:
    from playwright.sync_api import sync_playwright

    runner = CliRunner()
    server = Turkle(tmp_path, LOCAL_SETTINGS)
    env = {"TURKLE_TOKEN": server.token}
    try:
        with LocalServer() as static:
            static.add_page("/complete", "<!DOCTYPE html><title>Prolific</title><h1>Study complete</h1>")
            study = _study(tmp_path, static.url, server.url)
            out = tmp_path / "out"
            for args in (["counterbalance", str(study)], ["survey", str(study)]):
                result = runner.invoke(app, args)
                assert result.exit_code == 0, result.output
            batch = pd.read_csv(out / "prolific_batch_main.csv", dtype=str)
            _serve_stimuli(static, tmp_path, batch)
            # without the token in the environment nothing is sent
            result = runner.invoke(app, ["publish", str(study), "--phase", "main"], env={"TURKLE_TOKEN": ""})
            assert result.exit_code == 2 and "TURKLE_TOKEN" in result.output
            result = runner.invoke(app, ["publish", str(study), "--phase", "main"], env=env)
            assert result.exit_code == 0, result.output
            assert server.token not in result.output
            study_url = re.search(r"^study URL: (\S+)$", result.output, re.M).group(1)
            assert study_url.endswith(
                "/accept_next_task/?PROLIFIC_PID={{%PROLIFIC_PID%}}&STUDY_ID={{%STUDY_ID%}}&SESSION_ID={{%SESSION_ID%}}"
            )
            assert f"completion code: {CODE}" in result.output and "places: 8" in result.output
            fields = json.loads((out / "prolific_study_main.json").read_text())
            assert fields["external_study_url"] == study_url and fields["total_available_places"] == 8
            assert fields["completion_code"] == CODE
            assert server.token not in (out / "prolific_study_main.json").read_text()
            # publishing again updates the project and keeps the one batch
            again = runner.invoke(app, ["publish", str(study), "--phase", "main"], env=env)
            assert again.exit_code == 0 and "kept batch" in again.output, again.output
            assert re.search(r"^study URL: (\S+)$", again.output, re.M).group(1) == study_url
            batches = json.loads(server.api("GET", "/api/batches/"))
            assert len(batches) == 1

            given: dict[str, dict[str, str]] = {}
            with sync_playwright() as pw:
                browser = pw.chromium.launch(
                    executable_path=chromium_path,
                    args=["--no-sandbox", "--autoplay-policy=no-user-gesture-required"],
                )
                try:
                    for i, pid in enumerate(PIDS):
                        context, page = _arrive(browser, study_url, pid, {"width": 1280, "height": 900})
                        assert "/task/" in page.url, (page.url, page.locator("body").inner_text()[:1500])
                        frame = page.wait_for_selector(
                            "#task_assignment_iframe", state="attached"
                        ).content_frame()
                        given[pid] = answer_everything(frame, pid, seed=i)
                        assert frame.input_value("#rlfd-prolific-pid") == pid
                        frame.click("#submitButton")
                        page.wait_for_url(f"{static.url}/complete?cc={CODE}")
                        assert "Study complete" in page.content()
                        context.close()
                    # a fifth arrival with an id that already submitted: a clear page, no sequence
                    context, page = _arrive(browser, study_url, PIDS[1], {"width": 1280, "height": 900})
                    assert "/task/" not in page.url
                    assert "already taken part" in page.locator("h1").inner_text()
                    assert PIDS[1] in page.locator("body").inner_text()
                    context.close()
                    # a phone: the page asks for a computer, shows no questions and cannot submit
                    context, page = _arrive(browser, study_url, "5f0000000000000000phone1", PHONE)
                    frame = page.wait_for_selector(
                        "#task_assignment_iframe", state="attached"
                    ).content_frame()
                    frame.wait_for_selector("#rlfd-device", state="visible")
                    assert "use a computer" in frame.locator("#rlfd-device").inner_text()
                    assert (
                        frame.locator("#rlfd-session-1").is_hidden()
                        and frame.locator("#rlfd-demographics").is_hidden()
                    )
                    assert frame.locator("#submitButton").is_disabled()
                    frame.evaluate("document.getElementById('mturk_form').requestSubmit()")
                    page.wait_for_timeout(500)
                    assert "/task/" in page.url and "Study complete" not in page.content()
                    # opening the study URL again resumes the open sequence: no second row
                    task_url = page.url
                    page.goto(study_url.replace("{{%PROLIFIC_PID%}}", "5f0000000000000000phone1"))
                    assert page.url == task_url
                    context.close()
                finally:
                    browser.close()
            progress = json.loads(server.api("GET", f"/api/batches/{batches[0]['id']}/progress/"))
            assert progress["total_finished_tasks"] == 4 and progress["total_finished_task_assignments"] == 4
        collected = tmp_path / "collected"
        result = runner.invoke(
            app, ["collect", str(study), "--phase", "main", "--out", str(collected)], env=env
        )
        assert result.exit_code == 0, result.output
        assert "4 submissions" in result.output
    finally:
        server.stop()

    results_csv = collected / "prolific_results_main.csv"
    frame = pd.read_csv(results_csv, dtype=str)
    assert sorted(frame["Answer.PROLIFIC_PID"]) == sorted(PIDS)  # every Prolific id once
    assert set(frame["Answer.STUDY_ID"]) == {"study0001"}
    # the four arrivals took the batch's first four rows: consecutive counterbalanced sequences
    by_pid = dict(zip(frame["Answer.PROLIFIC_PID"], frame["Input.participant_id"]))
    assert [by_pid[p] for p in PIDS] == list(batch["participant_id"][:4])
    result = analyze_export(results_csv, study, out, tmp_path / "analysis")
    assert result.exit_code == 0, result.output
    assert "main: 4 responses analysed, 0 excluded" in result.output
    ratings = pd.read_csv(tmp_path / "analysis" / "ratings.csv", dtype={"AssignmentId": str})
    pid_of = dict(zip(frame["AssignmentId"], frame["Answer.PROLIFIC_PID"]))
    assert {pid_of[a] for a in ratings["AssignmentId"]} == set(PIDS)
    assert len(ratings) == 4 * 4 * 7  # 4 participants x 4 sessions x 7 analysed Likert items
    for row in ratings.itertuples():
        assert str(int(row.rating)) == given[pid_of[row.AssignmentId]][f"s{row.session}_{row.measure}"]
    # the block list for a later study: one Prolific id a line
    block = tmp_path / "blocklist.txt"
    result = runner.invoke(
        app, ["qualify-workers", str(results_csv), "--platform", "prolific", "--output", str(block)]
    )
    assert result.exit_code == 0, result.output
    assert sorted(block.read_text().split()) == sorted(PIDS)
