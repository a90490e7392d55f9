"""H.264 MP4 that every browser plays: PyAV libx264, yuv420p, constant frame rate, +faststart.

:class:`VideoWriter` encodes on a background thread fed by a bounded queue, so the GL
renderer (main thread) and x264 (PyAV releases the GIL while encoding) work at the same
time. The file is written under a hidden temporary name in the destination directory and
renamed only by a clean :meth:`VideoWriter.close`; an exception, Ctrl-C or a kill leaves
nothing under the final name (a killed process may leave its hidden ``.*.part.mp4``, which
the next ``render`` of that stimulus removes). A full disk, a read-only folder or missing
permissions anywhere (open, encode, the final moov rewrite) is an InputError on the video,
with the temporary file removed.
"""

from __future__ import annotations

import os
import queue
import threading
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from rlfd_study.errors import InputError

_STOP = object()


def frame_rate(fps: float) -> Fraction:
    """The exact rational rate for ``fps`` (30 -> 30/1, 29.97 -> 30000/1001)."""
    fps = float(fps)
    if not (fps > 0 and np.isfinite(fps)):
        raise InputError(f"frame rate must be a positive number, got {fps}", field="fps")
    ntsc = round(fps * 1.001)
    if abs(fps - round(fps)) < 1e-6:
        rate = Fraction(round(fps))
    elif abs(fps - ntsc / 1.001) < 5e-3:
        rate = Fraction(ntsc * 1000, 1001)
    else:
        rate = Fraction(fps).limit_denominator(1001)
    if rate <= 0:
        raise InputError(f"frame rate must be positive, got {fps}", field="fps")
    return rate


def temporary_path(path: Path) -> Path:
    """The hidden name a video is written under until it is complete."""
    return path.with_name(f".{path.stem}.{os.getpid()}.part{path.suffix or '.mp4'}")


@dataclass(frozen=True)
class EncoderSettings:
    """How x264 encodes a video.

    ``crf``: x264 quality (lower is better; 18-23 is visually clean for these scenes).
    ``preset``: x264 speed/size trade-off; ``threads``: x264 threads, fixed (default 4)
    rather than automatic, because x264's output depends on its thread count: the same
    frames then give the same bytes on a laptop and on a 64-core server (0 = automatic).
    ``queue_frames``: frames buffered between renderer and encoder. ``nice``: how much
    lower the encoder threads' CPU priority is than the renderer's (Linux; 0 = same).
    """

    crf: int = 20
    preset: str = "veryfast"
    threads: int = 4
    queue_frames: int = 8
    nice: int = 10


class VideoWriter:
    """Write RGB frames (H, W, 3) uint8 to an H.264 MP4 at ``fps`` with the x264 settings of
    ``encoder`` (:class:`EncoderSettings`); use as a context manager."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        width: int,
        height: int,
        fps: float = 30.0,
        encoder: EncoderSettings = EncoderSettings(),
    ) -> None:
        if width <= 0 or height <= 0 or width % 2 or height % 2:
            raise InputError(
                f"video size must be positive and even for yuv420p, got {width}x{height}", field="size"
            )
        self.path = Path(path)
        self.width, self.height = int(width), int(height)
        self.rate = frame_rate(fps)
        self.crf, self.preset = int(encoder.crf), encoder.preset
        self.threads, self.nice = int(encoder.threads), int(encoder.nice)
        self.frames = 0
        self._tmp = temporary_path(self.path)
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=max(1, encoder.queue_frames))
        self._error: BaseException | None = None
        self._container: Any = None
        self._thread: threading.Thread | None = None
        self._closed = False

    # -- lifecycle ------------------------------------------------------------------------
    def open(self) -> VideoWriter:
        import av

        if not self.path.parent.is_dir():
            raise InputError("the output directory does not exist", file=self.path.parent)
        if self.path.is_dir():
            raise InputError("this is a directory; give the .mp4 file to write", file=self.path)
        try:
            self._container = av.open(
                str(self._tmp), mode="w", format="mp4", options={"movflags": "+faststart"}
            )
        except OSError as exc:
            self._tmp.unlink(missing_ok=True)
            raise self._write_error(exc) from None
        except BaseException:  # a stop signal while the container opens
            self._tmp.unlink(missing_ok=True)
            raise
        try:
            self._start_stream()
        except BaseException:  # a stop signal or an error before open() returns: no file is left
            self._discard()
            raise
        return self

    def _start_stream(self) -> None:
        stream = self._container.add_stream(
            "libx264",
            rate=self.rate,
            options={
                "crf": str(self.crf),
                "preset": self.preset,
                "profile": "high",
                "threads": str(self.threads),
            },
        )
        stream.width, stream.height = self.width, self.height
        stream.pix_fmt = "yuv420p"
        stream.time_base = 1 / self.rate
        stream.codec_context.time_base = 1 / self.rate
        self._stream = stream
        self._thread = threading.Thread(
            target=self._encode_loop, name=f"encode {self.path.name}", daemon=True
        )
        self._thread.start()

    def __enter__(self) -> VideoWriter:
        return self.open()

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def _write_error(self, exc: BaseException) -> BaseException:
        """A filesystem error (full disk, read-only, permissions) as an InputError on the video."""
        from rlfd_study.fileio import write_error

        if isinstance(exc, OSError) and exc.errno is not None:
            return write_error(self.path, exc, "cannot write the video")
        return exc

    def write(self, frame: np.ndarray) -> None:
        """Queue one frame (ownership passes to the writer: do not modify it afterwards)."""
        if self._error is not None:
            error = self._error
            self.abort()
            raise self._write_error(error)
        if frame.shape != (self.height, self.width, 3) or frame.dtype != np.uint8:
            raise ValueError(
                f"expected a ({self.height}, {self.width}, 3) uint8 frame, got {frame.shape} {frame.dtype}"
            )
        self._queue.put(frame)

    def close(self) -> Path:
        """Flush the encoder, finish the MP4 (moov first) and rename it to its final name."""
        if self._closed:
            return self.path
        self._finish()
        if self._error is not None:
            self._discard()
            raise self._write_error(self._error)
        try:
            self._container.close()  # writes the moov atom (+faststart rewrites the file): can fill a disk
        except OSError as exc:
            self._container = None
            self._discard()
            raise self._write_error(exc) from None
        self._container = None
        if self.frames == 0:
            self._discard()
            raise InputError("no frames were written", file=self.path)
        try:
            os.replace(self._tmp, self.path)
        except OSError as exc:
            self._discard()
            raise self._write_error(exc) from None
        self._closed = True
        return self.path

    def abort(self) -> None:
        """Stop encoding and delete the temporary file; nothing appears under the final name."""
        if self._closed:
            return
        try:
            self._finish(abandon=True)
        finally:
            self._discard()

    # -- internals ------------------------------------------------------------------------
    def _finish(self, abandon: bool = False) -> None:
        if self._thread is None:
            return
        if abandon:
            self._error = self._error or _Abandoned()
            while True:  # drain so the worker sees the stop marker at once
                try:
                    self._queue.get_nowait()
                except queue.Empty:
                    break
        while self._thread.is_alive():  # the worker may have died on an error with the queue full
            try:
                self._queue.put(_STOP, timeout=0.1)
                break
            except queue.Full:
                continue
        self._thread.join()
        self._thread = None
        if isinstance(self._error, _Abandoned):
            self._error = None

    def _discard(self) -> None:
        self._closed = True
        if self._container is not None:
            try:
                self._container.close()
            except Exception:  # the file is being thrown away
                pass
            self._container = None
        self._tmp.unlink(missing_ok=True)

    def _encode_loop(self) -> None:
        import av

        stream, container = self._stream, self._container
        _lower_thread_priority(self.nice)  # before x264 starts its threads: they inherit it
        try:
            while True:
                item = self._queue.get()
                if item is _STOP:
                    break
                if self._error is not None:
                    continue
                frame = av.VideoFrame.from_ndarray(item, format="rgb24")
                frame.pts = self.frames
                for packet in stream.encode(frame):
                    container.mux(packet)
                self.frames += 1
            if self._error is None:
                for packet in stream.encode(None):
                    container.mux(packet)
        except BaseException as exc:  # re-raised in the producer thread
            self._error = exc
            while True:  # unblock a producer waiting on a full queue
                try:
                    if self._queue.get_nowait() is _STOP:
                        break
                except queue.Empty:
                    break


def _lower_thread_priority(nice: int) -> None:
    """Make the calling thread (and the threads it starts) yield the CPU to the renderer.

    On Linux niceness is per thread; encoding then fills the cores the rasteriser leaves
    idle instead of taking turns with it. A no-op where unsupported.
    """
    if nice <= 0 or not hasattr(os, "setpriority"):
        return
    try:
        tid = threading.get_native_id()
        os.setpriority(os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + nice))
    except OSError:
        pass


class _Abandoned(Exception):
    """Internal marker: the writer was aborted, skip the remaining frames."""
