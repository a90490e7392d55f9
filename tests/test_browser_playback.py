"""A rendered stimulus plays to its end in Debian's headless Chromium (what MTurk workers use
most), served over HTTP from 127.0.0.1 like a real stimulus host."""

from __future__ import annotations

import functools
import http.server
import threading
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh"

PAGE = """<!doctype html><html><body>
<video id="v" src="stim.mp4" poster="stim.poster.png" muted playsinline preload="auto"></video>
<script>
  window.result = {ended: false, error: null, duration: null, width: 0, height: 0};
  const v = document.getElementById('v');
  v.addEventListener('loadedmetadata', () => { result.duration = v.duration; result.width = v.videoWidth; result.height = v.videoHeight; });
  v.addEventListener('ended', () => { result.ended = true; result.currentTime = v.currentTime; });
  v.addEventListener('error', () => { result.error = v.error ? v.error.code : 'unknown'; });
  v.play().catch(e => { result.error = String(e); });
</script></body></html>"""


@pytest.fixture()
def served(tmp_path):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(tmp_path))
    handler.log_message = lambda *a, **k: None  # type: ignore[method-assign]
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield tmp_path, f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.browser
@pytest.mark.slow
def test_stimulus_plays_to_the_end_in_chromium(chromium_path, served):
    from playwright.sync_api import sync_playwright

    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render.pipeline import RenderSettings, render_clip

    folder, url = served
    motion = load_motion(DEMO).clip_seconds(0.0, 2.0)
    traj = robot_trajectory(
        motion,
        "AI",
        TrajectorySettings(delay_s=0.5, fps=motion.fps, tracked=["lhand", "rhand"], seed=0, distance_m=2.0),
    )
    info = render_clip(motion, traj, folder / "stim.mp4", RenderSettings(width=320, height=180))
    (folder / "index.html").write_text(PAGE)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium_path, args=["--no-sandbox"], headless=True)
        try:
            page = browser.new_page()
            page.goto(url + "index.html")
            page.wait_for_function("window.result.ended || window.result.error !== null", timeout=30_000)
            result = page.evaluate("window.result")
        finally:
            browser.close()
    assert result["error"] is None, result
    assert result["ended"] is True
    assert (result["width"], result["height"]) == (320, 180)
    assert result["duration"] == pytest.approx(info.duration_s, abs=1 / 30)
    assert result["currentTime"] == pytest.approx(info.duration_s, abs=1 / 30)
