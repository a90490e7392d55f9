"""``prolific_layout_<phase>.html``: the survey's layout (the same gating, screening and items as
MTurk's) with Prolific's part appended: the hidden ``PROLIFIC_PID``, ``STUDY_ID`` and
``SESSION_ID`` fields and the script that submits and then sends the participant back to
Prolific's completion URL with the study's code. Pure: text in, text out."""

from __future__ import annotations

from importlib import resources
from urllib.parse import urlencode

from rlfd_study.errors import InputError
from rlfd_study.study.config import StudyConfig
from rlfd_study.survey.layout import build_layout, fill_slots, script_json

#: the query values Prolific appends to the study URL, kept as hidden fields of the submission
PROLIFIC_FIELDS: tuple[str, ...] = ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID")


def layout_name(phase: str) -> str:
    return f"prolific_layout_{phase}.html"


def _template(name: str) -> str:
    return (
        resources.files("rlfd_study.platforms.prolific")
        .joinpath("templates")
        .joinpath(name)
        .read_text(encoding="utf-8")
    )


def completion_code(cfg: StudyConfig) -> str:
    """The study's completion code (``prolific.completion_code``; none is an ``InputError``)."""
    code = cfg.prolific.completion_code
    if not code:
        raise InputError(
            "a Prolific study needs its completion code (Prolific: Study > Completion paths)",
            field="prolific.completion_code",
        )
    return code


def completion_url(cfg: StudyConfig) -> str:
    """Where a participant goes after submitting: ``<prolific.completion_url>?cc=<code>``."""
    return f"{cfg.prolific.completion_url}?{urlencode({'cc': completion_code(cfg)})}"


def build_prolific_layout(cfg: StudyConfig, phase: str) -> str:
    """The layout fragment with Prolific's hidden fields and completion script after it."""
    prolific = fill_slots(
        _template("prolific.html"),
        config=script_json({"completionUrl": completion_url(cfg)}),
        script=_template("prolific.js"),
    )
    return build_layout(cfg, phase) + prolific
