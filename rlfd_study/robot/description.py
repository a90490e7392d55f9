"""A robot's ``robot.yaml``: its joint table, rest pose, joint roles, envelope and QA groups.

The file sits in the robot's folder beside its MJCF, scene and correspondence (whose names
it gives); :func:`read_description` checks it and returns a :class:`Description`, every
problem an InputError at the file, line and key. The robot's forward kinematics is code
(:mod:`.registry` pairs the two into a :class:`~.model.Robot`). Keys: ``name``, ``title``,
``mjcf`` or ``urdf`` (exactly one: a URDF is converted by :mod:`.urdf`), ``scene``, ``correspondence``, ``root_body``, ``gaze_site``, ``joints`` (name:
[lower, upper, velocity], array order), ``rest`` (name: angle, every joint), ``chains``
(``head``: yaw, pitch; ``left_arm``/``right_arm``: shoulder pitch, roll, elbow yaw, roll;
``trunk``: pitch, roll; an arm or the trunk may be ``[]``), ``envelope`` (a list of rest-pose
changes), ``groups`` (name: joints), ``fk_bodies`` (FK point -> MJCF body) and, optional,
``staging`` (``platform_m``: the height of the table it stands on in a stimulus;
``downstage_m``: how far toward the audience it stands, turned to the instructor) and ``scene``
(default: the MJCF). See ``rlfd_study/data/robots/pepper/robot.yaml`` and ``.../nao/robot.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rlfd_study.errors import InputError

if TYPE_CHECKING:
    from rlfd_study.robot.model import Kinematics, Robot

_FILES = ("mjcf", "scene", "correspondence")
#: the keys that name the robot's model: exactly one of them
_MODEL_KEYS = ("mjcf", "urdf")
_NAMES = ("name", "title", "root_body", "gaze_site")
#: chain -> the joint counts it may have (an arm or the trunk may be absent: [])
_CHAINS = {"head": (2,), "left_arm": (4, 0), "right_arm": (4, 0), "trunk": (2, 0)}
_KEYS = (*_NAMES, *_FILES, "joints", "rest", "chains", "envelope", "groups", "fk_bodies")
#: keys a robot.yaml may leave out, and their defaults (scene: the MJCF itself)
_OPTIONAL: dict[str, object] = {"scene": None, "staging": {}, "urdf": None}
_STAGING = ("platform_m", "downstage_m")


@dataclass(frozen=True)
class Description:
    """The checked contents of one ``robot.yaml`` (paths resolved against its folder;
    chains and groups as lists of joint indices, ready for fancy indexing)."""

    name: str
    title: str
    root_body: str
    gaze_site: str
    mjcf: Path
    scene: Path
    correspondence: Path
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    rest_pose: np.ndarray
    chains: dict[str, list[int]]
    envelope: np.ndarray
    groups: dict[str, list[int]]
    fk_bodies: dict[str, str]
    platform_m: float = 0.0
    downstage_m: float = 0.0
    #: the files of the folder it is built from: robot.yaml, its MJCF or URDF (and the URDF's meshes)
    files: tuple[Path, ...] = ()
    #: the URDF robot.yaml names (``mjcf`` is then the converted MJCF), or None
    urdf: Path | None = None

    @property
    def arms(self) -> dict[str, list[int]]:
        """The arm chains by side (``L``, ``R``), as :class:`~.model.Robot` holds them."""
        return {"L": self.chains["left_arm"], "R": self.chains["right_arm"]}

    def robot(self, kinematics: Kinematics) -> Robot:
        """The :class:`~.model.Robot` of this description with ``kinematics`` (the one place a
        description's fields become a robot's)."""
        from rlfd_study.robot.model import Robot

        return Robot(
            name=self.name,
            title=self.title,
            joint_names=self.joint_names,
            lower=self.lower,
            upper=self.upper,
            velocity=self.velocity,
            mjcf=self.mjcf,
            scene=self.scene,
            correspondence=self.correspondence,
            root_body=self.root_body,
            gaze_site=self.gaze_site,
            head=self.chains["head"],
            arms=self.arms,
            trunk=self.chains["trunk"],
            rest_pose=self.rest_pose,
            envelope=self.envelope,
            groups=self.groups,
            fk_bodies=self.fk_bodies,
            kinematics=kinematics,
            platform_m=self.platform_m,
            downstage_m=self.downstage_m,
            files=self.files,
        )

    @property
    def index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.joint_names)}


class _Reader:
    """Checks of one file: every problem raised as an InputError at its key's line."""

    def __init__(self, path: Path, lines: Any) -> None:
        self.path, self.lines = path, lines

    def fail(self, loc: tuple, message: str) -> InputError:
        field = ".".join(str(p) for p in loc)
        return InputError(message, file=self.path, line=self.lines.line(loc), field=field)

    def number(self, value: Any, loc: tuple, unit: str = "radians") -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(loc, f"expected a number ({unit}), got {value!r}")
        return float(value)

    def mapping(self, value: Any, loc: tuple) -> dict:
        if not isinstance(value, dict) or not value:
            raise self.fail(loc, "expected a non-empty mapping")
        return value

    def joints_of(self, value: Any, loc: tuple, index: dict[str, int], empty: bool = False) -> list[int]:
        if empty and value == []:
            return []
        if not isinstance(value, list) or not value:
            raise self.fail(loc, "expected a non-empty list of joint names")
        for name in value:
            if name not in index:
                raise self.fail(loc, f"unknown joint {name!r}; expected one of {', '.join(index)}")
        return [index[n] for n in value]


def read_description(path: str | Path) -> Description:
    """Read and check ``robot.yaml`` at ``path``."""
    from rlfd_study.yamlload import load_with_lines

    path = Path(path)
    data, lines = load_with_lines(path, "robot description")
    r = _Reader(path, lines)
    data = r.mapping(data, ())
    unknown = sorted(set(data) - set(_KEYS) - set(_OPTIONAL))
    if unknown:
        raise r.fail((unknown[0],), f"unknown keys {unknown}; expected {', '.join((*_KEYS, *_OPTIONAL))}")
    data = {**_OPTIONAL, **data}
    given = [k for k in _MODEL_KEYS if data.get(k) is not None]
    if len(given) != 1:
        raise r.fail(
            (given[-1],) if given else (),
            "give the robot's model as mjcf: (an MJCF file) or urdf: (a URDF, converted), exactly one",
        )
    model_key = given[0]
    if model_key == "urdf":
        if data["scene"] is not None:
            raise r.fail(("scene",), "a URDF folder's scene is its converted MJCF: leave scene out")
        data["mjcf"] = data["urdf"]  # checked as a file below, then converted
    if data["scene"] is None:
        data["scene"] = data.get("mjcf")
    missing = [k for k in _KEYS if k not in data]
    if missing:
        raise r.fail((), f"missing keys {missing}")
    names: dict[str, Any] = {k: str(data[k]) for k in _NAMES}  # Description's str fields, by name
    files: dict[str, Any] = {k: (path.parent / str(data[k])).resolve() for k in _FILES}  # its Path fields
    for k, f in files.items():
        if not f.is_file():
            key = model_key if k in ("mjcf", "scene") and model_key == "urdf" else k
            raise r.fail((key,), f"{f} not found (a path relative to {path.parent})")
    urdf_file = None
    sources: tuple[Path, ...] = (files["mjcf"], path.resolve())
    if model_key == "urdf":
        from rlfd_study.robot import urdf

        urdf_file = files["mjcf"]
        sources = (urdf_file, path.resolve(), *urdf.mesh_files(urdf_file))
        files["mjcf"] = files["scene"] = urdf.cached_mjcf(urdf_file, [names["gaze_site"]])
    table = r.mapping(data["joints"], ("joints",))
    index = {str(n): i for i, n in enumerate(table)}
    limits = []
    for n, row in table.items():
        if not isinstance(row, list) or len(row) != 3:
            raise r.fail(("joints", n), "expected [lower, upper, velocity]")
        lo, hi, vel = (r.number(v, ("joints", n)) for v in row)
        if not lo <= hi or not vel > 0:
            raise r.fail(("joints", n), f"expected lower <= upper and a positive velocity, got {row}")
        limits.append((lo, hi, vel))
    lower, upper, velocity = (np.array(col) for col in zip(*limits))
    rest = _pose(r, data["rest"], ("rest",), index, None)
    if not np.all((lower <= rest) & (rest <= upper)):
        raise r.fail(("rest",), "the rest pose must lie within the joint limits")
    chains = r.mapping(data["chains"], ("chains",))
    if set(chains) != set(_CHAINS):
        raise r.fail(("chains",), f"expected the chains {', '.join(_CHAINS)}")
    chain_idx = {}
    for k, sizes in _CHAINS.items():
        chain_idx[k] = r.joints_of(chains[k], ("chains", k), index, empty=0 in sizes)
        if len(chain_idx[k]) not in sizes:
            raise r.fail(("chains", k), f"expected {' or '.join(map(str, sizes))} joints")
    if not isinstance(data["envelope"], list) or not data["envelope"]:
        raise r.fail(("envelope",), "expected a non-empty list of rest-pose changes")
    envelope = np.stack([_pose(r, p, ("envelope", i), index, rest) for i, p in enumerate(data["envelope"])])
    groups = {
        str(g): r.joints_of(v, ("groups", g), index)
        for g, v in r.mapping(data["groups"], ("groups",)).items()
    }
    from rlfd_study.robot.model import BodyPoints

    staging = data["staging"] if data["staging"] is not None else {}
    if not isinstance(staging, dict) or set(staging) - set(_STAGING):
        raise r.fail(("staging",), f"expected a mapping with the keys {', '.join(_STAGING)}")
    platform_m = r.number(staging.get("platform_m", 0.0), ("staging", "platform_m"), "m")
    if not 0 <= platform_m <= 2:
        raise r.fail(("staging", "platform_m"), f"expected a height from 0 to 2 m, got {platform_m}")
    downstage_m = r.number(staging.get("downstage_m", 0.0), ("staging", "downstage_m"), "m")
    if not 0 <= downstage_m <= 2:
        raise r.fail(("staging", "downstage_m"), f"expected a distance from 0 to 2 m, got {downstage_m}")
    fk_bodies = {str(k): str(v) for k, v in r.mapping(data["fk_bodies"], ("fk_bodies",)).items()}
    for k in fk_bodies:
        if k not in BodyPoints._fields:
            raise r.fail(
                ("fk_bodies", k), f"not a point of the FK; expected one of {', '.join(BodyPoints._fields)}"
            )
    return Description(
        **names,
        **files,
        joint_names=tuple(index),
        lower=lower,
        upper=upper,
        velocity=velocity,
        rest_pose=rest,
        chains=chain_idx,
        envelope=envelope,
        groups=groups,
        fk_bodies=fk_bodies,
        platform_m=platform_m,
        downstage_m=downstage_m,
        files=sources,
        urdf=urdf_file,
    )


def _pose(r: _Reader, value: Any, loc: tuple, index: dict[str, int], base: np.ndarray | None) -> np.ndarray:
    """A pose from ``{joint: angle}``: every joint given (``base`` None), or ``base`` with
    the given joints changed."""
    if not isinstance(value, dict):
        raise r.fail(loc, "expected a mapping of joint names to angles")
    out = np.full(len(index), np.nan) if base is None else base.copy()
    for name, angle in value.items():
        if name not in index:
            raise r.fail(loc, f"unknown joint {name!r}; expected one of {', '.join(index)}")
        out[index[name]] = r.number(angle, (*loc, name))
    if np.isnan(out).any():
        raise r.fail(loc, "expected an angle for every joint")
    return out
