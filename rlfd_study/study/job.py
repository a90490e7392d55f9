"""One stimulus of a ``render`` run: render it (:mod:`rlfd_study.study.stimulus`) and make its
manifest row. The run (:mod:`rlfd_study.study.run`) calls it in its own process with one job,
each worker of :mod:`rlfd_study.study.workers` with several."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from rlfd_study.study.pilot_delay import pilot_sha256
from rlfd_study.study.plan import INSTRUCTOR, REVIEW_DIR, Stimulus

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig


def camera_name(cfg: StudyConfig) -> str:
    """The manifest's ``camera`` cell: the preset name, or ``custom:`` and the camera as JSON."""
    cam = cfg.render.camera
    return (
        cam if isinstance(cam, str) else "custom:" + json.dumps(cam.model_dump(mode="json"), sort_keys=True)
    )


def manifest_row(cfg: StudyConfig, stim: Stimulus, info, out: Path) -> dict:
    """The stimuli.csv row of a rendered stimulus (``info``: its VideoInfo)."""
    robot = stim.role != INSTRUCTOR
    return {
        "stimulus_id": stim.stimulus_id,
        "file": os.path.relpath(Path(info.path).resolve(), out.resolve()),
        "sha256": info.sha256,
        "bytes": int(info.bytes),
        "frames": int(info.frames),
        "fps": float(info.fps),
        "width": int(info.width),
        "height": int(info.height),
        "duration_s": float(info.duration_s),
        "phase": stim.phase,
        "skill": stim.skill,
        "mode": stim.mode if robot else "",
        "delay_s": float(stim.delay_s) if robot else None,
        "camera": camera_name(cfg),
        "seed": int(stim.seed),
        "inputs_sha256": stim.inputs_sha256,
        "role": stim.role,
        "clip": stim.clip,
        "stand_in": stim.stand_in or "",
        "preset": cfg.engagement.preset if robot else "",
        "pilot_sha256": pilot_sha256(cfg) if robot and stim.phase == "main" else "",
    }


def render_one(
    cfg: StudyConfig, stim: Stimulus, out: Path, progress: Callable[[int, int], None] | None = None
) -> dict:
    """Render one stimulus to ``out/videos/<id>.mp4`` (with its poster; the contact sheet and
    scene into ``out/review/``) and return its manifest row."""
    from rlfd_study.study import stimulus

    target = out / stim.file
    review = out / REVIEW_DIR
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from rlfd_study.fileio import write_error

        raise write_error(target.parent, exc, "cannot create the videos folder") from None
    if stim.role == INSTRUCTOR:
        info = stimulus.render_instructor(cfg, stim.skill, target, progress=progress, review_dir=review)
    else:
        request = stimulus.StimulusRequest(stim.skill, stim.mode, stim.delay_s, stim.seed)
        info = stimulus.render_stimulus(cfg, request, target, progress=progress, review_dir=review)
    return manifest_row(cfg, stim, info, out)


def copy_video(cfg: StudyConfig, source_row: dict, twin: Stimulus, out: Path) -> dict:
    """Make ``twin`` from the finished video of ``source_row`` (a stimulus with the same content
    hash, :mod:`rlfd_study.study.shared_videos`): its MP4 and poster in ``videos/``, its scene
    and contact sheet in ``review/``, each copied under the twin's id and renamed into place,
    the MP4 last (as a render leaves them); returns the twin's manifest row."""
    import shutil
    from types import SimpleNamespace

    from rlfd_study.fileio import atomic_path, write_error
    from rlfd_study.render.pipeline import output_paths

    source = out / source_row["file"]
    target = out / twin.file
    review = out / REVIEW_DIR
    pairs = list(zip(output_paths(source, review), output_paths(target, review)))
    try:
        for src, dst in [*pairs, (source, target)]:
            if src.is_file():  # a folder rendered before review/ had its own may lack a scene
                with atomic_path(dst) as tmp:
                    shutil.copyfile(src, tmp)
    except OSError as exc:
        raise write_error(target, exc, "cannot copy the video") from None
    keys = ("sha256", "bytes", "frames", "fps", "width", "height", "duration_s")
    info = SimpleNamespace(path=target, **{k: source_row[k] for k in keys})
    return manifest_row(cfg, twin, info, out)
