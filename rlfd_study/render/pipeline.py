"""A motion and a robot trajectory to one MP4: qpos -> frames -> H.264.

:func:`render_clip` draws a :class:`Motion` (the instructor) and a ``RobotTrajectory``
(Pepper) with a :class:`Staging` and :class:`RenderSettings`; it knows nothing of a study
(a condition of a study file is rendered by :mod:`rlfd_study.study.stimulus`). Frames come
from MuJoCo's off-screen renderer in the main thread while :class:`VideoWriter` encodes on
its own thread. The same inputs give the same frames: nothing here draws random numbers.

Beside ``X.mp4`` it writes ``X.poster.png``, and ``X.scene.xml`` (the composed MJCF with its
camera) and ``X.sheet.png`` beside it or in a review folder of their own, only once the video is complete.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any, cast

import numpy as np

from rlfd_study.interrupt import deferred
from rlfd_study.render.cameras import PRESETS, CameraView, camera_view, fit_view
from rlfd_study.render.gl import import_mujoco, make_renderer
from rlfd_study.render.partial import WindowRenderer, moving_windows
from rlfd_study.render.quality import DEFAULT_ANTIALIAS, DEFAULT_SHADOW_SIZE, post_filter
from rlfd_study.render.scene import (
    Actors,
    Scene,
    SceneSpec,
    actor_points,
    add_debug_overlay,
    build_scene,
    write_scene,
)
from rlfd_study.render.sheets import sheet_indices, write_contact_sheet, write_poster
from rlfd_study.render.video import EncoderSettings, VideoWriter
from rlfd_study.robot.model import BasePose, Robot
from rlfd_study.robot.registry import load_robot

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class VideoInfo:
    """What was written (the manifest's columns come from here)."""

    path: Path
    frames: int
    fps: float
    width: int
    height: int
    duration_s: float
    sha256: str
    bytes: int
    scene_xml: Path
    poster: Path
    contact_sheet: Path


def default_actors(motion: Any, distance_m: float, support: Any = None, *, robot: Robot) -> Actors:
    """Actors from the package's own layers: the instructor generated from the motion's
    skeleton (:mod:`rlfd_study.render.instructor`) and ``robot`` at ``distance_m``."""
    from rlfd_study.render.instructor import instructor_qpos, instructor_xml

    inst = instructor_xml(motion.skeleton, prefix="")
    pos, quat = _base_pose(robot.base_pose(distance_m))
    return Actors(
        instructor_xml=inst.standalone(stage=False, props=() if support is None else (support,)),
        instructor_qpos=np.asarray(instructor_qpos(motion), dtype=float),
        robot=robot,
        robot_pos=pos,
        robot_quat=quat,
    )


def _base_pose(pose: BasePose) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    """``robot.base_pose(d)`` (position, yaw about z) as (pos, quat w x y z)."""
    yaw = float(pose.yaw)
    quat = (float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2)))
    return tuple(float(v) for v in pose.pos), quat  # type: ignore[return-value]


def output_paths(out: Path, review_dir: Path | None = None) -> tuple[Path, Path, Path]:
    """``X.mp4`` -> (``X.scene.xml``, ``X.poster.png``, ``X.sheet.png``): the poster beside the
    video (it is hosted with it), the scene and contact sheet in ``review_dir`` (default: beside
    it too; a study keeps them apart, since they show the condition)."""
    stem = out.with_suffix("")
    review = Path(review_dir) / stem.name if review_dir is not None else stem
    return Path(f"{review}.scene.xml"), Path(f"{stem}.poster.png"), Path(f"{review}.sheet.png")


@dataclass(frozen=True)
class RenderSettings:
    """How a clip is rendered and encoded (the frame, the H.264 settings, the render quality).

    ``fps`` defaults to the motion's rate; ``debug_overlay`` draws the particles and the
    attention point."""

    width: int = 1280
    height: int = 720
    fps: float | None = None
    crf: int = 20
    preset: str = "veryfast"
    antialias: str = DEFAULT_ANTIALIAS
    shadow_size: int = DEFAULT_SHADOW_SIZE
    debug_overlay: bool = False

    def encoder(self) -> EncoderSettings:
        """The x264 settings of these settings."""
        return EncoderSettings(crf=self.crf, preset=self.preset)


@dataclass(frozen=True)
class Staging:
    """Who stands on the stage and where it is filmed from.

    ``camera``: a preset name (fitted, see :func:`stimulus_scene`) or a :class:`CameraView`
    (used as given); ``robot`` stands ``distance_m`` from the instructor (default: the
    registry's default robot); ``actors``: who is filmed (:func:`stimulus_scene` needs them;
    :func:`render_clip` defaults them to :func:`default_actors` of the motion and ``robot``);
    ``include_robot=False`` leaves the robot out (the instructor-alone clip)."""

    camera: Any = "staged"
    distance_m: float = 2.0
    actors: Actors | None = None
    include_robot: bool = True
    robot: Robot = field(default_factory=load_robot)


def stimulus_scene(staging: Staging, settings: RenderSettings = RenderSettings()) -> Scene:
    """The scene of ``staging.actors`` at the frame size and quality of ``settings``. A preset
    camera is fitted (moved back along its line of sight) so the instructor over the whole
    clip and the robot at full reach (``robot.envelope``) stay whole in the frame; it depends on
    the motion only, so all modes of a skill share it. ``include_robot=False`` (the
    instructor-alone clip) fits the camera with the robot as always, then leaves it out: the
    same staging, framing and light as the robot videos."""
    actors = staging.actors
    if actors is None:
        raise ValueError("stimulus_scene needs the staging's actors")
    camera = staging.camera
    view = camera if isinstance(camera, CameraView) else camera_view(camera, staging.distance_m)
    spec = SceneSpec(actors, view, settings, staging.distance_m)
    scene = build_scene(spec)
    if view.name not in PRESETS:
        return scene if staging.include_robot else build_scene(replace(spec, include_robot=False))
    fitted = fit_view(
        view, actor_points(scene, _envelope_qpos(scene, actors)), settings.width, settings.height
    )
    if not staging.include_robot:
        return build_scene(replace(spec, camera=fitted, include_robot=False))
    return scene if fitted == view else build_scene(replace(spec, camera=fitted))


def _envelope_qpos(scene: Scene, actors: Actors) -> np.ndarray:
    """The frames the camera fit keeps in view: about 120 instructor frames over the clip,
    each with one of the robot's envelope poses in turn (every pose at least once): the fit
    uses these, never the trajectory, so every mode of a skill gets the same camera."""
    inst = np.asarray(actors.instructor_qpos, dtype=float)
    inst = inst[:: max(1, len(inst) // 120)]
    poses = actors.robot.envelope
    robot = SimpleNamespace(angles=poses[np.arange(len(inst)) % len(poses)])
    qpos = frame_qpos(scene, replace(actors, instructor_qpos=inst), robot)
    if len(inst) < len(poses):  # every envelope pose at least once
        qpos = np.concatenate(
            [
                qpos,
                frame_qpos(
                    scene,
                    replace(actors, instructor_qpos=inst[[0] * len(poses)]),
                    SimpleNamespace(angles=poses),
                ),
            ]
        )
    return qpos


def frame_qpos(scene: Scene, actors: Actors, trajectory: Any) -> np.ndarray:
    """Every frame's full ``qpos`` (T, nq): instructor block from the motion, the robot's
    joints from the trajectory, everything else at the model's rest pose."""
    angles = np.asarray(trajectory.angles, dtype=float)
    inst = np.asarray(actors.instructor_qpos, dtype=float)
    if len(angles) != len(inst):
        raise ValueError(f"robot trajectory has {len(angles)} frames but the motion has {len(inst)}")
    block = scene.instructor_qpos
    if inst.shape[1] != block.stop - block.start:
        raise ValueError(
            f"instructor qpos has {inst.shape[1]} columns; the scene's instructor has {block.stop - block.start}"
        )
    qpos = np.repeat(scene.model.qpos0[None, :], len(inst), axis=0)
    qpos[:, block] = inst
    valid = scene.robot_qpos >= 0
    qpos[:, scene.robot_qpos[valid]] = angles[:, valid]
    return qpos


def render_frames(
    scene: Scene, qpos: np.ndarray, settings: RenderSettings = RenderSettings(), trajectory: Any = None
) -> Iterator[np.ndarray]:
    """Yield one (height, width, 3) uint8 frame per row of ``qpos`` (a new array each),
    through the ``settings.antialias`` post filter if it has one; ``settings.debug_overlay``
    draws the particles and attention point of ``trajectory`` (when given) on every frame."""
    mujoco = import_mujoco()
    model = scene.model
    data = mujoco.MjData(model)
    cam = scene.camera_id
    width, height = settings.width, settings.height
    overlay = _overlay(scene, trajectory) if settings.debug_overlay else None
    edge_filter = post_filter(settings.antialias)
    renderer = make_renderer(model, width, height)
    # after the first frame, only the window where it can differ from the frame before is rendered
    frames = WindowRenderer(
        renderer,
        width,
        height,
        None if settings.debug_overlay else moving_windows(scene, qpos, width, height),
    )
    try:
        for t in range(qpos.shape[0]):
            data.qpos[:] = qpos[t]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            renderer.update_scene(data, camera=cam)
            if overlay is not None:
                overlay(renderer.scene, data, t)
            yield frames.render() if edge_filter is None else edge_filter(frames.render())
    finally:
        renderer.close()


def _overlay(scene: Scene, trajectory: Any) -> Callable[[Any, Any, int], None] | None:
    """Frame ``t``'s debug overlay drawn into an ``MjvScene`` (the particle clouds, the
    attention point and the gaze ray from the robot's head); None without a trajectory."""
    if trajectory is None:
        return None
    particles = getattr(trajectory, "particles", None)
    targets = np.asarray(trajectory.attention_point, float)

    def draw(mjv_scene: Any, data: Any, t: int) -> None:
        head = data.site_xpos[scene.gaze_site].copy() if scene.gaze_site >= 0 else None
        add_debug_overlay(
            mjv_scene,
            particles=None if particles is None else np.asarray(particles[t]),
            attention_point=targets[t],
            head_pos=head,
        )

    return draw


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def render_clip(
    motion: Any,
    trajectory: Any,
    out: str | os.PathLike[str],
    settings: RenderSettings = RenderSettings(),
    staging: Staging = Staging(),
    *,
    progress: Progress | None = None,
    review_dir: str | os.PathLike[str] | None = None,
) -> VideoInfo:
    """Render ``motion`` (instructor) and ``trajectory`` (the robot) to ``out`` (an .mp4);
    the scene and contact sheet go to ``review_dir`` (None: beside the video, as the poster).

    ``motion`` is at the render rate (``settings.fps`` defaults to ``motion.fps``).
    ``staging.actors`` defaults to :func:`default_actors` of ``staging.robot``. ``staging.include_robot=False``
    renders the instructor alone (``trajectory`` may be None). Returns the
    :class:`VideoInfo` of the written file.
    """
    out = Path(out)
    paths = output_paths(out, None if review_dir is None else Path(review_dir))
    fps = float(motion.fps if settings.fps is None else settings.fps)
    if abs(fps - float(motion.fps)) > 1e-6:
        raise ValueError(f"the motion is at {motion.fps} fps but the video at {fps}: resample it first")
    settings = replace(settings, fps=fps)
    actors = staging.actors or default_actors(motion, staging.distance_m, robot=staging.robot)
    scene = stimulus_scene(replace(staging, actors=actors), settings)
    if trajectory is None:
        trajectory = _standing_still(actors.robot, len(actors.instructor_qpos))
        settings = replace(settings, debug_overlay=False)
    qpos = frame_qpos(scene, actors, trajectory)
    writer = VideoWriter(out, settings.width, settings.height, fps, settings.encoder()).open()
    closed = False
    try:
        kept = _encode(writer, scene, qpos, trajectory, settings, progress)
        # the last step finishes whole, even when a stop signal comes (it is held until the
        # row is recorded): the scene, poster and sheet first, the MP4 renamed into place last,
        # so a video under its final name always has its poster
        with deferred():
            _write_sidecars(scene, kept, fps, paths)
            writer.close()
            closed = True
            return _video_info(out, writer.frames, settings, paths)
    except BaseException:
        writer.abort()
        if not closed:  # the video failed: leave no poster, sheet or scene without it
            for side in paths:
                side.unlink(missing_ok=True)
        raise


def _standing_still(robot: Robot, frames: int) -> SimpleNamespace:
    """A trajectory that holds the robot at its rest pose (the instructor-alone clip)."""
    return SimpleNamespace(angles=np.repeat(robot.rest_pose[None, :], frames, axis=0))


def _encode(
    writer: VideoWriter,
    scene: Scene,
    qpos: np.ndarray,
    trajectory: Any,
    settings: RenderSettings,
    progress: Progress | None,
) -> dict[int, np.ndarray]:
    """Render and encode every frame; return the frames the poster and contact sheet use."""
    total = qpos.shape[0]
    keep = set(int(i) for i in sheet_indices(total))
    kept: dict[int, np.ndarray] = {}
    frames = render_frames(scene, qpos, settings, trajectory)
    for t, frame in enumerate(frames):
        writer.write(frame)  # the renderer returns a fresh array per frame: no copy needed
        if t in keep:
            kept[t] = frame
        if progress is not None:
            progress(t + 1, total)
    return kept


def _write_sidecars(
    scene: Scene, kept: dict[int, np.ndarray], fps: float, paths: tuple[Path, Path, Path]
) -> None:
    """``X.scene.xml``, ``X.poster.png`` (the first frame) and ``X.sheet.png`` (:func:`output_paths`)."""
    scene_path, poster_path, sheet_path = paths
    scene_path.parent.mkdir(parents=True, exist_ok=True)
    write_scene(scene, scene_path)
    write_poster(kept[0], poster_path)
    order = sorted(kept)
    write_contact_sheet([kept[i] for i in order], [i / fps for i in order], sheet_path)


def _video_info(
    out: Path, frames: int, settings: RenderSettings, paths: tuple[Path, Path, Path]
) -> VideoInfo:
    scene_path, poster_path, sheet_path = paths
    fps = float(cast(float, settings.fps))  # render_clip resolved it
    return VideoInfo(
        path=out,
        frames=frames,
        fps=fps,
        width=settings.width,
        height=settings.height,
        duration_s=frames / fps,
        sha256=_sha256(out),
        bytes=out.stat().st_size,
        scene_xml=scene_path,
        poster=poster_path,
        contact_sheet=sheet_path,
    )
