"""A real round trip through Turkle (the open-source MTurk clone labs run in house).

The test starts Turkle (Django, its own sqlite database in tmp) on 127.0.0.1, creates a
project from ``hit_layout_main.html`` and a batch from ``mturk_batch_main.csv`` through
Turkle's REST API, lets two workers in Debian's chromium watch every video of their HIT
to the end (the instructor clip, then the robot video, served with posters from a local
static server) and answer everything, downloads Turkle's results CSV and runs
``rlfd-study analyze`` on it: no AssignmentStatus column, integer ids, Turkle's own
``Answer.csrfmiddlewaretoken`` column. Offline; about 30-60 s.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import browser_video
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.survey.preview import LocalServer

pytestmark = [pytest.mark.browser, pytest.mark.timeout(240)]
turkle = pytest.importorskip("turkle", reason="Turkle is in the dev extra (pip install -e '.[dev]')")

SKILLS = ("boxing", "rowing", "swimming", "frisbee")
WORKERS = ("worker1", "worker2")
PASSWORD = "rlfd-test-password-1"

SITE_SETTINGS = """
SECRET_KEY = "rlfd-study test site, 127.0.0.1 only"
DEBUG = False
ALLOWED_HOSTS = ["127.0.0.1", "localhost"]
X_FRAME_OPTIONS = "SAMEORIGIN"
STATIC_URL = "/static/"
DATABASES = {"default": {"ENGINE": "django.db.backends.sqlite3", "NAME": DB}}
DEFAULT_AUTO_FIELD = "django.db.models.AutoField"
TIME_ZONE = "UTC"
USE_TZ = True
USE_I18N = True
TEMPLATES = [{
    "BACKEND": "django.template.backends.django.DjangoTemplates", "DIRS": [], "APP_DIRS": True,
    "OPTIONS": {"context_processors": [
        "django.contrib.auth.context_processors.auth", "django.template.context_processors.request",
        "django.template.context_processors.static", "django.contrib.messages.context_processors.messages",
        "turkle.utils.turkle_vars"]},
}]
MIDDLEWARE = (
    "django.middleware.common.CommonMiddleware", "django.contrib.sessions.middleware.SessionMiddleware",
    "django.middleware.csrf.CsrfViewMiddleware", "django.contrib.auth.middleware.AuthenticationMiddleware",
    "django.contrib.messages.middleware.MessageMiddleware", "django.middleware.clickjacking.XFrameOptionsMiddleware",
)
ROOT_URLCONF = "rlfd_turkle_site.urls"
INSTALLED_APPS = (
    "django.contrib.auth", "django.contrib.contenttypes", "django.contrib.sessions", "django.contrib.messages",
    "django.contrib.staticfiles", "turkle", "django.contrib.admin", "rest_framework", "rest_framework.authtoken",
    "turkle.api", "guardian", "djaa_list_filter2",
)
AUTHENTICATION_BACKENDS = ("django.contrib.auth.backends.ModelBackend", "guardian.backends.ObjectPermissionBackend")
REST_FRAMEWORK = {
    "DEFAULT_PERMISSION_CLASSES": ["rest_framework.permissions.IsAuthenticated"],
    "DEFAULT_AUTHENTICATION_CLASSES": ["rest_framework.authentication.SessionAuthentication",
                                       "rest_framework.authentication.TokenAuthentication"],
}
DATA_UPLOAD_MAX_MEMORY_SIZE = FILE_UPLOAD_MAX_MEMORY_SIZE = 104857600
TURKLE_TEMPLATE_LIMIT = 64
TURKLE_AUTO_ACCEPT_DEFAULT = False
LOGIN_URL = "login"
LOGIN_REDIRECT_URL = "index"
LOGOUT_REDIRECT_URL = "index"
LOGGING = {"version": 1, "handlers": {"console": {"class": "logging.StreamHandler"}},
           "loggers": {"django.request": {"handlers": ["console"], "level": "ERROR"}}}
"""

SITE_URLS = """
from django.contrib import admin
from django.urls import include, path

urlpatterns = [
    path("admin/", admin.site.urls),
    path("api/", include("turkle.api.urls")),
    path("", include("django.contrib.auth.urls")),
    path("", include("turkle.urls")),
]
"""

# One process: migrate, the admin's API token, then serve (static files too) until killed.
SERVE = """
import json, sys
import django
django.setup()
from django.core.management import call_command
from django.contrib.auth.models import User
from rest_framework.authtoken.models import Token
call_command("migrate", verbosity=0, interactive=False)
admin = User.objects.create_superuser("admin", "admin@example.org", sys.argv[2])
print(json.dumps({"token": Token.objects.create(user=admin).key}), flush=True)
call_command("runserver", sys.argv[1], use_reloader=False, insecure_serving=True, skip_checks=True)
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tiny_mp4(path: Path, shade: int) -> None:
    """A 1 s, 64x64 H.264 MP4 (yuv420p, +faststart), as the stimuli are encoded."""
    import av

    with av.open(str(path), "w", options={"movflags": "+faststart"}) as container:
        stream = container.add_stream("libx264", rate=24)
        stream.width = stream.height = 64
        stream.pix_fmt = "yuv420p"
        for i in range(24):
            frame = av.VideoFrame.from_ndarray(
                np.full((64, 64, 3), (shade + i * 4) % 256, np.uint8), format="rgb24"
            )
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)


class Turkle:
    """Turkle on 127.0.0.1 with its REST API (token auth)."""

    def __init__(self, root: Path, local_settings: str = "") -> None:
        """``local_settings``: lines after the site's settings, as a lab's local_settings.py adds them."""
        site = root / "rlfd_turkle_site"
        site.mkdir()
        (site / "__init__.py").write_text("")
        (site / "settings.py").write_text(
            f"DB = {str(root / 'turkle.sqlite3')!r}\n" + SITE_SETTINGS + local_settings
        )
        (site / "urls.py").write_text(SITE_URLS)
        self.port = _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = dict(
            os.environ,
            DJANGO_SETTINGS_MODULE="rlfd_turkle_site.settings",
            PYTHONPATH=os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]),
        )
        self.log = (root / "turkle.log").open("w")
        self.proc = subprocess.Popen(
            [sys.executable, "-c", SERVE, f"127.0.0.1:{self.port}", PASSWORD],
            stdout=subprocess.PIPE,
            stderr=self.log,
            text=True,
            env=env,
            cwd=root,
        )
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"Turkle did not start: {(root / 'turkle.log').read_text()[-2000:]}")
        self.token = json.loads(line)["token"]
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=0.5):
                    return
            except OSError:
                time.sleep(0.2)
        raise RuntimeError("Turkle's server did not open its port")

    def api(self, method: str, path: str, data: dict | None = None) -> bytes:
        req = urllib.request.Request(
            self.url + path,
            method=method,
            data=None if data is None else json.dumps(data).encode(),
            headers={"Authorization": f"Token {self.token}", "Content-Type": "application/json"},
        )
        try:
            with urllib.request.urlopen(req, timeout=30) as resp:
                return resp.read()
        except urllib.error.HTTPError as exc:
            self.log.flush()
            raise AssertionError(
                f"Turkle {method} {path}: {exc.code} {exc.read()[:1000]!r}\n"
                f"{Path(self.log.name).read_text()[-3000:]}"
            ) from None

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


def _study(tmp: Path, base_url: str) -> Path:
    skills = "\n".join(f"  {s}: {{file: x.bvh}}" for s in SKILLS)
    path = tmp / "study.yaml"
    path.write_text(
        f"name: turkle-roundtrip\nseed: 5\nskills:\n{skills}\npilot: null\nmain: {{participants: 8}}\n"
        f'output: {{dir: out, stimuli_base_url: "{base_url}"}}\n',
        encoding="utf-8",
    )
    return path


def _do_hit(page, turkle_url: str, batch_id: int, worker: str, seed: int) -> dict[str, str]:
    """Log in, accept the next task, watch every video to the end, answer everything, submit."""
    page.goto(f"{turkle_url}/login/")
    page.fill("input[name=username]", worker)
    page.fill("input[name=password]", PASSWORD)
    with page.expect_navigation():
        page.click("form[action$='/login/'] button")
    assert "/login" not in page.url, page.content()[:2000]
    page.goto(f"{turkle_url}/batch/{batch_id}/accept_next_task/")
    assert "/task/" in page.url, (page.url, page.locator("body").inner_text()[:1500])
    frame = page.wait_for_selector("#task_assignment_iframe", state="attached").content_frame()
    answers = answer_everything(frame, worker, seed)
    with page.expect_navigation():
        frame.click("#submitButton")
    return answers


def answer_everything(frame, worker: str, seed: int) -> dict[str, str]:
    """In Turkle's task frame: demographics and screening, each session's coach then robot video
    to the end, every question (ratings drawn from ``seed``); returns what was given, by field."""
    rng = np.random.default_rng(seed)
    frame.wait_for_selector("#rlfd-survey")
    assert frame.locator("#submitButton").is_disabled()
    answers: dict[str, str] = {}
    frame.fill("#rlfd-age", str(25 + seed))
    frame.check("input[name=gender][value=male]")
    for name in ("screen_taught_robot", "screen_took_pilot"):
        frame.check(f"input[name={name}][value=no]")
    items = json.loads(frame.locator("#rlfd-survey-config").text_content())["items"]
    for k in range(1, 5):
        frame.wait_for_function(f"() => !document.getElementById('rlfd-instructor-step-{k}').hidden")
        assert frame.locator(f"#rlfd-video-wrap-{k}").is_hidden(), "the robot video waits for the coach"
        for which in ("instructor", "video"):
            browser_video.play_to_end(frame, f"rlfd-{which}-{k}")
            if which == "instructor":
                frame.wait_for_function(f"() => !document.getElementById('rlfd-robot-step-{k}').hidden")
        frame.wait_for_function(f"() => !document.getElementById('rlfd-questions-{k}').hidden")
        for item in items:
            name = f"s{k}_{item['id']}"
            if item["kind"] == "text":
                answers[name] = f"Session {k}: the robot followed the coach's arms ({worker})."
                frame.fill(f"textarea[name={name}]", answers[name])
            else:
                answers[name] = str(int(rng.integers(1, 8)))
                frame.check(f"input[name={name}][value='{answers[name]}']")
    frame.wait_for_function("() => !document.getElementById('submitButton').disabled")
    return answers


def analyze_export(results_csv: Path, study: Path, out: Path, analysis: Path):
    """``rlfd-study analyze`` of a platform's results export against the study's assignments."""
    return CliRunner().invoke(
        app,
        [
            "analyze",
            str(results_csv),
            "--study",
            str(study),
            "--assignments",
            str(out / "assignments.csv"),
            "--out",
            str(analysis),
        ],
    )


def test_turkle_round_trip(tmp_path: Path, chromium_path: str) -> None:
    from playwright.sync_api import sync_playwright

    runner = CliRunner()
    with LocalServer() as static:
        study = _study(tmp_path, static.url + "/stimuli/")
        out = tmp_path / "out"
        for args in (["counterbalance", str(study)], ["survey", str(study), "--out", str(out / "survey")]):
            result = runner.invoke(app, args)
            assert result.exit_code == 0, result.output
        layout_html = (out / "survey" / "hit_layout_main.html").read_text(encoding="utf-8")
        batch_csv = (out / "mturk_batch_main.csv").read_text(encoding="utf-8")
        batch = pd.read_csv(out / "mturk_batch_main.csv", dtype=str)
        # every URL of the batch is served: tiny real MP4s and PNG posters
        from PIL import Image

        robot, coach, poster = tmp_path / "robot.mp4", tmp_path / "coach.mp4", tmp_path / "poster.png"
        tiny_mp4(robot, 40)
        tiny_mp4(coach, 160)
        Image.new("RGB", (64, 64), (90, 120, 200)).save(poster)
        for column in batch.columns[1:]:
            for url in batch[column]:
                path = url[len(static.url) :]
                static.files[path] = (
                    poster if url.endswith(".png") else coach if "instructor" in column else robot
                )
        server = Turkle(tmp_path)
        try:
            project = json.loads(
                server.api(
                    "POST",
                    "/api/projects/",
                    {
                        "name": "rlfd main study",
                        "filename": "hit_layout_main.html",
                        "html_template": layout_html,
                    },
                )
            )
            created = json.loads(
                server.api(
                    "POST",
                    "/api/batches/",
                    {
                        "name": "main",
                        "project": project["id"],
                        "filename": "mturk_batch_main.csv",
                        "csv_text": batch_csv,
                    },
                )
            )
            for worker in WORKERS:
                server.api("POST", "/api/users/", {"username": worker, "password": PASSWORD})
            given = {}
            with sync_playwright() as pw:
                browser = pw.chromium.launch(
                    executable_path=chromium_path,
                    args=["--no-sandbox", "--autoplay-policy=no-user-gesture-required"],
                )
                try:
                    for i, worker in enumerate(WORKERS):
                        context = browser.new_context(viewport={"width": 1100, "height": 900})
                        page = context.new_page()
                        page.set_default_timeout(20000)
                        given[worker] = _do_hit(page, server.url, created["id"], worker, seed=i)
                        context.close()
                finally:
                    browser.close()
            progress = json.loads(server.api("GET", f"/api/batches/{created['id']}/progress/"))
            assert progress["total_finished_tasks"] == len(WORKERS)
            results_csv = tmp_path / "turkle_results.csv"
            results_csv.write_bytes(server.api("GET", f"/api/batches/{created['id']}/results/"))
        finally:
            server.stop()

    frame = pd.read_csv(results_csv, dtype=str)
    assert "AssignmentStatus" not in frame.columns and frame["WorkerId"].str.fullmatch(r"\d+").all()
    result = analyze_export(results_csv, study, out, tmp_path / "analysis")
    assert result.exit_code == 0, result.output
    assert result.output.count("no AssignmentStatus column") == 1
    assert "main: 2 responses analysed, 0 excluded" in result.output
    ratings = pd.read_csv(tmp_path / "analysis" / "ratings.csv")
    assert len(ratings) == 2 * 4 * 7  # 2 workers x 4 sessions x 7 analysed Likert items
    by_worker = dict(zip(frame["Turkle.Username"], frame["AssignmentId"].astype(int)))
    for worker, answers in given.items():
        mine = ratings[ratings["AssignmentId"] == by_worker[worker]]
        for row in mine.itertuples():
            assert str(int(row.rating)) == answers[f"s{row.session}_{row.measure}"]
    assert "SIMULATED" not in (tmp_path / "analysis" / "report.md").read_text()
