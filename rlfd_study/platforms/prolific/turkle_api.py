"""The few calls of Turkle's REST API that publish and collect make (``Authorization: Token``).

The token comes from the environment (:data:`TOKEN_VARIABLE`), never from the command line
and never into a file; an error from the server is an ``InputError`` that says the call and
the server's answer."""

from __future__ import annotations

import json
import os
import urllib.error
import urllib.request
from dataclasses import dataclass
from typing import Any

from rlfd_study.errors import InputError

#: the environment variable holding the API token (Turkle admin: Tokens, or ``drf_create_token``)
TOKEN_VARIABLE = "TURKLE_TOKEN"
TIMEOUT_S = 60


def token_from_environment() -> str:
    """The API token in ``$TURKLE_TOKEN`` (unset or empty is an ``InputError``)."""
    token = os.environ.get(TOKEN_VARIABLE, "").strip()
    if not token:
        raise InputError(
            f"set {TOKEN_VARIABLE} to the Turkle API token of a staff user (Turkle admin > Tokens); "
            "it is read from the environment only",
            field=TOKEN_VARIABLE,
        )
    return token


@dataclass(frozen=True)
class TurkleApi:
    """A Turkle server at ``url`` (its base URL, no trailing slash) with an API token."""

    url: str
    token: str

    def call(self, method: str, path: str, data: dict | None = None) -> bytes:
        request = urllib.request.Request(
            self.url + path,
            method=method,
            data=None if data is None else json.dumps(data).encode("utf-8"),
            headers={"Authorization": f"Token {self.token}", "Content-Type": "application/json"},
        )
        try:
            with urllib.request.urlopen(request, timeout=TIMEOUT_S) as response:
                return response.read()
        except urllib.error.HTTPError as exc:
            body = exc.read()[:500].decode("utf-8", "replace")
            raise InputError(
                f"Turkle {method} {path}: HTTP {exc.code} {body}", field="prolific.turkle_url"
            ) from None
        except (urllib.error.URLError, OSError) as exc:
            raise InputError(
                f"cannot reach Turkle at {self.url} ({exc})", field="prolific.turkle_url"
            ) from None

    def json(self, method: str, path: str, data: dict | None = None) -> Any:
        """The decoded JSON answer (an object for the create/update calls used here)."""
        return json.loads(self.call(method, path, data))

    def pages(self, path: str) -> list[dict]:
        """Every item of a paginated list (``results``/``next``) or a plain list."""
        out: list[dict] = []
        try:
            page = self.json("GET", path)
        except InputError as exc:
            if "HTTP 404" in str(exc):  # a project's batch list answers 404 when it has none
                return []
            raise
        while True:
            if isinstance(page, list):
                return out + page
            out += page.get("results", [])
            nxt = page.get("next")
            if not nxt:
                return out
            page = json.loads(self._absolute(nxt))

    def _absolute(self, url: str) -> bytes:
        path = url[url.index("/api/") :] if "/api/" in url else url
        return self.call("GET", path)
