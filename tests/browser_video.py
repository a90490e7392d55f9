"""Shared by the browser tests: play one ``<video>`` of a page (or a frame) to its end."""

from __future__ import annotations

#: resolves on the video's ``ended``, rejects on a media error or a refused ``play()``
_PLAY_TO_END = """id => new Promise((resolve, reject) => {
    const v = document.getElementById(id);
    v.addEventListener('ended', () => resolve(), {once: true});
    v.addEventListener('error', () => reject(new Error('video error ' + (v.error && v.error.code))));
    v.muted = true;
    v.play().catch(reject);
})"""


def play_to_end(page, element_id: str) -> None:
    """Play the muted video ``element_id`` in ``page`` (a Playwright page or frame) to its end."""
    page.evaluate(_PLAY_TO_END, element_id)
