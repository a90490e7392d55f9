"""The survey in Debian's chromium: videos gate the questions, incomplete pages cannot be submitted.

Both forms of the HIT are driven end to end on 127.0.0.1: the layout inside a page that
imitates the requester site's ``<form id="mturk_form">``, and the HTMLQuestion document
opened with the URL parameters MTurk adds. The POST is captured by the local server.
"""

from __future__ import annotations

import re
from pathlib import Path

import browser_video
import numpy as np
import pytest

from rlfd_study.platforms.mturk import question
from rlfd_study.study.config import StudyConfig
from rlfd_study.survey import layout
from rlfd_study.survey.preview import LocalServer

pytestmark = pytest.mark.browser

XSS = "<script>window.pwned=1</script><b>x</b>"
MIN_CHARS = 12
CFG = StudyConfig.model_validate(
    {
        "name": "browser",
        "skills": {"boxing": {"file": "x.bvh"}},
        "pilot": {"delays": [0.5, 1.0]},
        "survey": {
            "title": "Robots <i>learning</i>",
            "min_reason_chars": MIN_CHARS,
            "pilot_items": [
                {"id": "learning", "text": XSS, "low": "No <u>way</u>", "high": "Yes"},
                {"id": "why", "kind": "text", "text": "Why do you think so?"},
            ],
        },
    }
)
EXPECTED = {"s1_learning", "s1_why", "s2_learning", "s2_why"}
ROW = {
    "participant_id": "P-007",
    "video_url_1": "/v/a.mp4",
    "video_url_2": "/v/b.mp4",
    "poster_url_1": "/v/a.png",
    "poster_url_2": "/v/b.png",
    "instructor_url_1": "/v/i.mp4",
    "instructor_url_2": "/v/i.mp4",
    "instructor_poster_url_1": "/v/i.png",
    "instructor_poster_url_2": "/v/i.png",
}


@pytest.fixture(scope="module")
def test_video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 1 s, 64x64 H.264 (yuv420p, +faststart) MP4, as the stimuli are encoded."""
    import av

    path = tmp_path_factory.mktemp("video") / "tiny.mp4"
    with av.open(str(path), "w", options={"movflags": "+faststart"}) as container:
        stream = container.add_stream("libx264", rate=24)
        stream.width = stream.height = 64
        stream.pix_fmt = "yuv420p"
        for i in range(24):
            frame = av.VideoFrame.from_ndarray(np.full((64, 64, 3), i * 10, np.uint8), format="rgb24")
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return path


@pytest.fixture(scope="module")
def server(test_video: Path):
    layout_page = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>requester site</title></head><body>"
        "<form id='mturk_form' method='post' action='/submit'>"
        + question.fill_batch_row(layout.build_layout(CFG, "pilot"), ROW)
        + "<p><input type='submit' id='submitButton' value='Submit'></p></form></body></html>"
    )
    document = question.fill_batch_row(
        question.question_document_from_xml(question.build_question_xml(CFG, "pilot")), ROW
    )
    with LocalServer(files={"/v/a.mp4": test_video, "/v/b.mp4": test_video, "/v/i.mp4": test_video}) as srv:
        srv.add_page("/layout", layout_page)
        srv.add_page("/hit", document)
        yield srv


@pytest.fixture(scope="module")
def browser(chromium_path: str):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(
            executable_path=chromium_path, args=["--no-sandbox", "--autoplay-policy=no-user-gesture-required"]
        )
        yield b
        b.close()


@pytest.fixture()
def page(browser):
    context = browser.new_context(viewport={"width": 1000, "height": 900})
    pg = context.new_page()
    pg.set_default_timeout(15000)
    yield pg
    context.close()


def play_to_end(page, k: int, which: str = "video") -> None:
    """Play ``rlfd-<which>-<k>`` (``video``: the robot, ``instructor``: the coach alone) to its end."""
    browser_video.play_to_end(page, f"rlfd-{which}-{k}")


def watch_session(page, k: int) -> None:
    """The coach's clip, then (now visible) the robot video."""
    assert page.locator(f"#rlfd-instructor-{k}").is_visible()
    assert page.locator(f"#rlfd-video-wrap-{k}").is_hidden(), "the robot video waits for the coach's clip"
    play_to_end(page, k, "instructor")
    page.wait_for_function(f"() => !document.getElementById('rlfd-robot-step-{k}').hidden")
    play_to_end(page, k)


def questions_shown(page, k: int) -> bool:
    return page.evaluate(
        "k => { const q = document.getElementById('rlfd-questions-' + k); return !q.hidden && !q.disabled && q.offsetHeight > 0; }",
        k,
    )


def try_submit(page) -> None:
    """What pressing Enter or a script would do: fire the form's submit event (the button is disabled)."""
    page.evaluate("() => document.getElementById('mturk_form').requestSubmit()")
    page.wait_for_timeout(300)


def status_text(page) -> str:
    return page.locator("#rlfd-status").inner_text()


def complete_survey(page, server: LocalServer) -> None:
    n_posts = len(server.posts)
    assert page.locator("#submitButton").is_disabled()
    assert page.evaluate(
        "() => { const q = document.getElementById('rlfd-questions-1'); return q.hidden && q.disabled; }"
    )
    assert page.locator("input[name=s1_learning]").first.is_hidden()
    assert page.locator("#rlfd-video-wrap-2").is_hidden(), "session 2 waits for session 1"
    assert page.locator("#rlfd-instructor-2").is_hidden()
    assert page.locator("#rlfd-video-wrap-1").is_hidden(), "the robot video waits for the coach's clip"
    assert page.get_attribute("#rlfd-instructor-1", "poster") == "/v/i.png"
    assert page.get_attribute("#rlfd-video-1", "poster") == "/v/a.png"
    # the robot video, started by a script before the coach's clip, is stopped again
    page.evaluate("() => { const v = document.getElementById('rlfd-video-1'); v.muted = true; v.play(); }")
    page.wait_for_timeout(1500)
    assert page.evaluate("() => document.getElementById('rlfd-video-1').paused")
    assert not questions_shown(page, 1)
    assert "Session 1: watch the coach's video" in status_text(page)
    play_to_end(page, 1, "instructor")
    page.wait_for_function("() => !document.getElementById('rlfd-robot-step-1').hidden")
    assert not questions_shown(page, 1)
    assert "Session 1: watch the robot's video to the end" in status_text(page)
    # seeking ahead on the first viewing is clamped back
    page.evaluate("""() => new Promise(r => { const v = document.getElementById('rlfd-video-1');
        v.addEventListener('seeked', () => setTimeout(r, 200), {once: true}); v.currentTime = 0.9; })""")
    assert page.evaluate("() => document.getElementById('rlfd-video-1').currentTime") < 0.3
    assert not questions_shown(page, 1)

    play_to_end(page, 1)
    page.wait_for_function("() => !document.getElementById('rlfd-questions-1').hidden")
    assert questions_shown(page, 1)
    # once it has ended, the video may be watched again and sought freely
    page.evaluate(
        "() => new Promise(r => { const v = document.getElementById('rlfd-video-1');"
        " v.addEventListener('seeked', () => setTimeout(r, 200), {once: true}); v.currentTime = 0.5; })"
    )
    assert page.evaluate("() => document.getElementById('rlfd-video-1').currentTime") > 0.4
    page.fill("#rlfd-age", "34")
    page.check("input[name=gender][value=female]")
    try_submit(page)
    assert "About you: yes or no" in status_text(page)
    page.check("input[name=screen_robot_experience][value=no]")

    try_submit(page)  # nothing answered in session 1, session 2 not watched
    text = status_text(page)
    assert page.locator("#rlfd-missing").is_visible()
    assert "Session 1: question 1" in text and "choose an answer" in text
    assert "Session 1: question 2" in text and "Session 2: not started" in text
    assert "rlfd-alert" in page.locator("#rlfd-status").get_attribute("class")

    page.check("input[name=s1_learning][value='6']")
    page.fill("textarea[name=s1_why]", "   too short     ")  # trimmed: 9 characters
    try_submit(page)
    assert f"at least {MIN_CHARS} characters (9 so far)" in status_text(page)
    assert "Session 1: question 1" not in status_text(page)
    assert page.locator("#rlfd-video-wrap-2").is_hidden()

    page.fill("textarea[name=s1_why]", "It copies the coach.")
    page.wait_for_function("() => !document.getElementById('rlfd-video-wrap-2').hidden")
    assert not questions_shown(page, 2)
    assert "Session 2: watch the coach's video" in status_text(page)
    watch_session(page, 2)
    page.wait_for_function("() => !document.getElementById('rlfd-questions-2').hidden")
    page.check("input[name=s2_learning][value='2']")
    page.fill("textarea[name=s2_why]", "It only stands there.")
    assert len(server.posts) == n_posts, "incomplete pages must not be posted"
    assert page.locator("#rlfd-ready").is_visible()
    assert page.locator("#submitButton").is_enabled()
    with page.expect_navigation():
        page.click("#submitButton")
    assert page.locator("#submitted").is_visible()
    assert len(server.posts) == n_posts + 1


def test_layout_in_the_requester_form(page, server: LocalServer) -> None:
    page.goto(server.url + "/layout")
    # the config's HTML is text: the script did not run and the <b> is not an element
    assert page.evaluate("() => typeof window.pwned") == "undefined"
    legend = page.locator("#rlfd-questions-1 legend").first.text_content()
    assert XSS in legend
    assert page.locator("#rlfd-survey h1").inner_text() == "Robots <i>learning</i>"
    assert page.locator("#rlfd-survey b").count() == 0
    complete_survey(page, server)
    posted = server.posts[-1]
    assert posted.path == "/submit"
    assert {n for n in posted.names() if re.match(r"s\d+_", n)} == EXPECTED
    assert posted.names() == EXPECTED | {"participant_id", "age", "gender", "screen_robot_experience"}
    assert posted.get("participant_id") == "P-007" and posted.get("s1_learning") == "6"
    assert posted.get("s1_why") == "It copies the coach." and posted.get("age") == "34"


def test_html_question_posts_to_turk_submit_to(page, server: LocalServer) -> None:
    page.goto(f"{server.url}/hit?assignmentId=A1B2&hitId=H9&workerId=W5&turkSubmitTo={server.url}")
    assert page.locator("#rlfd-preview-note").is_hidden()
    assert page.evaluate("() => typeof window.pwned") == "undefined"
    complete_survey(page, server)
    posted = server.posts[-1]
    assert posted.path == "/mturk/externalSubmit"
    assert posted.get("assignmentId") == "A1B2"
    assert {n for n in posted.names() if re.match(r"s\d+_", n)} == EXPECTED
    assert posted.names() == EXPECTED | {
        "participant_id",
        "age",
        "gender",
        "screen_robot_experience",
        "assignmentId",
    }


def test_html_question_preview_cannot_submit(page, server: LocalServer) -> None:
    n_posts = len(server.posts)
    page.goto(f"{server.url}/hit?assignmentId=ASSIGNMENT_ID_NOT_AVAILABLE&hitId=H9&turkSubmitTo={server.url}")
    note = page.locator("#rlfd-preview-note")
    assert note.is_visible() and "preview" in note.inner_text().lower()
    assert page.locator("#submitButton").is_disabled()
    watch_session(page, 1)  # the videos can still be watched before accepting
    page.wait_for_function("() => !document.getElementById('rlfd-questions-1').hidden")
    try_submit(page)
    assert len(server.posts) == n_posts
    assert "preview" in status_text(page).lower()
