"""A robot folder's URDF -> the MJCF the package needs, converted by MuJoCo's own URDF compiler.

MuJoCo reads a URDF itself: links become bodies (fixed links kept, their names are FK
bodies), revolute and prismatic joints hinges and slides with their ranges (a continuous
joint has none), visual and collision geometry geoms, a visual's material colour the geom's
rgba. What a stimulus scene needs that a URDF does not say is added here:

* the geoms are visual only (contype/conaffinity 0): a link's collision geoms are dropped
  where it has visual ones (the same shape twice would flicker), kept as visuals where not;
* sites: robot.yaml's ``gaze_site`` (and ``head_top``, if the URDF has such a link) names a
  link; the site of that name sits at the link's frame on the nearest moving body (the head
  pitch body, where :class:`~.chain_kinematics.ChainKinematics` reads it);
* the joints' ``<limit velocity>`` as the custom numerics ``velocity/<joint>`` (as in Pepper's
  and NAO's MJCF); bodies without an ``<inertial>`` get a token mass (playback is kinematic).

The MJCF is written once to a cache keyed by the URDF's sha256 (:func:`cache_dir`; never
into the robot's folder), so every layer loads it as a file, like any robot's MJCF. Mesh
files are resolved here (``package://pkg/x`` -> ``x`` or ``pkg/x`` under the folder) and
written into it as absolute paths. :func:`urdf_problems` names what keeps a URDF from
converting (XML, meshes, MuJoCo's own message) for the robot folder's one error.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from rlfd_study.errors import InputError

#: bump when the conversion changes what it writes (the cache key holds it)
CONVERTER_VERSION = 1
#: the link whose frame becomes the ``head_top`` site when the URDF has one
HEAD_TOP = "head_top"
#: mesh formats MuJoCo reads
MESH_SUFFIXES = (".stl", ".obj", ".msh")
#: compiler settings that keep what a scene needs: visual geoms, fixed links, full mesh paths
_COMPILER = {"discardvisual": "false", "fusestatic": "false", "strippath": "false"}
#: the token mass and inertia of a body the URDF gives none (kg, kg m^2)
_BOUND_MASS, _BOUND_INERTIA = 1e-3, 1e-7


def cache_dir() -> Path:
    """Where converted URDFs go: ``$RLFD_CACHE_DIR``, else ``$XDG_CACHE_HOME/rlfd-study``,
    else ``~/.cache/rlfd-study``."""
    env = os.environ.get("RLFD_CACHE_DIR")
    if env:
        return Path(os.path.expanduser(env))
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rlfd-study"


def _line(text: str, needle: str) -> int | None:
    i = text.find(needle)
    return text[:i].count("\n") + 1 if i >= 0 else None


def _parse(path: Path) -> tuple[str, ET.Element | None, list[tuple[str, int | None]]]:
    """The URDF's text, its root (None when it is not XML) and the problems so far."""
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        return text, None, [(f"the URDF is not valid XML: {exc}", exc.position[0])]
    if root.tag != "robot":
        return text, None, [(f"the URDF's root element is <{root.tag}>, expected <robot>", 1)]
    return text, root, []


def _mesh_candidates(filename: str, folder: Path) -> list[Path]:
    """Where a URDF mesh reference may lie: ``package://pkg/x`` -> folder/x, folder/pkg/x;
    ``file://`` and absolute paths as they are; a relative path against the folder."""
    if filename.startswith("package://"):
        pkg, _, rest = filename[len("package://") :].partition("/")
        return [folder / rest, folder / pkg / rest]
    if filename.startswith("file://"):
        return [Path(filename[len("file://") :])]
    p = Path(filename)
    return [p] if p.is_absolute() else [folder / p]


def _meshes(
    root: ET.Element, text: str, folder: Path
) -> tuple[dict[str, Path], list[tuple[str, int | None]]]:
    """Each mesh reference -> its file, and a problem for each one missing or unreadable."""
    found: dict[str, Path] = {}
    problems: list[tuple[str, int | None]] = []
    for link in root.iter("link"):
        for mesh in link.iter("mesh"):
            name = mesh.get("filename", "")
            if name in found:
                continue
            line = _line(text, f'"{name}"')
            hits = [p for p in _mesh_candidates(name, folder) if p.is_file()]
            where = ", ".join(str(p) for p in _mesh_candidates(name, folder))
            if not hits:
                problems.append(
                    (f"link {link.get('name')!r}: mesh {name!r} not found (looked for {where})", line)
                )
            elif hits[0].suffix.lower() not in MESH_SUFFIXES:
                problems.append(
                    (
                        f"link {link.get('name')!r}: mesh {name!r} is {hits[0].suffix or 'no'} format; "
                        f"MuJoCo reads {', '.join(MESH_SUFFIXES)} (convert it, e.g. to STL)",
                        line,
                    )
                )
            else:
                found[name] = hits[0].resolve()
    return found, problems


def mesh_files(path: Path) -> list[Path]:
    """The mesh files the URDF at ``path`` uses (those found), in the order it names them."""
    text, root, _ = _parse(path)
    return [] if root is None else list(_meshes(root, text, path.parent)[0].values())


def _mujoco_text(root: ET.Element, meshes: dict[str, Path]) -> str:
    """The URDF as MuJoCo is given it: the compiler settings of :data:`_COMPILER` and every
    mesh reference as an absolute path."""
    ext = root.find("mujoco")
    if ext is None:
        ext = ET.SubElement(root, "mujoco")
    compiler = ext.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(ext, "compiler")
    for k, v in _COMPILER.items():
        compiler.set(k, v)
    compiler.attrib.pop("meshdir", None)
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name in meshes:
            mesh.set("filename", str(meshes[name]))
    return ET.tostring(root, encoding="unicode")


def urdf_problems(path: Path) -> list[tuple[str, int | None]]:
    """What keeps the URDF at ``path`` from converting, each ``(message, line)``: not XML,
    a mesh missing or in a format MuJoCo cannot read, or MuJoCo's own message."""
    text, root, problems = _parse(path)
    if root is None:
        return problems
    meshes, problems = _meshes(root, text, path.parent)
    if problems:
        return problems
    try:
        _spec(root, meshes).compile()
    except Exception as exc:  # MuJoCo's compile error (ValueError), reported as input
        return [(f"MuJoCo cannot read the URDF: {exc}", None)]
    return []


def _spec(root: ET.Element, meshes: dict[str, Path]):
    import mujoco

    spec = mujoco.MjSpec.from_string(_mujoco_text(root, meshes))
    spec.compiler.boundmass = _BOUND_MASS
    spec.compiler.boundinertia = _BOUND_INERTIA
    return spec


def _visual_only(spec) -> None:
    """Drop a body's collision geoms where it has visual ones (MuJoCo marks a URDF visual
    contype = conaffinity = 0, group 1); every geom left is visual only."""
    for body in spec.bodies:
        geoms = list(body.geoms)
        visual = [g for g in geoms if g.contype == 0 and g.conaffinity == 0]
        for g in geoms:
            if visual and g not in visual:
                spec.delete(g)
            else:
                g.contype, g.conaffinity, g.group = 0, 0, 1


def _add_sites(spec, model, links: Sequence[str]) -> None:
    """A site named as each of ``links`` at that link's frame, on its nearest moving body."""
    from scipy.spatial.transform import Rotation

    for name in links:
        b = model.body(name).id
        pos, rot = np.zeros(3), Rotation.identity()
        while b > 0 and model.body_jntnum[b] == 0 and model.body_parentid[b] > 0:
            w, x, y, z = model.body_quat[b]
            local = Rotation.from_quat([x, y, z, w])
            pos = model.body_pos[b] + local.apply(pos)
            rot = local * rot
            b = int(model.body_parentid[b])
        x, y, z, w = rot.as_quat()
        spec.body(model.body(b).name).add_site(name=name, pos=list(pos), quat=[w, x, y, z])


def _add_velocities(spec, root: ET.Element) -> None:
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if (
            limit is not None
            and limit.get("velocity")
            and joint.get("type") in ("revolute", "prismatic", "continuous")
        ):
            spec.add_numeric(name=f"velocity/{joint.get('name')}", data=[float(limit.get("velocity", "0"))])


def to_mjcf(path: Path, sites: Sequence[str]) -> str:
    """The MJCF text of the URDF at ``path`` with the sites ``sites`` (links of it; those it
    lacks are left out) and everything the module docstring lists. InputError with every
    problem of :func:`urdf_problems`."""
    problems = urdf_problems(path)
    if problems:
        raise InputError(problems=[_problem(path, m, line) for m, line in problems])
    text, root, _ = _parse(path)
    assert root is not None
    meshes, _ = _meshes(root, text, path.parent)
    spec = _spec(root, meshes)
    _visual_only(spec)
    model = spec.compile()
    links = {model.body(i).name for i in range(1, model.nbody)}
    _add_sites(spec, model, [s for s in dict.fromkeys([*sites, HEAD_TOP]) if s in links])
    _add_velocities(spec, root)
    spec.compile()
    return spec.to_xml()


def _problem(path: Path, message: str, line: int | None):
    from rlfd_study.errors import Problem

    return Problem(message, str(path), line, None)


def cache_key(path: Path, sites: Sequence[str]) -> str:
    """The converted file's name: the URDF's sha256, then a digest of what else the
    conversion reads (its folder, for the mesh paths; the sites; MuJoCo's and this module's version)."""
    import mujoco

    urdf = hashlib.sha256(path.read_bytes()).hexdigest()
    rest = repr((str(path.resolve().parent), tuple(sites), mujoco.__version__, CONVERTER_VERSION))
    return f"{urdf}-{hashlib.sha256(rest.encode()).hexdigest()[:12]}"


def cached_mjcf(path: Path, sites: Sequence[str]) -> Path:
    """The converted MJCF of the URDF at ``path`` (:func:`to_mjcf`), written once to
    ``cache_dir()/urdf/<key>.xml`` and read from there after; InputError if it cannot be written."""
    from rlfd_study.fileio import atomic_write_text

    out = cache_dir() / "urdf" / f"{cache_key(path, sites)}.xml"
    if out.is_file():
        return out
    text = to_mjcf(path, sites)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out, text)
    except (OSError, InputError) as exc:
        raise InputError(
            f"cannot write the MJCF converted from the URDF to {out.parent} ({exc}); "
            "set RLFD_CACHE_DIR to a writable folder",
            file=path,
        ) from None
    return out
