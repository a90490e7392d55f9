"""A robot's arms against the rest of its own body, read from its MJCF (any robot): the one
home of which geoms are an arm's, which are the body's and which pairs of them count.

The arm geoms of a side are those of the bodies at and below that arm's first joint; the body
geoms are every other geom of the robot. A pair already sinking more than :data:`DEPTH_M` into
each other in the rest pose (the shoulder in its socket) is left out. QA measures the pairs
exactly, frame by frame, with MuJoCo (:mod:`rlfd_study.qa.body_contact`); imitation needs the
depth of many candidate poses at once, so :func:`arm_depth` measures it in numpy on the same
geoms: each arm geom as a row of spheres, each body geom by its signed distance (a mesh by its
convex hull), the frames from the MJCF's own chain (:func:`.chain_kinematics.link_frames`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from rlfd_study.robot.chain_kinematics import _Link, _quat_matrix, link_frames, read_links

#: how deep an arm geom must sink into the body to count (m): more than the graze of a surface
DEPTH_M = 0.01
#: the distance beyond which MuJoCo does not measure two geoms further (m)
DIST_MAX = 0.05
#: poses measured at once by :func:`arm_depth` (bounds its memory)
_CHUNK = 2048

# MuJoCo's geom type codes (mjtGeom)
_SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = 2, 3, 4, 5, 6, 7


@dataclass(frozen=True, eq=False)
class _Shape:
    """One body geom for the signed distance: its link row, pose in the link, type, size and
    (a mesh) its hull's face planes ``(F, 4)``: inside where ``n . p + d <= 0``."""

    link: int
    pos: np.ndarray
    rot: np.ndarray
    kind: int
    size: np.ndarray
    planes: np.ndarray | None


@dataclass(frozen=True, eq=False)
class _Spheres:
    """One side's arm geoms as spheres: link row, centre in the link, radius, geom id."""

    link: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    geom: np.ndarray


@dataclass(frozen=True, eq=False)
class ArmBodyGeoms:
    """The compiled MJCF and what collides in it: ``addr`` the qpos address of each joint (the
    robot's order), ``arm`` side -> its geom ids, ``body`` the other geom ids, ``pairs`` the
    (arm geom, body geom) pairs apart in the rest pose; the numpy model for :func:`arm_depth`."""

    model: Any
    addr: np.ndarray
    arm: Mapping[str, tuple[int, ...]]
    body: tuple[int, ...]
    pairs: tuple[tuple[int, int], ...]
    links: tuple[_Link, ...]
    shapes: tuple[_Shape, ...]
    spheres: Mapping[str, _Spheres]
    #: side -> (spheres, shapes) bool: the pairs of :attr:`pairs` that the numpy measure also
    #: finds apart in the rest pose
    allowed: Mapping[str, np.ndarray]


def arm_body_geoms(robot) -> ArmBodyGeoms:
    """The arm and body geoms of ``robot`` (a :class:`~.model.Robot`; read once per MJCF)."""
    arms = {side: robot.joint_names[cols[0]] for side, cols in robot.arms.items() if cols}
    return _read(
        str(robot.mjcf), tuple(arms.items()), tuple(robot.joint_names), tuple(map(float, robot.rest_pose))
    )


def _subtree(model, body: int) -> set[int]:
    """``body`` and every body below it."""
    below = {body}
    for b in range(body + 1, model.nbody):
        if int(model.body_parentid[b]) in below:
            below.add(b)
    return below


@functools.lru_cache(maxsize=4)
def _read(
    mjcf: str, first: tuple[tuple[str, str], ...], joints: tuple[str, ...], rest: tuple[float, ...]
) -> ArmBodyGeoms:
    import mujoco

    from rlfd_study.robot.mjcf import load_model, qpos_addresses

    model = load_model(mjcf)
    arm_bodies = {side: _subtree(model, int(model.jnt_bodyid[model.joint(j).id])) for side, j in first}
    every_arm = set().union(*arm_bodies.values()) if arm_bodies else set()
    arm = {
        s: tuple(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in b)
        for s, b in arm_bodies.items()
    }
    body = tuple(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) not in every_arm | {0})
    addr = qpos_addresses(model, joints)
    data = mujoco.MjData(model)
    data.qpos[addr] = rest
    mujoco.mj_kinematics(model, data)
    fromto = np.zeros(6)
    pairs = tuple(
        (a, b)
        for side in arm
        for a in arm[side]
        for b in body
        if mujoco.mj_geomDistance(model, data, a, b, DIST_MAX, fromto) > -DEPTH_M
    )
    links = read_links(model, joints)
    shapes = tuple(_shape(model, g) for g in body)
    spheres = {side: _arm_spheres(model, geoms) for side, geoms in arm.items()}
    pair_set, rest_pose = set(pairs), np.asarray(rest, dtype=float)[None]
    allowed = {}
    for side, sph in spheres.items():
        paired = np.array([[(int(a), b) in pair_set for b in body] for a in sph.geom], dtype=bool)
        allowed[side] = paired & (_sphere_depths(links, shapes, sph, rest_pose)[0] < DEPTH_M)
    return ArmBodyGeoms(model, addr, arm, body, pairs, links, shapes, spheres, allowed)


def _geom_pose(model, g: int) -> tuple[np.ndarray, np.ndarray]:
    return model.geom_pos[g].copy(), _quat_matrix(model.geom_quat[g])


def _shape(model, g: int) -> _Shape:
    from scipy.spatial import ConvexHull

    pos, rot = _geom_pose(model, g)
    kind, size, planes = int(model.geom_type[g]), model.geom_size[g].copy(), None
    if kind == _MESH:
        m = int(model.geom_dataid[g])
        start, n = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
        planes = ConvexHull(model.mesh_vert[start : start + n]).equations
    elif kind not in (_SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX):
        kind, size = _BOX, model.geom_aabb[g][3:].copy()  # anything else: its bounding box
        pos = pos + rot @ model.geom_aabb[g][:3]
    return _Shape(int(model.geom_bodyid[g]) - 1, pos, rot, kind, size, planes)


def _arm_spheres(model, geoms: tuple[int, ...]) -> _Spheres:
    """Each arm geom as spheres: a sphere as itself, a capsule or cylinder as a row along its
    axis (spaced by its radius), a box, ellipsoid or mesh as a grid filling its box."""
    link, centre, radius, gid = [], [], [], []
    for g in geoms:
        pos, rot = _geom_pose(model, g)
        kind, size = int(model.geom_type[g]), model.geom_size[g]
        if kind == _SPHERE:
            local, r = np.zeros((1, 3)), float(size[0])
        elif kind in (_CAPSULE, _CYLINDER):
            r = float(size[0])
            half = float(size[1]) if kind == _CAPSULE else max(float(size[1]) - r, 0.0)
            z = np.linspace(-half, half, int(np.ceil(2 * half / r)) + 1)
            local = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
        else:
            half_box = size.copy() if kind in (_BOX, _ELLIPSOID) else model.geom_aabb[g][3:].copy()
            if kind not in (_BOX, _ELLIPSOID):
                pos = pos + rot @ model.geom_aabb[g][:3]
            r = float(np.min(half_box))
            axes = [np.linspace(-(h - r), h - r, int(np.ceil(2 * (h - r) / r)) + 1) for h in half_box]
            local = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        link += [int(model.geom_bodyid[g]) - 1] * len(local)
        centre.append(pos + local @ rot.T)
        radius += [r] * len(local)
        gid += [g] * len(local)
    return _Spheres(np.array(link), np.concatenate(centre), np.array(radius), np.array(gid))


def _signed_distance(shape: _Shape, p: np.ndarray) -> np.ndarray:
    """Signed distance (...) of points ``p`` (..., 3) in the shape's own frame (negative inside;
    an ellipsoid's is a bound, exact on its surface; a mesh's is exact inside its hull)."""
    s = shape.size
    if shape.kind == _SPHERE:
        return np.linalg.norm(p, axis=-1) - s[0]
    if shape.kind == _CAPSULE:
        axis = np.zeros_like(p)
        axis[..., 2] = np.clip(p[..., 2], -s[1], s[1])
        return np.linalg.norm(p - axis, axis=-1) - s[0]
    if shape.kind == _CYLINDER:
        d = np.stack([np.hypot(p[..., 0], p[..., 1]) - s[0], np.abs(p[..., 2]) - s[1]], axis=-1)
        return np.minimum(d.max(axis=-1), 0.0) + np.linalg.norm(np.maximum(d, 0.0), axis=-1)
    if shape.kind == _BOX:
        q = np.abs(p) - s
        return np.minimum(q.max(axis=-1), 0.0) + np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    if shape.kind == _ELLIPSOID:
        k0 = np.linalg.norm(p / s, axis=-1)
        k1 = np.linalg.norm(p / s**2, axis=-1)
        return np.where(k1 > 1e-12, k0 * (k0 - 1.0) / np.maximum(k1, 1e-12), -float(np.min(s)))
    planes = shape.planes if shape.planes is not None else np.zeros((1, 4))
    return (p @ planes[:, :3].T + planes[:, 3]).max(axis=-1)


def _sphere_depths(
    links: tuple[_Link, ...], shapes: tuple[_Shape, ...], sph: _Spheres, angles: np.ndarray
) -> np.ndarray:
    """(N, spheres, shapes): how deep each of the spheres ``sph`` sinks into each body geom."""
    frames = link_frames(links, angles)
    centres = np.empty(angles.shape[:1] + sph.centre.shape)
    for row in np.unique(sph.link):
        on = sph.link == row
        rot, pos = frames[row]
        centres[:, on] = pos[:, None] + np.einsum("nij,sj->nsi", rot, sph.centre[on])
    out = np.empty(angles.shape[:1] + (len(sph.radius), len(shapes)))
    for k, shape in enumerate(shapes):
        rot, pos = frames[shape.link]
        g_rot = rot @ shape.rot
        g_pos = pos + np.einsum("nij,j->ni", rot, shape.pos)
        local = np.einsum("nji,nsj->nsi", g_rot, centres - g_pos[:, None])
        out[:, :, k] = sph.radius - _signed_distance(shape, local)
    return out


def arm_depth(geoms: ArmBodyGeoms, side: str, angles: np.ndarray) -> np.ndarray:
    """(N,) how deep (m) ``side``'s arm sinks into the rest of the body at each pose of ``angles``
    (N, n_joints): the deepest sphere of its counted pairs; negative: the clearance."""
    angles = np.asarray(angles, dtype=float).reshape(-1, angles.shape[-1])
    allowed = geoms.allowed[side]
    out = np.full(len(angles), -np.inf)
    for start in range(0, len(angles), _CHUNK):
        d = _sphere_depths(geoms.links, geoms.shapes, geoms.spheres[side], angles[start : start + _CHUNK])
        out[start : start + _CHUNK] = np.where(allowed, d, -np.inf).max(axis=(1, 2))
    return out
