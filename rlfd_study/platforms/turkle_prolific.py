"""Django middleware for a Turkle server that runs Prolific studies (listed in Turkle's
``local_settings.py``, after Django's SessionMiddleware; see the README).

Turkle drops the query string when it redirects an arrival to its task, and knows nothing of
Prolific. This middleware:

- keeps ``PROLIFIC_PID``, ``STUDY_ID`` and ``SESSION_ID`` of the study URL in the session;
- hands them to the task page (the frame Turkle serves the survey in gets them on its query
  string, where the survey's script puts them into hidden fields that are submitted);
- refuses a second sequence to a Prolific id that already submitted to the batch, with a page
  that says so, and sends an arrival whose sequence is still open back to it (a reload of the
  study URL takes no second row);
- refuses a submission from a Prolific id that already submitted (a second tab).

Django and Turkle are imported only when a request comes, so the package imports without them.
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable
from typing import Any
from urllib.parse import urlencode

#: the query values Prolific appends to the study URL (one list: the survey's hidden fields)
KEYS: tuple[str, ...] = ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID")
SESSION_KEY = "rlfd_prolific"
OPEN_KEY = "rlfd_prolific_open"
_ACCEPT = re.compile(r"^/batch/(?P<batch>\d+)/accept_next_task/$")
_TASK = re.compile(r"^/task/(?P<task>\d+)/assignment/(?P<assignment>\d+)/$")
_FRAME = re.compile(r"^/task/\d+/assignment/iframe/\d+/$")
_PID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")

ALREADY_TITLE = "You have already taken part in this study"
ALREADY_TEXT = (
    "Our records show that Prolific ID {pid} has already submitted this study, so it cannot be "
    "taken a second time. Thank you for taking part! If you think this is a mistake, please "
    "message the researcher through Prolific."
)


def _page(title: str, text: str, status: int):
    from django.http import HttpResponse

    body = (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1"><title>{html.escape(title)}</title>'
        '</head><body style="font: 1.1rem/1.5 system-ui, sans-serif; max-width: 40rem; margin: 3rem auto; padding: 0 1rem">'
        f'<h1 id="rlfd-prolific-refused">{html.escape(title)}</h1><p>{html.escape(text)}</p></body></html>'
    )
    return HttpResponse(body, status=status)


def submitted(pid: str, batch_id: int | None = None) -> bool:
    """Whether a completed assignment (of the batch, or any) recorded this Prolific id."""
    from turkle.models import TaskAssignment

    done = TaskAssignment.objects.filter(completed=True, answers__contains=pid)
    if batch_id is not None:
        done = done.filter(task__batch_id=batch_id)
    return any(isinstance(a.answers, dict) and a.answers.get("PROLIFIC_PID") == pid for a in done)


class ProlificMiddleware:
    """Keeps the Prolific values across Turkle's redirects; one sequence per Prolific id."""

    def __init__(self, get_response: Callable[[Any], Any]) -> None:
        self.get_response = get_response

    def __call__(self, request: Any) -> Any:
        given = {k: request.GET.get(k, "").strip() for k in KEYS}
        if given["PROLIFIC_PID"]:
            if not _PID.match(given["PROLIFIC_PID"]):
                return _page("This link is not valid", "The Prolific ID in this link is not valid.", 400)
            request.session[SESSION_KEY] = given
        kept = request.session.get(SESSION_KEY)
        pid = kept["PROLIFIC_PID"] if kept else ""
        accept = _ACCEPT.match(request.path)
        if accept and pid:
            if submitted(pid, int(accept["batch"])):
                return _page(ALREADY_TITLE, ALREADY_TEXT.format(pid=pid), 409)
            open_task = request.session.get(OPEN_KEY, {}).get(f"{accept['batch']}:{pid}")
            if open_task and self._still_open(open_task):
                from django.shortcuts import redirect

                return redirect(open_task)
        if _FRAME.match(request.path) and pid and request.GET.get("PROLIFIC_PID") != pid:
            from django.shortcuts import redirect

            query = request.GET.copy()
            for key in KEYS:
                query[key] = kept.get(key, "")
            return redirect(f"{request.path}?{query.urlencode()}")
        if request.method == "POST" and _TASK.match(request.path):
            answered = request.POST.get("PROLIFIC_PID", "")
            if answered and submitted(answered):
                return _page(ALREADY_TITLE, ALREADY_TEXT.format(pid=answered), 409)
        response = self.get_response(request)
        if accept and pid and response.status_code == 302 and _TASK.match(response.get("Location", "")):
            opened = dict(request.session.get(OPEN_KEY, {}))
            opened[f"{accept['batch']}:{pid}"] = response["Location"]
            request.session[OPEN_KEY] = opened
        return response

    @staticmethod
    def _still_open(location: str) -> bool:
        from turkle.models import TaskAssignment

        match = _TASK.match(location)
        if not match:
            return False
        return TaskAssignment.objects.filter(id=int(match["assignment"]), completed=False).exists()


def query_string(values: dict[str, str]) -> str:
    """The Prolific values as a query string (for links and tests)."""
    return urlencode({k: values[k] for k in KEYS if k in values})
