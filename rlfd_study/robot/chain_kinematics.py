"""Forward kinematics of any robot from its MJCF's frames, in plain numpy: a :class:`~.model.Kinematics`.

A robot folder needs no code: :meth:`ChainKinematics.from_mjcf` reads, once, each body's
parent, offset and orientation and each hinge's axis and anchor from the compiled MJCF, and
:meth:`ChainKinematics.fk` chains them over angle arrays ``(..., n_joints)`` (every function
broadcasts over the leading axes), so engagement and QA never call MuJoCo per frame. The
tests check it against MuJoCo's own FK at random poses.

What it assumes of the model (the checks of :mod:`.folder` name what is missing): the head
chain is a yaw hinge (about the torso's z) then a pitch hinge (about y) whose axes meet at
the neck, and the gaze site sits on the pitch body with its x-axis along that body's x;
each arm chain is shoulder pitch (y), shoulder roll (z), elbow yaw (x), elbow roll (z),
NAOqi's layout, for the closed-form arm angles of the direction method of imitation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.robot.model import BodyPoints
from rlfd_study.robot.naoqi_arm import naoqi_arm_angles


def _axis_rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) by ``angle`` (...) about the unit ``axis`` (3,) (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def _quat_matrix(quat_wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = quat_wxyz
    return Rotation.from_quat([x, y, z, w]).as_matrix()


@dataclass(frozen=True, eq=False)
class _Link:
    """One body of the chain: its parent's row, offset and orientation in the parent, and
    its hinge (joint column, axis and anchor in the body frame), if any."""

    parent: int
    pos: np.ndarray
    rot: np.ndarray
    column: int  # -1: no joint (a fixed body)
    axis: np.ndarray
    anchor: np.ndarray


def read_links(model, joint_names: Sequence[str]) -> tuple[_Link, ...]:
    """Every body of a compiled MJCF but the world, in tree order (row = MuJoCo body id - 1),
    its hinge's column in ``joint_names`` order (-1: a joint not listed, or none)."""
    column = {int(model.joint(n).id): i for i, n in enumerate(joint_names)}
    links = []
    for b in range(1, model.nbody):  # body 0 is the world
        jid = int(model.body_jntadr[b]) if model.body_jntnum[b] == 1 else -1
        links.append(
            _Link(
                parent=int(model.body_parentid[b]) - 1,
                pos=model.body_pos[b].copy(),
                rot=_quat_matrix(model.body_quat[b]),
                column=column.get(jid, -1),
                axis=model.jnt_axis[jid].copy() if jid >= 0 else np.zeros(3),
                anchor=model.jnt_pos[jid].copy() if jid >= 0 else np.zeros(3),
            )
        )
    return tuple(links)


def link_frames(links: Sequence[_Link], angles: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Every link's (rot (..., 3, 3), pos (..., 3)) in the root frame for ``angles (..., n_joints)``."""
    angles = np.asarray(angles, dtype=float)
    lead = angles.shape[:-1]
    out: list[tuple[np.ndarray, np.ndarray]] = []
    for link in links:
        if link.parent < 0:
            p_rot, p_pos = np.broadcast_to(np.eye(3), lead + (3, 3)), np.zeros(lead + (3,))
        else:
            p_rot, p_pos = out[link.parent]
        rot = p_rot @ link.rot
        pos = p_pos + np.einsum("...ij,j->...i", p_rot, link.pos)
        if link.column >= 0:
            turned = rot @ _axis_rotation(link.axis, angles[..., link.column])
            pos = (
                pos
                + np.einsum("...ij,j->...i", rot, link.anchor)
                - np.einsum("...ij,j->...i", turned, link.anchor)
            )
            rot = turned
        out.append((rot, pos))
    return out


@dataclass(frozen=True, eq=False)
class ChainKinematics:
    """FK over angle arrays whose columns ``index`` names; ``links`` in tree order (the
    root body first); ``points`` (BodyPoints field -> link row); the gaze and head-top
    offsets in the head (pitch) body; ``rest`` holds the arm angles at their singularities."""

    index: Mapping[str, int]
    links: tuple[_Link, ...]
    torso: int
    head: int
    points: Mapping[str, int]
    gaze_offset: np.ndarray
    head_top_offset: np.ndarray
    neck: np.ndarray
    gaze_height: float
    rest: np.ndarray
    arms: Mapping[str, Sequence[str]]
    #: per side: (lateral offset angle of the elbow, fixed pitch of the elbow frame)
    elbow_geometry: Mapping[str, tuple[float, float]]

    @classmethod
    def from_mjcf(
        cls,
        mjcf: Path,
        joint_names: Sequence[str],
        rest: np.ndarray,
        fk_bodies: Mapping[str, str],
        gaze_site: str,
        arms: Mapping[str, Sequence[str]],
        head: Sequence[str],
    ) -> ChainKinematics:
        """Read the frames of ``mjcf`` (joints ``joint_names``; points at ``fk_bodies``; the
        body of the head's pitch joint carries ``gaze_site`` and a ``head_top`` site if any)."""
        from rlfd_study.robot.mjcf import load_model

        model = load_model(mjcf)
        index = {n: i for i, n in enumerate(joint_names)}
        links = read_links(model, joint_names)
        row = {model.body(i).name: i - 1 for i in range(1, model.nbody)}
        head_body = int(model.jnt_bodyid[model.joint(head[1]).id]) - 1
        neck_body = int(model.jnt_bodyid[model.joint(head[0]).id]) - 1
        site = model.site(gaze_site)
        top = model.site("head_top").pos.copy() if _has_site(model, "head_top") else site.pos.copy()
        torso = row[fk_bodies["torso_pos"]]
        kin = cls(
            index=index,
            links=links,
            torso=torso,
            head=head_body,
            points={k: row[v] for k, v in fk_bodies.items() if k != "torso_pos"},
            gaze_offset=site.pos.copy(),
            head_top_offset=top,
            neck=np.zeros(3),
            gaze_height=float(site.pos[2] - model.jnt_pos[model.joint(head[1]).id][2]),
            rest=np.asarray(rest, dtype=float),
            arms=dict(arms),
            elbow_geometry={s: _elbow_geometry(model, chain) for s, chain in arms.items() if chain},
        )
        # the neck: the yaw body's origin in the torso frame at the rest pose (the head's own
        # joints do not move it)
        frames = link_frames(kin.links, kin.rest)
        t_rot, t_pos = frames[torso]
        n_rot, n_pos = frames[neck_body]
        object.__setattr__(
            kin, "neck", t_rot.T @ (n_pos + n_rot @ model.jnt_pos[model.joint(head[0]).id] - t_pos)
        )
        return kin

    def _check(self, angles: np.ndarray) -> np.ndarray:
        angles = np.asarray(angles, dtype=float)
        if angles.shape[-1:] != (len(self.index),):
            raise ValueError(f"angles must have shape (..., {len(self.index)}), got {angles.shape}")
        return angles

    def torso_transform(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Torso pose in the root frame: ``(rot (..., 3, 3), pos (..., 3))``."""
        return link_frames(self.links, self._check(angles))[self.torso]

    def fk(self, angles: np.ndarray) -> BodyPoints:
        """Joint positions and frames for ``angles (..., n_joints)`` (radians)."""
        frames = link_frames(self.links, self._check(angles))
        t_rot, t_pos = frames[self.torso]
        h_rot, h_pos = frames[self.head]

        def at(offset: np.ndarray) -> np.ndarray:
            return h_pos + np.einsum("...ij,j->...i", h_rot, offset)

        nan = np.full(t_pos.shape, np.nan)
        pos = {k: frames[r][1] for k, r in self.points.items()}
        return BodyPoints(
            torso_rot=t_rot,
            torso_pos=t_pos,
            neck=pos.get("neck", nan),
            head_rot=h_rot,
            gaze=at(self.gaze_offset),
            head_top=at(self.head_top_offset),
            **{k: pos.get(k, nan) for k in BodyPoints._fields[6:]},
        )

    def arm_angles(self, upper: np.ndarray, forearm: np.ndarray, side: str) -> np.ndarray:
        """Shoulder pitch, shoulder roll, elbow yaw, elbow roll (T, 4) pointing the upper arm
        and forearm along unit directions (T, 3) in the torso frame (the closed form of
        docs/pepper_kinematics.md for NAOqi's arm layout, with this model's elbow offset and
        elbow-frame pitch). At the singularities the last well-defined value is held."""
        if side not in self.elbow_geometry:
            raise ValueError(f"the robot has no {side} arm chain")
        delta, pre = self.elbow_geometry[side]
        pitch_j, _, yaw_j, _ = self.arms[side]
        return naoqi_arm_angles(
            upper,
            forearm,
            left=side == "L",
            delta=delta,
            elbow_pitch=pre,
            rest_pitch=self.rest[self.index[pitch_j]],
            rest_elbow_yaw=self.rest[self.index[yaw_j]],
        )


def _has_site(model, name: str) -> bool:
    import mujoco

    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0


def _elbow_geometry(model, chain: Sequence[str]) -> tuple[float, float]:
    """The elbow yaw body's lateral offset angle (signed, +y to the left) and the fixed pitch
    of its frame, read from the model (Pepper: 1.5 cm and -9 degrees; NAO: 1.5 cm and 0)."""
    body = int(model.jnt_bodyid[model.joint(chain[2]).id])
    x, y = model.body_pos[body][:2]
    w, qx, qy, qz = model.body_quat[body]
    pitch = float(Rotation.from_quat([qx, qy, qz, w]).as_euler("YXZ")[0])
    return float(np.arctan2(y, x)), pitch
