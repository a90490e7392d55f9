"""The HIT markup without a browser: structure, field names, escaping, the CLI and the preview server."""

from __future__ import annotations

import json
import re
import urllib.request
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.errors import InputError
from rlfd_study.platforms import get_platform
from rlfd_study.platforms.mturk import question
from rlfd_study.study.config import StudyConfig, load_study
from rlfd_study.survey import layout
from rlfd_study.survey.preview import LocalServer, preview_page, preview_row

SKILLS = {s: {"file": "x.bvh"} for s in ("boxing", "rowing", "swimming", "frisbee")}
EVIL = '<script>window.pwned=1</script><b>x</b> ${video_url_1} ]]> & "q"'

MTURK = get_platform("mturk")


def make_cfg(**survey) -> StudyConfig:
    return StudyConfig.model_validate({"name": "t", "skills": SKILLS, "survey": survey})


class _Inputs(HTMLParser):
    """Collects form controls and tags, the way a browser would see them."""

    def __init__(self) -> None:
        super().__init__()
        self.controls: list[dict[str, str | None]] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag, attrs):  # type: ignore[no-untyped-def]
        self.tags.append(tag)
        if tag in ("input", "textarea", "select"):
            self.controls.append({"tag": tag, **dict(attrs)})


def parse(text: str) -> _Inputs:
    p = _Inputs()
    p.feed(text)
    return p


@pytest.mark.parametrize("phase", ["pilot", "main"])
def test_fragment_is_a_fragment_with_every_batch_variable(phase: str) -> None:
    cfg = make_cfg()
    frag = layout.build_layout(cfg, phase)
    k = layout.session_count(cfg, phase)
    assert k == (3 if phase == "pilot" else 4)
    assert not re.search(r"<\s*/?\s*(html|head|body|form)\b", frag, re.I)
    assert set(re.findall(r"\$\{([^}]*)\}", frag)) == set(question.batch_variables(cfg, phase))
    assert f"${{video_url_{k}}}" in frag and f"${{video_url_{k + 1}}}" not in frag
    assert not re.search(r"https?://", frag), "nothing may be fetched from the internet but the videos"
    videos = [c for c in re.findall(r"<video\b[^>]*>", frag)]
    # instructor clip + robot video per session, each with its poster, none autoplaying
    assert len(videos) == 2 * k and all("playsinline" in v and "autoplay" not in v for v in videos)
    for n in range(1, k + 1):
        assert f'src="${{instructor_url_{n}}}" poster="${{instructor_poster_url_{n}}}"' in frag
        assert f'src="${{video_url_{n}}}" poster="${{poster_url_{n}}}"' in frag
        # the coach's clip comes before the robot video in the page
        assert frag.index(f"${{instructor_url_{n}}}") < frag.index(f"${{video_url_{n}}}")


@pytest.mark.parametrize("phase", ["pilot", "main"])
def test_instructor_clip_can_be_switched_off(phase: str) -> None:
    cfg = make_cfg(instructor_first=False)
    frag = layout.build_layout(cfg, phase)
    k = layout.session_count(cfg, phase)
    assert "instructor" not in "".join(re.findall(r"\$\{([^}]*)\}", frag))
    assert len(re.findall(r"<video\b", frag)) == k
    assert question.batch_variables(cfg, phase) == (
        ["participant_id"]
        + [f"video_url_{n}" for n in range(1, k + 1)]
        + [f"poster_url_{n}" for n in range(1, k + 1)]
    )


def test_batch_rows_carry_posters_and_the_instructor_clip_of_each_sessions_skill() -> None:
    from rlfd_study.platforms.mturk.batch import batch_rows

    rows = [
        {"participant_id": "p1", "phase": "main", "session": 2, "skill": "rowing", "stimulus_id": "r2"},
        {"participant_id": "p1", "phase": "main", "session": 1, "skill": "boxing", "stimulus_id": "b1"},
        {"participant_id": "x", "phase": "pilot", "session": 1, "skill": "boxing", "stimulus_id": "zz"},
    ]
    instructor = {("main", "boxing"): "ib", ("main", "rowing"): "ir", ("pilot", "boxing"): "ip"}
    header, batch = batch_rows(rows, "https://h/s/", "main", instructor)
    cfg = StudyConfig.model_validate(
        {"name": "t", "skills": SKILLS, "main": {"modes": ["N", "A"], "skills": ["boxing", "rowing"]}}
    )
    assert header == question.batch_variables(cfg, "main")
    assert batch == [
        {
            "participant_id": "p1",
            "video_url_1": "https://h/s/b1.mp4",
            "video_url_2": "https://h/s/r2.mp4",
            "poster_url_1": "https://h/s/b1.poster.png",
            "poster_url_2": "https://h/s/r2.poster.png",
            "instructor_url_1": "https://h/s/ib.mp4",
            "instructor_url_2": "https://h/s/ir.mp4",
            "instructor_poster_url_1": "https://h/s/ib.poster.png",
            "instructor_poster_url_2": "https://h/s/ir.poster.png",
        }
    ]
    with pytest.raises(InputError, match="no instructor clip for skill 'rowing'"):
        batch_rows(rows, "https://h/s/", "main", {("main", "boxing"): "ib"})


def test_screening_questions_are_asked_per_phase() -> None:
    cfg = make_cfg()
    for phase, ids in (("pilot", ["robot_experience"]), ("main", ["taught_robot", "took_pilot"])):
        controls = parse(layout.build_layout(cfg, phase)).controls
        for sid in ids:
            radios = [c for c in controls if c["name"] == f"screen_{sid}"]
            assert [r["value"] for r in radios] == ["yes", "no"]
        assert {c["name"] for c in controls if c["name"].startswith("screen_")} == {
            f"screen_{i}" for i in ids
        }
    assert "physical robot or a virtual robot" in layout.build_layout(cfg, "pilot")
    none = parse(layout.build_layout(make_cfg(screening=[], demographics=False), "main")).controls
    assert not [c for c in none if c["name"].startswith(("screen_", "age", "gender"))]


def test_controls_are_exactly_the_answer_fields() -> None:
    cfg = make_cfg()
    p = parse(layout.build_layout(cfg, "main"))
    names = {c["name"] for c in p.controls}
    expected = set(layout.answer_fields(cfg, "main"))
    assert len(expected) == 4 * 9 and "s4_imitation_check" in expected and "s1_capability_reason" in expected
    assert names == expected | {"participant_id", "age", "gender", "screen_taught_robot", "screen_took_pilot"}
    for field in expected:
        radios = [c for c in p.controls if c["name"] == field and c.get("type") == "radio"]
        if field.endswith("_reason"):
            assert not radios and any(c["name"] == field and c["tag"] == "textarea" for c in p.controls)
        else:
            assert [r["value"] for r in radios] == [str(v) for v in range(1, 8)]


def test_pilot_asks_whether_the_robot_is_learning() -> None:
    cfg = make_cfg()
    assert layout.answer_fields(cfg, "pilot") == ["s1_learning", "s2_learning", "s3_learning"]
    assert "actually learning" in layout.build_layout(cfg, "pilot")


def test_demographics_can_be_switched_off() -> None:
    names = {c["name"] for c in parse(layout.build_layout(make_cfg(demographics=False), "pilot")).controls}
    assert "age" not in names and "gender" not in names


def test_question_xml_is_an_html_question_with_its_own_form() -> None:
    cfg = make_cfg()
    xml_text = question.build_question_xml(cfg, "main")
    root = ET.fromstring(xml_text.encode())
    assert root.tag == f"{{{question.HTML_QUESTION_NS}}}HTMLQuestion"
    assert root.find(f"{{{question.HTML_QUESTION_NS}}}FrameHeight").text == "0"
    assert "<![CDATA[" in xml_text
    doc = question.question_document_from_xml(xml_text)
    assert doc.lstrip().startswith("<!DOCTYPE html>")
    p = parse(doc)
    assert p.tags.count("form") == 1 and p.tags.count("html") == 1
    assert {"assignmentId", "participant_id"} <= {c.get("name") for c in p.controls}
    assert not re.search(r"https?://", doc)
    assert all(f"${{video_url_{k}}}" in doc for k in range(1, 5))


def test_config_strings_are_escaped_everywhere() -> None:
    cfg = make_cfg(
        title=EVIL,
        background=EVIL,
        min_reason_chars=3,
        main_items=[
            {"id": "q", "text": EVIL, "low": EVIL, "high": EVIL},
            {"id": "why", "kind": "text", "text": EVIL},
        ],
    )
    for text in (
        layout.build_layout(cfg, "main"),
        question.question_document_from_xml(question.build_question_xml(cfg, "main")),
    ):
        assert "window.pwned=1</script>" not in text and "<b>x</b>" not in text
        assert "&lt;script&gt;window.pwned=1&lt;/script&gt;" in text
        assert text.count("</script>") == 2  # the config JSON and the gating script, nothing injected
        assert "\\u003c/script\\u003e" in text  # the item text inside the JSON
        # the config's ${video_url_1} is text, not a variable MTurk would fill in
        assert len(re.findall(r"\$\{video_url_1\}", text)) == 1
    ET.fromstring(
        question.build_question_xml(cfg, "main").encode()
    )  # "]]>" in the config did not break CDATA


def test_bad_items_are_input_errors() -> None:
    with pytest.raises(InputError, match="used twice"):
        layout.build_layout(make_cfg(main_items=[{"id": "a", "text": "x"}, {"id": "a", "text": "y"}]), "main")
    with pytest.raises(InputError, match="at least one"):
        layout.build_layout(make_cfg(pilot_items=[]), "pilot")
    cfg = StudyConfig.model_validate({"name": "t", "skills": SKILLS, "pilot": None})
    with pytest.raises(InputError, match="no pilot"):
        layout.build_layout(cfg, "pilot")


def test_fill_batch_row_escapes_values_and_needs_every_variable() -> None:
    text = '<video src="${video_url_1}"></video>${participant_id}'
    assert question.fill_batch_row(text, {"video_url_1": 'a"b.mp4', "participant_id": "<p>"}) == (
        '<video src="a&quot;b.mp4"></video>&lt;p&gt;'
    )
    with pytest.raises(InputError, match="participant_id"):
        question.fill_batch_row(text, {"video_url_1": "v.mp4"})


def _study(tmp_path: Path, extra: str = "") -> Path:
    path = tmp_path / "study.yaml"
    skills = "\n".join(f"  {s}: {{file: x.bvh}}" for s in SKILLS)
    path.write_text(f"name: t\nskills:\n{skills}\noutput: {{dir: out}}\n{extra}", encoding="utf-8")
    return path


def test_cli_writes_both_phases_atomically(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["survey", str(_study(tmp_path)), "--out", str(tmp_path / "hit")])
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in (tmp_path / "hit").iterdir())
    assert names == [
        "hit_layout_main.html",
        "hit_layout_pilot.html",
        "hit_question_main.xml",
        "hit_question_pilot.xml",
    ]
    result = CliRunner().invoke(
        app, ["survey", str(_study(tmp_path)), "--phase", "pilot", "--out", str(tmp_path / "p")]
    )
    assert result.exit_code == 0 and sorted(p.name for p in (tmp_path / "p").iterdir()) == [
        "hit_layout_pilot.html",
        "hit_question_pilot.xml",
    ]


def test_cli_input_errors_exit_2(tmp_path: Path) -> None:
    study = _study(tmp_path)
    result = CliRunner().invoke(app, ["survey", str(study), "--phase", "final", "--out", str(tmp_path / "h")])
    assert result.exit_code == 2 and "--phase" in result.output
    hit = tmp_path / "hit"
    hit.mkdir()
    (hit / "mturk_batch_main.csv").write_text("participant_id,video_url_1,video_url_2\nP1,a.mp4,b.mp4\n")
    result = CliRunner().invoke(app, ["survey", str(study), "--phase", "main", "--out", str(hit)])
    assert result.exit_code == 2 and "video_url_4" in result.output and "instructor_url_1" in result.output


def test_preview_row_serves_local_videos_and_the_server_posts_back(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "ab12.mp4").write_bytes(bytes(range(256)) * 4)
    (out / "ab12.poster.png").write_bytes(b"png")
    batch = tmp_path / "mturk_batch_pilot.csv"
    batch.write_text(
        "participant_id,video_url_1,poster_url_1\n"
        "P7,https://example.org/stimuli/ab12.mp4,https://example.org/stimuli/ab12.poster.png\n"
    )
    row, files, notes = preview_row(MTURK, batch, out, 1)
    assert (
        row
        == {
            "participant_id": "P7",
            "video_url_1": "/videos/ab12.mp4",
            "poster_url_1": "/videos/ab12.poster.png",
        }
        and not notes
    )
    assert files["/videos/ab12.poster.png"] == out / "ab12.poster.png"
    cfg = StudyConfig.model_validate(
        {"name": "t", "skills": SKILLS, "pilot": {"delays": [1.0]}, "survey": {"instructor_first": False}}
    )
    page = preview_page(
        layout.build_layout(cfg, "pilot"),
        row,
        title="t",
        layout_name="hit_layout_pilot.html",
        fill=MTURK.fill_variables,
    )
    assert '<form id="mturk_form" method="post" action="/submit">' in page and 'id="submitButton"' in page
    assert 'src="/videos/ab12.mp4" poster="/videos/ab12.poster.png"' in page and 'value="P7"' in page
    with LocalServer(files=files) as server:
        server.add_page("/pilot", page)
        assert b"rlfd-survey" in urllib.request.urlopen(server.url + "/pilot").read()
        req = urllib.request.Request(server.url + "/videos/ab12.mp4", headers={"Range": "bytes=10-19"})
        with urllib.request.urlopen(req) as resp:
            assert resp.status == 206 and resp.read() == bytes(range(10, 20))
            assert resp.headers["Content-Range"] == "bytes 10-19/1024"
        body = (
            urllib.request.urlopen(server.url + "/submit", data=b"s1_learning=5&s1_why=%3Cb%3E")
            .read()
            .decode()
        )
        assert "&lt;b&gt;" in body and "<b>" not in body.split("<table>")[1]
        assert server.posts[-1].fields == [("s1_learning", "5"), ("s1_why", "<b>")]
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(server.url + "/../study.yaml")
        assert err.value.code == 404


def test_preview_without_batch_falls_back_to_local_videos(tmp_path: Path) -> None:
    (tmp_path / "v1.mp4").write_bytes(b"x")
    row, files, notes = preview_row(MTURK, None, tmp_path, 3)
    assert [row[f"video_url_{k}"] for k in (1, 2, 3)] == ["/videos/v1.mp4"] * 3 and notes
    with pytest.raises(InputError, match="no batch file and no videos"):
        preview_row(MTURK, None, tmp_path / "empty", 3)


def test_batch_file_that_is_not_utf8_text_is_an_input_error(tmp_path):
    from rlfd_study.errors import InputError
    from rlfd_study.platforms.mturk.batch import read_batch

    bad = tmp_path / "mturk_batch_main.csv"
    bad.write_bytes(b"participant_id,video_url_1\nmain_001,\xff\xfe.mp4\n")
    with pytest.raises(InputError, match="not UTF-8"):
        read_batch(bad)


def test_a_question_over_createhits_limit_is_refused_with_its_size_and_the_items_cost(tmp_path: Path) -> None:
    """The HTMLQuestion filled with a batch row is measured against MTurk's limit (the
    paper's main HIT is about 62.5 KB filled: one Likert item more is over)."""
    from rlfd_study.study.config import _default_main_items

    items = [it.model_dump(exclude_none=True) for it in _default_main_items()]
    listed = "".join(f"    - {json.dumps(it)}\n" for it in items)
    fits = _study(tmp_path, f"survey:\n  main_items:\n{listed}")
    cfg = load_study(fits)
    assert 60_000 < question.filled_question_bytes(cfg, "main") <= MTURK.max_question_bytes == 65_535
    more = listed + '    - {id: likeable, text: "The robot was likeable."}\n'
    (tmp_path / "more").mkdir()
    study = _study(tmp_path / "more", f"survey:\n  main_items:\n{more}")
    out = tmp_path / "more" / "h"
    result = CliRunner().invoke(app, ["survey", str(study), "--out", str(out)])
    assert result.exit_code == 2, result.output
    text = " ".join(result.output.split())
    assert re.search(
        r"study\.yaml:\d+: survey\.main_items: the main HIT's HTMLQuestion filled with a batch row is "
        r"6[5-9],\d{3} bytes, over MTurk's CreateHIT limit of 65,535 bytes by [\d,]+; cut items of "
        r"survey\.main_items \(what each costs in bytes: engagement [\d,]+, ",
        text,
    ), text
    assert "likeable" in text and not out.exists()  # nothing written, not even the pilot's files


def test_survey_out_with_a_file_on_its_path_names_that_file(tmp_path: Path) -> None:
    study = _study(tmp_path)
    (tmp_path / "taken").write_text("a file")
    for out in (tmp_path / "taken", tmp_path / "taken" / "sub" / "dir"):
        result = CliRunner().invoke(app, ["survey", str(study), "--out", str(out)])
        assert result.exit_code == 2, result.output
        text = " ".join(result.output.split())
        assert f"{tmp_path / 'taken'}: --out: this is a file, not a folder" in text, text
        assert (f"on the output folder's path {out}:" in text) == (out.name == "dir"), text
        assert "File exists" not in text and "Not a directory" not in text


def test_cli_writes_the_paper_hit_without_a_template_limit_note(tmp_path: Path) -> None:
    big = {"hit_layout_main.html": "x" * 70_000}
    assert "above Turkle's default template limit of 64 KB" in MTURK.task_notes(big, "main")[0]
    (tmp_path / "default").mkdir()
    result = CliRunner().invoke(
        app, ["survey", str(_study(tmp_path / "default")), "--phase", "main", "--out", str(tmp_path / "h2")]
    )
    assert result.exit_code == 0 and "template limit" not in result.output  # the paper's HIT fits (~60 KB)


@pytest.mark.parametrize(
    "skills, team",
    [
        (["boxing"], "a robot"),
        (["boxing", "rowing"], "a team of two robots"),
        (list(SKILLS), "a team of four robots"),
    ],
)
def test_the_story_counts_the_designs_robots_in_words(skills, team) -> None:
    cfg = StudyConfig.model_validate(
        {"name": "t", "skills": {s: SKILLS[s] for s in skills}, "pilot": None, "main": {"skills": skills}}
    )
    frag = layout.build_layout(cfg, "main")
    assert f"Imagine you manage {team} preparing" in frag and "{team}" not in frag
    assert "four" not in frag or team.endswith("four robots")
    own = StudyConfig.model_validate({**cfg.model_dump(), "survey": {"background": "Our own {team} story."}})
    assert own.survey_background() == f"Our own {team} story."
