"""The stimulus scene: instructor and robot facing each other in a neutral studio.

:func:`build_scene` composes one MJCF with ``mujoco.MjSpec``: a floor fading into a plain
backdrop, a soft key light with shadows plus a fill light, the stimulus camera, the
instructor attached at the origin (facing +x) and the robot at ``(d, 0, 0)`` facing -x. The
composed model is self-contained (asset files made absolute), so :func:`write_scene`
gives a file MuJoCo's own viewer opens (``python -m mujoco.viewer --mjcf X.scene.xml``).

:func:`add_debug_overlay` draws the attention filter's particle clouds, the attention point
and the gaze ray as user geoms in the renderer's ``MjvScene`` (nothing in the model), so
the same scene serves stimuli (no overlay) and debugging (paper Fig. joint-cloud).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from rlfd_study.errors import InputError
from rlfd_study.render.cameras import CAMERA_NAME, CameraView
from rlfd_study.render.gl import import_mujoco
from rlfd_study.render.quality import msaa_samples

if TYPE_CHECKING:
    from rlfd_study.robot.model import Robot

#: Shadow settings against shadow acne (tests/test_shading.py measures it on a zoomed shirt).
#: MuJoCo renders the key light's shadow map with an orthographic frustum +-shadowclip x
#: extent wide and the camera's depth range (znear..zfar x extent), and offsets the depth by
#: a fixed number of depth-buffer units: a long depth range turns that fixed offset into a
#: bias of millimetres (fewer specks on lit cloth), and a frustum just over both actors and
#: their floor shadows (+-1.8 m about the midpoint) makes its texels finer (smooth shadow
#: edges instead of a saw-tooth). The far plane lies beyond the fogged floor: nothing
#: visible changes (0.1 % of pixels, all in the shadows). The key light stands high, behind
#: the audience and a little behind the instructor (its axis meets the floor at the actors'
#: midpoint): lit from straight across the camera side, the shadow of an arm hanging by the
#: body streaks the side of the shirt (acne on 1-3 % of the shirt in a zoomed frame, < 1 % now).
ZFAR = 5000
SHADOWCLIP = 0.6
#: half the thickness (m) of the floor: a box whose top face is z = 0, not a plane. MuJoCo draws
#: a plane as a grid of small quads (its third size), and in the key light's shadow map that
#: grid shadows the floor itself at isolated texels: a dark speck of a pixel or two on the
#: floor in every frame (near (300, 262) of the 640x360 staged boxing stimulus); a box's face
#: casts none and looks the same everywhere else (tests/test_shading.py)
FLOOR_HALF_M = 0.05
INSTRUCTOR_PREFIX = "instructor/"
#: at most this many particles per tracked joint are drawn by the debug overlay
MAX_PARTICLES_DRAWN = 40
#: the debug overlay draws each particle cloud this many times wider than it is
CLOUD_SCALE = 8.0

_STAGE = """<mujoco model="rlfd-study stimulus">
  <compiler angle="radian"/>
  <option timestep="0.01"/>
  <statistic center="{cx} 0 0.9" extent="3"/>
  <visual>
    <global offwidth="{width}" offheight="{height}" fovy="{fovy}"/>
    <quality shadowsize="{shadow}" offsamples="{samples}"/>
    <headlight ambient="0.34 0.34 0.35" diffuse="0.16 0.16 0.16" specular="0 0 0"/>
    <map znear="0.02" zfar="{zfar}" shadowclip="{shadowclip}" haze="0.3" fogstart="7" fogend="22"/>
    <rgba haze="0.80 0.81 0.83 1" fog="0.80 0.81 0.83 1"/>
  </visual>
  <asset>
    <texture name="backdrop" type="skybox" builtin="gradient" rgb1="0.87 0.88 0.90" rgb2="0.74 0.75 0.77" width="256" height="256"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.70 0.705 0.71" rgb2="0.675 0.68 0.685" width="256" height="256"/>
    <material name="floor" texture="floor" texuniform="true" texrepeat="0.5 0.5" specular="0.1"/>
  </asset>
  <worldbody>
    <light name="key" pos="{kx} -2.0 6.0" dir="1.5 2.0 -6.0" directional="true" castshadow="true"
           diffuse="0.60 0.59 0.56" specular="0.12 0.12 0.12"/>
    <light name="fill" pos="{fx} 3.0 3.0" dir="-0.5 -3.0 -2.0" directional="true" castshadow="false"
           diffuse="0.24 0.25 0.27" specular="0 0 0"/>
    <geom name="floor" type="box" size="30 30 {floor_half}" pos="0 0 -{floor_half}" material="floor" contype="0" conaffinity="0"/>
    <camera name="{camera}" pos="{cam_pos}" xyaxes="{cam_xyaxes}" fovy="{fovy}"/>
  </worldbody>
</mujoco>
"""


@dataclass
class Scene:
    """A compiled stimulus scene and where each actor's joints sit in ``qpos``."""

    model: Any  # mujoco.MjModel
    xml: str  # the self-contained MJCF (what write_scene writes)
    camera: CameraView
    instructor_qpos: slice  # the block instructor_qpos(motion) fills
    robot_qpos: np.ndarray  # (n_joints,) qpos address per robot joint (-1: the robot is left out)
    robot_qpos0: np.ndarray  # the robot's qpos block at rest (frames copy it before setting joints)
    gaze_site: int  # site id of the robot's gaze frame (gaze ray origin), -1 if the model has none
    distance_m: float
    robot_prefix: str  # the name prefix of the robot's bodies (``<robot.name>/``)

    @property
    def camera_id(self) -> int:
        mujoco = import_mujoco()
        return int(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME))


def _f(values: Any) -> str:
    return " ".join(f"{float(v):.6g}" for v in np.ravel(values))


def _absolute_files(spec: Any, base_dir: Path) -> None:
    """Make every asset file path absolute so the composed MJCF loads from anywhere."""
    for group in (spec.meshes, spec.textures, spec.hfields, spec.skins):
        for asset in group:
            file = getattr(asset, "file", "")
            if not file:
                continue
            sub = spec.meshdir if group is spec.meshes else spec.texturedir if group is spec.textures else ""
            path = Path(file)
            if not path.is_absolute():
                path = (base_dir / (sub or "") / path).resolve()
            asset.file = str(path)
    spec.meshdir = ""
    spec.texturedir = ""


def _load_spec(source: str | os.PathLike[str], what: str) -> tuple[Any, Path]:
    """An MjSpec from MJCF text or a file path, and the directory its assets resolve from."""
    mujoco = import_mujoco()
    text = str(source)
    try:
        if text.lstrip().startswith("<"):
            return mujoco.MjSpec.from_string(text), Path.cwd()
        path = Path(text)
        return mujoco.MjSpec.from_file(str(path)), path.resolve().parent
    except Exception as exc:  # MuJoCo's parser errors are ValueError or mujoco.FatalError
        raise InputError(
            f"cannot load the {what} MJCF: {exc}", file=None if text.lstrip().startswith("<") else text
        ) from None


def _joint_block(model: Any, prefix: str) -> slice:
    """The contiguous qpos block of all joints whose names start with ``prefix``."""
    mujoco = import_mujoco()
    addrs = []
    for j in range(model.njnt):
        if model.joint(j).name.startswith(prefix):
            size = {0: 7, 1: 4}.get(int(model.jnt_type[j]), 1)  # free, ball, slide/hinge
            addrs.append((int(model.jnt_qposadr[j]), size))
    if not addrs:
        return slice(0, 0)
    addrs.sort()
    start, stop = addrs[0][0], addrs[-1][0] + addrs[-1][1]
    if stop - start != sum(s for _, s in addrs):
        raise ValueError(f"joints with prefix {prefix!r} are not contiguous in qpos")
    del mujoco
    return slice(start, stop)


@dataclass(frozen=True)
class Actors:
    """The two actors and how to pose them (built from the MoCap and robot layers).

    ``instructor_xml``: standalone MJCF (text or path) without name prefixes;
    ``instructor_qpos``: (T, nq_instructor) per frame; ``robot``: its MJCF
    (``robot.mjcf``), joints (``robot.qpos_addresses``) and gaze site; its base stands at
    ``robot_pos`` with ``robot_quat`` (w, x, y, z), default ``(d, 0, 0)`` facing -x.
    """

    instructor_xml: str
    instructor_qpos: np.ndarray
    robot: Robot
    robot_pos: tuple[float, float, float] | None = None
    robot_quat: tuple[float, float, float, float] | None = None
    extra: dict[str, Any] = field(default_factory=dict)


class FrameSettings(Protocol):
    """The frame size and render quality a scene's off-screen buffer is set up for (what
    :class:`rlfd_study.render.pipeline.RenderSettings` holds): ``antialias`` a
    ``render.antialias`` name (or True = 4x MSAA, False = none) and ``shadow_size`` set
    MuJoCo's ``<quality offsamples shadowsize>`` (:mod:`rlfd_study.render.quality`)."""

    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def antialias(self) -> bool | str: ...
    @property
    def shadow_size(self) -> int: ...


@dataclass(frozen=True)
class SceneSpec:
    """What one stimulus scene is composed of: the two actors (their standalone MJCF models
    get the name prefixes ``instructor/`` and ``<robot.name>/`` here), the camera, the frame and
    quality, the robot's distance (its default base ``(d, 0, 0)`` facing -x) and whether the
    robot is in it (``include_robot=False``: the instructor-alone clip, same stage and camera)."""

    actors: Actors
    camera: CameraView
    frame: FrameSettings
    distance_m: float = 2.0
    include_robot: bool = True


def build_scene(spec: SceneSpec) -> Scene:
    """Compose and compile the stimulus scene of ``spec``."""
    mujoco = import_mujoco()
    stage = mujoco.MjSpec.from_string(_stage_xml(spec))
    _attach_actors(stage, spec)
    try:
        model = stage.compile()
    except Exception as exc:
        raise InputError(f"the composed stimulus scene does not compile: {exc}") from None
    return _scene_of(model, stage.to_xml(), spec)


def _stage_xml(spec: SceneSpec) -> str:
    """The studio (floor, backdrop, lights, camera) for this camera, frame and quality; the
    lights and the shadow frustum are centred between the actors."""
    d = float(spec.distance_m)
    camera, frame = spec.camera, spec.frame
    return _STAGE.format(
        width=int(frame.width),
        height=int(frame.height),
        fovy=f"{camera.fovy:.6g}",
        cx=f"{d / 2:.6g}",
        kx=f"{d / 2 - 1.5:.6g}",
        fx=f"{d / 2 + 0.5:.6g}",
        samples=msaa_samples(frame.antialias),
        shadow=int(frame.shadow_size),
        zfar=ZFAR,
        shadowclip=SHADOWCLIP,
        floor_half=FLOOR_HALF_M,
        camera=CAMERA_NAME,
        cam_pos=_f(camera.position),
        cam_xyaxes=_f(camera.xyaxes()),
    )


def _attach_actors(stage: Any, spec: SceneSpec) -> None:
    """Attach the instructor at the origin and (unless left out) the robot at its base pose,
    each under its name prefix, with asset files made absolute so the MJCF loads anywhere."""
    actors = spec.actors
    child_i, dir_i = _load_spec(actors.instructor_xml, "instructor")
    child_r, dir_r = _load_spec(str(actors.robot.mjcf), "robot")
    _absolute_files(child_i, dir_i)
    _absolute_files(child_r, dir_r)
    stage.attach(child_i, prefix=INSTRUCTOR_PREFIX, frame=stage.worldbody.add_frame())
    pos = (float(spec.distance_m), 0.0, 0.0) if actors.robot_pos is None else tuple(actors.robot_pos)
    quat = (0.0, 0.0, 0.0, 1.0) if actors.robot_quat is None else tuple(actors.robot_quat)
    if spec.include_robot:
        stage.attach(
            child_r,
            prefix=actors.robot.prefix,
            frame=stage.worldbody.add_frame(pos=list(pos), quat=list(quat)),
        )
        if actors.robot.platform_m > 0:
            _add_platform(stage, (pos[0], pos[1]), float(pos[2]), quat)


#: the table a small robot stands on (``Robot.platform_m`` > 0): half sizes of its top (m,
#: along and across the line between the actors), the top's thickness, the legs' radius and
#: inset, and its colour (light wood, darker than the floor)
PLATFORM_HALF = (0.30, 0.40)
PLATFORM_TOP = 0.025
PLATFORM_LEG = (0.022, 0.05)
PLATFORM_RGBA = (0.66, 0.53, 0.40, 1.0)


def _add_platform(
    stage: Any, centre: tuple[float, float], height: float, quat: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
) -> None:
    """A table under the robot's base (its top at ``height``), turned as the robot (``quat``),
    not part of the actors (the camera fit frames the robot on it; the instructor-alone clip
    has neither)."""
    mujoco = import_mujoco()
    body = stage.worldbody.add_body(name="platform", pos=[centre[0], centre[1], 0.0], quat=list(quat))
    hx, hy = PLATFORM_HALF
    common = dict(contype=0, conaffinity=0, rgba=list(PLATFORM_RGBA))
    body.add_geom(
        name="platform/top",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, PLATFORM_TOP / 2],
        pos=[0.0, 0.0, height - PLATFORM_TOP / 2],
        **common,
    )
    r, inset = PLATFORM_LEG
    leg_h = (height - PLATFORM_TOP) / 2
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        body.add_geom(
            name=f"platform/leg{i}",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[r, leg_h, 0.0],
            pos=[sx * (hx - inset), sy * (hy - inset), leg_h],
            **common,
        )


def _scene_of(model: Any, xml: str, spec: SceneSpec) -> Scene:
    """The compiled model with where each actor's joints and the robot's gaze site sit."""
    mujoco = import_mujoco()
    robot = spec.actors.robot
    prefix = robot.prefix
    addrs = np.asarray(
        robot.qpos_addresses(model, prefix) if spec.include_robot else [-1] * robot.n_joints, dtype=int
    )
    block = _joint_block(model, prefix)
    gaze = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + robot.gaze_site))
    return Scene(
        model=model,
        xml=xml,
        camera=spec.camera,
        instructor_qpos=_joint_block(model, INSTRUCTOR_PREFIX),
        robot_qpos=addrs,
        robot_qpos0=model.qpos0[block].copy() if block.stop else np.zeros(0),
        gaze_site=gaze,
        distance_m=float(spec.distance_m),
        robot_prefix=prefix,
    )


def write_scene(scene: Scene, path: str | os.PathLike[str]) -> Path:
    """Write the composed MJCF (temporary name in the same directory, then rename)."""
    from rlfd_study.fileio import atomic_write_text

    return atomic_write_text(path, scene.xml)


_PALETTE = np.array(
    [
        [0.12, 0.47, 0.71],
        [1.00, 0.50, 0.05],
        [0.17, 0.63, 0.17],
        [0.84, 0.15, 0.16],
        [0.58, 0.40, 0.74],
        [0.55, 0.34, 0.29],
        [0.89, 0.47, 0.76],
        [0.74, 0.74, 0.13],
    ]
)


def add_debug_overlay(
    mjv_scene: Any,
    *,
    particles: np.ndarray | None,
    attention_point: np.ndarray,
    head_pos: np.ndarray | None,
    max_particles: int = MAX_PARTICLES_DRAWN,
    cloud_scale: float = CLOUD_SCALE,
) -> int:
    """Append the overlay for one frame to ``mjv_scene`` (after ``update_scene``).

    ``particles``: (n_tracked, M, 3) world positions or None; each cloud is drawn as up to
    ``max_particles`` small translucent spheres in its joint's colour (an even stride
    through the cloud, so the same particles are drawn every frame), spread ``cloud_scale``
    times about the cloud's mean: the clouds are millimetres to centimetres wide and would
    hide inside the limbs. ``attention_point``: (3,) world, NaN for none; drawn as a red
    sphere with the gaze ray from ``head_pos``.
    Returns the number of geoms added (stops quietly when the scene is full).
    """
    mujoco = import_mujoco()
    sphere, line = int(mujoco.mjtGeom.mjGEOM_SPHERE), int(mujoco.mjtGeom.mjGEOM_LINE)
    geoms: list[tuple[int, np.ndarray, np.ndarray, np.ndarray | None]] = [
        (sphere, p, rgba, None) for p, rgba in _cloud_spheres(particles, max_particles, cloud_scale)
    ]
    target = np.asarray(attention_point, dtype=float)
    if np.all(np.isfinite(target)):
        geoms.append((sphere, target, np.array([0.9, 0.1, 0.1, 0.6]), None))
        if head_pos is not None:
            geoms.append((line, np.asarray(head_pos, float), np.array([0.9, 0.1, 0.1, 0.9]), target))
    return _append_geoms(mjv_scene, geoms)


def _cloud_spheres(
    particles: np.ndarray | None, max_particles: int, cloud_scale: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """(position, rgba) of each particle drawn: an even stride through each joint's cloud,
    spread ``cloud_scale`` times about its mean, translucent in the joint's colour."""
    if particles is None or not particles.size:
        return []
    n_tracked, m = particles.shape[:2]
    idx = np.linspace(0, m - 1, min(m, max_particles)).astype(int)
    shown = np.asarray(particles[:, idx], dtype=float)  # (n_tracked, k, 3)
    mean = shown.mean(axis=1, keepdims=True)
    shown = mean + cloud_scale * (shown - mean)
    colours = np.concatenate(
        [_PALETTE[np.arange(n_tracked) % len(_PALETTE)], np.full((n_tracked, 1), 0.35)], axis=1
    )
    return [(p, colours[j]) for j in range(n_tracked) for p in shown[j]]


def _append_geoms(mjv_scene: Any, geoms: list[tuple[int, np.ndarray, np.ndarray, np.ndarray | None]]) -> int:
    """Add (kind, pos, rgba, line end or None) decor geoms while the scene has room; how many."""
    mujoco = import_mujoco()
    eye = np.eye(3).ravel()
    added = 0
    for kind, pos, rgba, to in geoms:
        if mjv_scene.ngeom >= mjv_scene.maxgeom:
            break
        g = mjv_scene.geoms[mjv_scene.ngeom]
        size = np.array([0.014 if rgba[3] < 0.5 else 0.05, 0, 0])
        mujoco.mjv_initGeom(g, kind, size, pos, eye, rgba.astype(np.float32))
        if to is not None:
            mujoco.mjv_connector(g, kind, 3.0, pos, to)
        g.category = int(mujoco.mjtCatBit.mjCAT_DECOR)
        mjv_scene.ngeom += 1
        added += 1
    return added


@dataclass(frozen=True)
class ActorGeoms:
    """Both actors' geoms as segments with a padding: capsules and cylinders by their two end
    centres (``half`` along the geom's z axis) and their radius, spheres by their centre and
    radius, every other geom by its centre and bounding radius."""

    ids: np.ndarray
    kind: np.ndarray
    half: np.ndarray
    pad: np.ndarray


def actor_geoms(model: Any, robot_prefix: str) -> ActorGeoms:
    """The :class:`ActorGeoms` of every geom on an ``instructor/`` or ``robot_prefix`` body."""
    mujoco = import_mujoco()
    names = [model.body(b).name for b in range(model.nbody)]
    actor_body = np.array([n.startswith((INSTRUCTOR_PREFIX, robot_prefix)) for n in names])
    ids = np.flatnonzero(actor_body[model.geom_bodyid])
    kind = model.geom_type[ids]
    size = model.geom_size[ids]
    long = np.isin(kind, [int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)])
    sphere = kind == int(mujoco.mjtGeom.mjGEOM_SPHERE)
    half = np.where(long, size[:, 1], 0.0)
    pad = np.where(long | sphere, size[:, 0], model.geom_rbound[ids])
    return ActorGeoms(ids=ids, kind=kind, half=half, pad=pad)


def geom_ends(model: Any, data: Any, geoms: ActorGeoms, qpos: np.ndarray) -> Iterator[np.ndarray]:
    """Both end centres (n_geoms, 3) of every geom on every frame of ``qpos``, posed in
    ``data`` (left at the last frame's kinematics)."""
    mujoco = import_mujoco()
    for q in np.atleast_2d(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        centre = data.geom_xpos[geoms.ids]
        axis = data.geom_xmat[geoms.ids].reshape(-1, 3, 3)[:, :, 2] * geoms.half[:, None]
        yield centre + axis
        yield centre - axis


def actor_points(scene: Scene, qpos: np.ndarray) -> np.ndarray:
    """World points (N, 3) bounding both actors' geoms over the frames ``qpos`` (F, nq):
    capsule/cylinder end caps, sphere tops and bottoms, other geoms by their bounding radius.
    What :func:`rlfd_study.render.cameras.fit_view` keeps inside the frame."""
    mujoco = import_mujoco()
    model = scene.model
    geoms = actor_geoms(model, scene.robot_prefix)
    up = np.array([0.0, 0.0, 1.0])
    out = []
    for end in geom_ends(model, mujoco.MjData(model), geoms, qpos):
        out.append(end + geoms.pad[:, None] * up)
        out.append(end - geoms.pad[:, None] * up)
    pts = np.concatenate(out)
    pts[:, 2] = np.maximum(pts[:, 2], 0.0)  # nothing below the floor needs to be seen
    return pts
