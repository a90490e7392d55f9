"""The survey of one study phase as a layout fragment (pure: text in, text out).

The main study's procedure as the paper describes it (Section 4.3.2): a background story
(``survey.background``: the paper's premise, a robot team of four for an Olympic game, in
our words), demographics and the screening questions (the recruitment criteria), then one
session per condition. With ``survey.instructor_first`` a session plays the instructor-alone
clip first ("participants watched the human instructor's movements first and then monitored
the robot learning process"). The pilot (Section 4.2) runs the same way, story and
instructor clip included: the paper says neither for the pilot (only that its participants
"were informed that the robot is supposed to learn sports skills"). The robot video opens when it has ended, and the session's questions when the
robot video has ended; free-text reasons are required, and nothing can be submitted until
every answer is there. Every ``<video>`` shows its poster (the first frame, hosted beside
the MP4) until played, so a phone shows the scene rather than a black box.
The gating lives in ``templates/survey.js``; this module writes the markup around it.
What a recruiting platform wraps around the fragment (MTurk's HTMLQuestion document, its
batch variables) is the platform's (:mod:`rlfd_study.platforms`).

Every config string is HTML-escaped (and ``$`` too, so MTurk never sees a ``${...}`` in
it); data for the script is JSON with ``<``, ``>``, ``&`` escaped. Only the
per-participant variables (``${video_url_1}`` ...) are left for the platform to substitute.
"""

from __future__ import annotations

import html
import json
import re
from importlib import resources

from rlfd_study.choices import LIKERT_POINTS as LIKERT_POINTS  # re-exported: the layout's scale
from rlfd_study.errors import InputError
from rlfd_study.study.config import StudyConfig, SurveyItem

MIN_AGE, MAX_AGE = 18, 120
GENDERS: tuple[tuple[str, str], ...] = (
    ("female", "Female"),
    ("male", "Male"),
    ("other", "Non-binary / another gender"),
    ("no_answer", "Prefer not to say"),
)
DEMOGRAPHIC_FIELDS: tuple[str, ...] = ("age", "gender")
_SLOT = re.compile(r"\{\{(\w+)\}\}")


def esc(text: str) -> str:
    """HTML-escape a config string for text or a quoted attribute; ``$`` too (MTurk variables)."""
    return html.escape(str(text), quote=True).replace("$", "&#36;")


def script_json(data: object) -> str:
    """JSON safe inside ``<script>``: no ``</script>``, no ``<!--``, no ``${`` for MTurk to fill in."""
    text = json.dumps(data, ensure_ascii=False, separators=(",", ":"))
    for char, code in (
        ("<", "\\u003c"),
        (">", "\\u003e"),
        ("&", "\\u0026"),
        ("$", "\\u0024"),
        ("\u2028", "\\u2028"),
        ("\u2029", "\\u2029"),
    ):
        text = text.replace(char, code)
    return text


def template(name: str) -> str:
    """A file of ``survey/templates/`` (markup, CSS, script of the survey)."""
    return (resources.files("rlfd_study.survey") / "templates" / name).read_text(encoding="utf-8")


def fill_slots(template: str, **parts: str) -> str:
    """Replace ``{{name}}`` slots in one pass (inserted text is never re-scanned)."""
    return _SLOT.sub(lambda m: parts[m.group(1)], template)


def session_count(cfg: StudyConfig, phase: str) -> int:
    """Videos per participant: one per pilot delay, one per main-study mode (the batch's K)."""
    if phase == "pilot":
        if cfg.pilot is None:
            raise InputError("the study has no pilot phase", field="pilot")
        return len(cfg.pilot.delays)
    if phase == "main":
        if cfg.main is None:
            raise InputError("the study has no main phase", field="main")
        return len(cfg.main.modes)
    raise InputError(f"expected phase 'pilot' or 'main', got {phase!r}", field="--phase")


def survey_items(cfg: StudyConfig, phase: str) -> list[SurveyItem]:
    """The phase's items, checked: at least one, ids unique (they become field names)."""
    items = cfg.items(phase)
    field = f"survey.{phase}_items"
    if not items:
        raise InputError("expected at least one survey item", field=field)
    seen: set[str] = set()
    for i, item in enumerate(items):
        if item.id in seen:
            raise InputError(
                f"item id {item.id!r} is used twice; answer fields must be unique", field=f"{field}.{i}.id"
            )
        seen.add(item.id)
    return items


def answer_fields(cfg: StudyConfig, phase: str) -> list[str]:
    """Names of the answer fields ``s<k>_<item>`` in page order (MTurk's results: ``Answer.<name>``)."""
    items = survey_items(cfg, phase)
    return [f"s{k}_{item.id}" for k in range(1, session_count(cfg, phase) + 1) for item in items]


# ---------------------------------------------------------------------------- markup


def _paragraphs(text: str) -> str:
    parts = [p.strip() for p in re.split(r"\n\s*\n", text) if p.strip()]
    return "\n".join(f"<p>{esc(p)}</p>" for p in parts)


def _steps(cfg: StudyConfig, phase: str, k_total: int) -> str:
    reasons = [cfg.survey.min_chars(it) for it in cfg.items(phase) if it.kind == "text"]
    steps = []
    if cfg.survey.demographics or cfg.survey.screening_items(phase):
        steps.append("Tell us a little about yourself.")
    if cfg.survey.instructor_first:
        steps.append(
            f"Each of the {k_total} sessions has two short videos: first the coach demonstrates a skill alone, then "
            "you watch a robot learning it from the coach. Press play and watch each video to the end; you cannot skip "
            "ahead the first time, but you may watch it again afterwards."
        )
        steps.append(
            "The robot's video opens when the coach's video has ended; the questions of a session appear when "
            "the robot's video has ended. The next session opens when they are answered."
        )
    else:
        steps.append(
            f"Watch {k_total} short video{'s' if k_total != 1 else ''}, one per session, in order. Press play and watch "
            "each video to the end; you cannot skip ahead the first time, but you may watch it again afterwards."
        )
        steps.append(
            "The questions of a session appear when its video has ended. The next session opens when they are answered."
        )
    if reasons:
        steps.append(
            f"Some questions ask for your reasons: write at least {min(reasons)} characters in your own words."
        )
    steps.append("Submit becomes available once everything is answered.")
    return "\n".join(f"<li>{esc(s)}</li>" for s in steps)


def _screening(cfg: StudyConfig, phase: str) -> str:
    """Yes/no radios ``screen_<id>``, required like every other answer."""
    out = []
    for item in cfg.survey.screening_items(phase):
        name = f"screen_{item.id}"
        choices = "\n".join(
            f'<label><input type="radio" name="{name}" value="{v}"> {label}</label>'
            for v, label in (("yes", "Yes"), ("no", "No"))
        )
        out.append(f"""<fieldset class="rlfd-q rlfd-screen" data-field="{name}">
<legend>{esc(item.text)}</legend>
<div class="rlfd-choices">
{choices}
</div>
</fieldset>""")
    return "\n".join(out)


def _demographics(cfg: StudyConfig, phase: str) -> str:
    screening = _screening(cfg, phase)
    if not cfg.survey.demographics:
        return (
            f"""<section class="rlfd-card" id="rlfd-demographics">
<h2>About you</h2>
{screening}
</section>"""
            if screening
            else ""
        )
    genders = "\n".join(
        f'<label><input type="radio" name="gender" value="{esc(v)}"> {esc(label)}</label>'
        for v, label in GENDERS
    )
    return f"""<section class="rlfd-card" id="rlfd-demographics">
<h2>About you</h2>
<div class="rlfd-q" data-field="age">
<label class="rlfd-qtext" for="rlfd-age">Your age (years)</label>
<input type="number" id="rlfd-age" name="age" min="{MIN_AGE}" max="{MAX_AGE}" step="1" inputmode="numeric" autocomplete="off">
</div>
<fieldset class="rlfd-q" data-field="gender">
<legend>Your gender</legend>
<div class="rlfd-choices">
{genders}
</div>
</fieldset>
{screening}
</section>"""


def _likert(name: str, number: int, item: SurveyItem) -> str:
    options = "\n".join(
        f'<label><input type="radio" name="{name}" value="{v}" '
        f'aria-label="{v} of {LIKERT_POINTS}{esc(" (" + item.low + ")") if v == 1 else ""}'
        f'{esc(" (" + item.high + ")") if v == LIKERT_POINTS else ""}"><span>{v}</span></label>'
        for v in range(1, LIKERT_POINTS + 1)
    )
    return f"""<fieldset class="rlfd-q rlfd-likert" data-field="{name}">
<legend><span class="rlfd-num">{number}.</span> {esc(item.text)}</legend>
<div class="rlfd-scale">
{options}
</div>
<div class="rlfd-anchors" aria-hidden="true"><span>1 = {esc(item.low)}</span><span>{LIKERT_POINTS} = {esc(item.high)}</span></div>
</fieldset>"""


def _reason(name: str, number: int, item: SurveyItem, need: int) -> str:
    return f"""<div class="rlfd-q rlfd-text" data-field="{name}">
<label class="rlfd-qtext" for="rlfd-{name}"><span class="rlfd-num">{number}.</span> {esc(item.text)}</label>
<textarea id="rlfd-{name}" name="{name}" rows="3" maxlength="2000" spellcheck="true"></textarea>
<p class="rlfd-count" data-for="{name}" data-min="{need}">At least {need} characters needed.</p>
</div>"""


def _video(element_id: str, url_var: str, poster_var: str) -> str:
    """A ``<video>`` whose source and poster are batch variables (first frame shown until played)."""
    return (
        f'<video id="{element_id}" src="${{{url_var}}}" poster="${{{poster_var}}}" controls playsinline '
        'preload="metadata" controlslist="nodownload noplaybackrate" disablepictureinpicture>'
        "Your browser cannot play this video (H.264 MP4).</video>"
    )


def _session(cfg: StudyConfig, k: int, k_total: int, items: list[SurveyItem]) -> str:
    questions = "\n".join(
        _reason(f"s{k}_{it.id}", i, it, cfg.survey.min_chars(it))
        if it.kind == "text"
        else _likert(f"s{k}_{it.id}", i, it)
        for i, it in enumerate(items, start=1)
    )
    locked = "" if k == 1 else " hidden"
    first = cfg.survey.instructor_first
    robot_hidden = " hidden" if first or k > 1 else ""
    instructor = (
        f"""<div class="rlfd-step" id="rlfd-instructor-step-{k}"{locked}>
<h3>The coach's demonstration</h3>
<div class="rlfd-video-wrap" id="rlfd-instructor-wrap-{k}">
{_video(f"rlfd-instructor-{k}", f"instructor_url_{k}", f"instructor_poster_url_{k}")}
</div>
<p class="rlfd-video-status" id="rlfd-instructor-status-{k}">Press play and watch the coach's whole demonstration. The robot's video opens when it ends.</p>
</div>
"""
        if first
        else ""
    )
    robot_heading = "<h3>The robot learning from the coach</h3>\n" if first else ""
    return f"""<section class="rlfd-card rlfd-session" id="rlfd-session-{k}" data-session="{k}">
<h2>Session {k} of {k_total}</h2>
<p class="rlfd-locked" id="rlfd-locked-{k}"{"" if k > 1 else " hidden"}>This session opens when session {k - 1} is complete.</p>
{instructor}<div class="rlfd-step" id="rlfd-robot-step-{k}"{robot_hidden}>
{robot_heading}<div class="rlfd-video-wrap" id="rlfd-video-wrap-{k}">
{_video(f"rlfd-video-{k}", f"video_url_{k}", f"poster_url_{k}")}
</div>
<p class="rlfd-video-status" id="rlfd-video-status-{k}">Press play and watch the whole video. The questions appear when it ends.</p>
</div>
<fieldset class="rlfd-questions" id="rlfd-questions-{k}" hidden disabled>
{questions}
</fieldset>
</section>"""


def build_fragment(cfg: StudyConfig, phase: str, *, mode: str = "layout") -> str:
    """The survey markup + inline CSS/JS, without html/head/body/form (``mode``: layout, or
    question when a platform's own document wraps it)."""
    items = survey_items(cfg, phase)
    k_total = session_count(cfg, phase)
    data = {
        "mode": mode,
        "phase": phase,
        "sessions": k_total,
        "demographics": cfg.survey.demographics,
        "instructorFirst": cfg.survey.instructor_first,
        "screening": [{"field": f"screen_{s.id}", "text": s.text} for s in cfg.survey.screening_items(phase)],
        "minVideoWidth": cfg.survey.min_video_width_px,
        "minAge": MIN_AGE,
        "maxAge": MAX_AGE,
        "items": [
            {
                "id": it.id,
                "kind": it.kind,
                "text": it.text,
                "minChars": cfg.survey.min_chars(it) if it.kind == "text" else None,
            }
            for it in items
        ],
    }
    return fill_slots(
        template("fragment.html"),
        phase=esc(phase),
        css=template("survey.css"),
        title=esc(cfg.survey.title),
        background=_paragraphs(cfg.survey_background()),
        steps=_steps(cfg, phase, k_total),
        demographics=_demographics(cfg, phase),
        sessions="\n".join(_session(cfg, k, k_total, items) for k in range(1, k_total + 1)),
        config=script_json(data),
        script=template("survey.js"),
    )


def build_layout(cfg: StudyConfig, phase: str) -> str:
    """The fragment as a layout (MTurk's ``hit_layout_<phase>.html``, pasted into the requester
    site's layout editor; Turkle's template)."""
    return build_fragment(cfg, phase, mode="layout")
