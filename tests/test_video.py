"""The MP4 writer: H.264 yuv420p at a constant rate, moov first, atomic rename, no leftovers."""

from __future__ import annotations

import struct
from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest

from rlfd_study.errors import InputError
from rlfd_study.render.video import EncoderSettings, VideoWriter, frame_rate


def _frames(n: int, w: int = 160, h: int = 90):
    """Frame i: mid-grey with a white 16 px square whose left edge is at 4 * i."""
    for i in range(n):
        f = np.full((h, w, 3), 96, np.uint8)
        f[30:46, 4 * i : 4 * i + 16] = 255
        yield f


def _atoms(path: Path) -> list[str]:
    """Top-level MP4 box types in file order."""
    raw, out, off = path.read_bytes(), [], 0
    while off < len(raw):
        size, kind = struct.unpack(">I4s", raw[off : off + 8])
        if size == 1:
            size = struct.unpack(">Q", raw[off + 8 : off + 16])[0]
        out.append(kind.decode("latin-1"))
        off += size
    return out


def test_writes_h264_yuv420p_cfr_with_moov_first(tmp_path):
    path = tmp_path / "clip.mp4"
    with VideoWriter(path, 160, 90, 30, EncoderSettings(crf=18)) as writer:
        for f in _frames(30):
            writer.write(f)
    assert writer.frames == 30
    atoms = _atoms(path)
    assert atoms.index("moov") < atoms.index("mdat"), atoms  # +faststart
    with av.open(str(path)) as c:
        s = c.streams.video[0]
        assert s.codec_context.name == "h264" and s.codec_context.profile == "High"
        assert (s.width, s.height, s.format.name) == (160, 90, "yuv420p")
        assert s.average_rate == 30 and s.frames == 30
        assert float(s.duration * s.time_base) == pytest.approx(1.0)
        pts = [p.pts for p in c.demux(s) if p.pts is not None]
    with av.open(str(path)) as c:
        frames = [fr.to_ndarray(format="rgb24") for fr in c.decode(video=0)]
    steps = np.diff(sorted(pts))
    assert len(set(steps.tolist())) == 1, "constant frame rate: every frame lasts the same"
    assert len(frames) == 30
    # the content survives: the square is where frame i put it
    for i in (0, 12, 29):
        row = frames[i][38, :, 0].astype(int)
        bright = np.flatnonzero(row > 180)
        assert abs(bright[0] - 4 * i) <= 1 and abs(bright[-1] - (4 * i + 15)) <= 1


def test_fractional_rate_is_exact(tmp_path):
    assert frame_rate(29.97) == Fraction(30000, 1001)
    assert frame_rate(25) == 25
    path = tmp_path / "ntsc.mp4"
    with VideoWriter(path, 64, 36, 29.97) as writer:
        for f in _frames(10, 64, 36):
            writer.write(f)
    with av.open(str(path)) as c:
        assert c.streams.video[0].average_rate == Fraction(30000, 1001)


def test_exception_mid_write_leaves_nothing(tmp_path):
    path = tmp_path / "broken.mp4"
    with pytest.raises(RuntimeError, match="boom"):
        with VideoWriter(path, 160, 90, 30) as writer:
            for i, f in enumerate(_frames(20)):
                writer.write(f)
                if i == 10:
                    raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_keyboard_interrupt_leaves_nothing_and_an_old_file_stays(tmp_path):
    path = tmp_path / "keep.mp4"
    path.write_bytes(b"previous complete video")
    with pytest.raises(KeyboardInterrupt):
        with VideoWriter(path, 160, 90, 30) as writer:
            for i, f in enumerate(_frames(20)):
                writer.write(f)
                if i == 5:
                    raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.mp4"]
    assert path.read_bytes() == b"previous complete video"


def test_bad_sizes_and_frames_are_refused(tmp_path):
    with pytest.raises(InputError, match="even"):
        VideoWriter(tmp_path / "x.mp4", 161, 90)
    with pytest.raises(InputError, match="does not exist"):
        VideoWriter(tmp_path / "missing" / "x.mp4", 160, 90).open()
    with pytest.raises(ValueError, match="uint8"):
        with VideoWriter(tmp_path / "y.mp4", 160, 90) as writer:
            writer.write(np.zeros((90, 160, 3), np.float32))
    for fps in (0.0, -30.0, float("nan"), float("inf")):
        with pytest.raises(InputError, match="frame rate"):
            frame_rate(fps)
    with pytest.raises(InputError, match="no frames"):
        with VideoWriter(tmp_path / "z.mp4", 160, 90):
            pass
    assert list(tmp_path.iterdir()) == []
