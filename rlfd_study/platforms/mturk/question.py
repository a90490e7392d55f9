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


def question_document_from_xml(xml_text: str) -> str:
    """The HTML inside an HTMLQuestion (for previews and tests)."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml_text.encode("utf-8"))
    node = root.find(f"{{{HTML_QUESTION_NS}}}HTMLContent")
    if node is None or node.text is None:
        raise InputError("not an HTMLQuestion: no HTMLContent", field="HTMLContent")
    return node.text
