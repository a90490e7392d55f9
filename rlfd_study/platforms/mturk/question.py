"""MTurk's task files of one phase: the layout fragment and the HTMLQuestion around it (pure: text in, text out).

``hit_layout_<phase>.html`` is the survey fragment (:mod:`rlfd_study.survey.layout`) as the
requester site's layout editor (and Turkle) takes it: MTurk substitutes the batch variables
``${name}`` of each row and wraps it in its own ``mturk_form``. ``hit_question_<phase>.xml``
is an HTMLQuestion for the API: the whole page, with its own form posting to
``turkSubmitTo``, in CDATA. MTurk does not fill an HTMLQuestion in, so
:func:`fill_batch_row` does it (one document per row), as the preview does for a layout.
"""

from __future__ import annotations

import html
import re
from importlib import resources

from rlfd_study.errors import InputError
from rlfd_study.platforms.mturk.batch import batch_header
from rlfd_study.study.config import StudyConfig
from rlfd_study.survey.layout import build_fragment, esc, fill_slots, session_count

#: The HTMLQuestion schema MTurk's CreateHIT expects.
HTML_QUESTION_NS = (
    "http://mechanicalturk.amazonaws.com/AWSMechanicalTurkDataSchemas/2011-11-11/HTMLQuestion.xsd"
)
_VARIABLE = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}")

#: MTurk's CreateHIT refuses a Question parameter longer than this (bytes)
MAX_QUESTION_BYTES = 65_535
#: a batch value at least as long as any real one: stimulus ids are 12 hex digits
#: (rlfd_study.study.plan), participant ids shorter than 32 characters
_SAMPLE_ID, _SAMPLE_PARTICIPANT = "f" * 12, "p" * 32


def _template(name: str) -> str:
    return (resources.files("rlfd_study.platforms.mturk") / "templates" / name).read_text(encoding="utf-8")


def batch_variables(cfg: StudyConfig, phase: str) -> list[str]:
    """The batch CSV columns the HIT uses, in the batch file's order: ``participant_id,
    video_url_1..K, poster_url_1..K`` and, with ``survey.instructor_first``,
    ``instructor_url_1..K, instructor_poster_url_1..K`` (see :mod:`rlfd_study.platforms.mturk.batch`)."""
    return batch_header(session_count(cfg, phase), cfg.survey.instructor_first)


def fill_batch_row(text: str, row: dict[str, str]) -> str:
    """Substitute ``${name}`` from one batch row (HTML-escaped), as MTurk does for a layout.

    Needed for an HTMLQuestion, which MTurk does not fill in: one document per row.
    """

    def value(m: re.Match[str]) -> str:
        name = m.group(1)
        if name not in row:
            raise InputError(f"the batch row has no column {name!r} used by the HIT", field=name)
        return html.escape(str(row[name]), quote=True)

    return _VARIABLE.sub(value, text)


def build_question_document(cfg: StudyConfig, phase: str) -> str:
    """The complete HTML page of the HTMLQuestion: own form, posting to ``turkSubmitTo``."""
    return fill_slots(
        _template("question.html"),
        title=esc(cfg.survey.title),
        fragment=build_fragment(cfg, phase, mode="question"),
    )


def build_question_xml(cfg: StudyConfig, phase: str, *, frame_height: int = 0) -> str:
    """``hit_question_<phase>.xml``: the document in CDATA (FrameHeight 0 = fit the worker's window)."""
    document = build_question_document(cfg, phase)
    if "]]>" in document:  # config text is escaped, so only a template change could do this
        raise ValueError("the HIT document contains ']]>' and cannot go into CDATA")
    return fill_slots(_template("question.xml"), document=document, frame_height=str(int(frame_height)))


def sample_batch_row(cfg: StudyConfig, phase: str) -> dict[str, str]:
    """A batch row of the phase whose every value is at least as long as a real one's (the
    study's own URL base, template and HTML escaping included): what a filled question measures."""
    from rlfd_study.study.urls import POSTER_SUFFIX, hosted_url

    base = cfg.output.stimuli_base_url
    row = {}
    for name in batch_variables(cfg, phase):
        if name == "participant_id":
            row[name] = _SAMPLE_PARTICIPANT
        else:
            row[name] = hosted_url(base, _SAMPLE_ID, POSTER_SUFFIX if "poster" in name else ".mp4")
    return row


def filled_question_bytes(cfg: StudyConfig, phase: str, xml_text: str | None = None) -> int:
    """The size in bytes of the phase's HTMLQuestion once a batch row is filled in (as sent to CreateHIT)."""
    xml_text = build_question_xml(cfg, phase) if xml_text is None else xml_text
    return len(fill_batch_row(xml_text, sample_batch_row(cfg, phase)).encode("utf-8"))


def check_question_size(cfg: StudyConfig, phase: str, xml_text: str, limit: int = MAX_QUESTION_BYTES) -> None:
    """Refuse (InputError at ``survey.<phase>_items``) a question that CreateHIT would refuse:
    the figure, the excess and what each item costs, so the user knows which to cut."""
    size = filled_question_bytes(cfg, phase, xml_text)
    if size <= limit:
        return
    key = f"{phase}_items"
    items = list(getattr(cfg.survey, key))
    costs = []
    for i, item in enumerate(items):
        fewer = cfg.model_copy(
            update={"survey": cfg.survey.model_copy(update={key: items[:i] + items[i + 1 :]})}
        )
        costs.append((size - filled_question_bytes(cfg, phase, build_question_xml(fewer, phase)), item.id))
    over = size - limit
    enough, cut = 0, []
    for cost, item_id in sorted(costs, reverse=True):
        if enough >= over:
            break
        enough += cost
        cut.append(item_id)
    each = ", ".join(f"{item_id} {cost:,}" for cost, item_id in costs)
    raise InputError(
        problems=[
            cfg.problem(
                f"the {phase} HIT's HTMLQuestion filled with a batch row is {size:,} bytes, over MTurk's "
                f"CreateHIT limit of {limit:,} bytes by {over:,}; cut items of survey.{key} (what each "
                f"costs in bytes: {each}), e.g. {', '.join(cut)}, or shorten their text",
                "survey",
                key,
            )
        ]
    )


def question_document_from_xml(xml_text: str) -> str:
    """The HTML inside an HTMLQuestion (for previews and tests)."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml_text.encode("utf-8"))
    node = root.find(f"{{{HTML_QUESTION_NS}}}HTMLContent")
    if node is None or node.text is None:
        raise InputError("not an HTMLQuestion: no HTMLContent", field="HTMLContent")
    return node.text
