"""What holds the instructor up: the floor, or a prop for a clip performed lying or seated.

CMU captured some skills on a support that is not in the data (the 126 swimmers lie on a
bench); played as they are, those performers hover in mid-air. Pure numpy on a
:class:`Motion`:

* :func:`body_low_points` approximates the lowest surface point of every node per frame
  (node height minus the radius of the instructor geoms there, :data:`instructor.RADII`).
* :func:`posture` tells ``standing`` (feet carry the body), ``lying`` (torso more than
  60 degrees from vertical) and ``seated`` (pelvis low, knees off the floor).
* :func:`auto_support` places a box under the torso (lying) or the pelvis (seated): its
  footprint covers where those points go over the clip, its top is the low percentile of
  their lowest surface.
* :func:`settle` shifts each frame vertically (smoothly) so that no body part is below the
  floor and a supported torso rests on its prop instead of floating above it.
* :func:`support_gap` is the check: how far below the floor the lowest point goes, and how
  far above its support the body floats at worst.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.ndimage import gaussian_filter1d

from rlfd_study.mocap.motion import Motion

#: torso bones (CMU names): what a bench or a seat carries
TORSO_BONES = (
    "root",
    "lhipjoint",
    "rhipjoint",
    "lowerback",
    "upperback",
    "thorax",
    "lowerneck",
    "lclavicle",
    "rclavicle",
)
PELVIS_BONES = ("root", "lhipjoint", "rhipjoint", "lfemur", "rfemur")
#: a body floating higher than this above its support (m) counts as floating
FLOAT_TOLERANCE_M = 0.04


@dataclass(frozen=True)
class Prop:
    """A box standing on the floor: centre ``pos`` (x, y) and full ``size`` (length x,
    width y, height z), meters; ``why`` says where it came from."""

    pos: tuple[float, float]
    size: tuple[float, float, float]
    why: str = ""
    name: str = "support"

    @property
    def top(self) -> float:
        return float(self.size[2])

    def covers(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Which horizontal points (..., 2) lie over the box (within ``margin``)."""
        d = np.abs(np.asarray(xy, float) - np.asarray(self.pos))
        return (d[..., 0] <= self.size[0] / 2 + margin) & (d[..., 1] <= self.size[1] / 2 + margin)


def _node_radius(motion: Motion) -> np.ndarray:
    """Radius (J,) of the instructor's geoms at each node (the bones starting or ending there)."""
    from rlfd_study.render.instructor import RADII

    sk = motion.skeleton
    r = np.full(sk.n_nodes, 0.03)
    for bone, node in sk.bone_nodes.items():  # a bone's capsule starts at its node
        r[node] = max(r[node], RADII.get(bone, 0.03))
    for bone, node in sk.canonical_points.items():  # ... and ends at its end point
        if bone in RADII:
            r[node] = max(r[node], RADII[bone])
    for foot in ("lfoot", "rfoot", "ltoes", "rtoes"):  # shoes: 0.05 m ellipsoids
        for table in (sk.bone_nodes, sk.canonical_points):
            if foot in table:
                r[table[foot]] = max(r[table[foot]], 0.05)
    head = sk.canonical_points.get("head")
    if head is not None:
        r[head] = max(r[head], 0.1)
    return r


def body_low_points(motion: Motion, positions: np.ndarray | None = None) -> np.ndarray:
    """Lowest surface height (T, J) at every node: node height minus its geom radius."""
    pos = motion.forward_kinematics()[0] if positions is None else positions
    return pos[..., 2] - _node_radius(motion)[None, :]


def _nodes(motion: Motion, bones: tuple[str, ...]) -> list[int]:
    sk = motion.skeleton
    out = {sk.bone_nodes[b] for b in bones if b in sk.bone_nodes}
    out |= {
        sk.canonical_points[b] for b in bones if b in sk.canonical_points and b not in ("lfemur", "rfemur")
    }
    return sorted(out)


def posture(motion: Motion, positions: np.ndarray | None = None) -> str:
    """``lying``, ``seated`` or ``standing`` (the median frame decides)."""
    sk = motion.skeleton
    pos = motion.forward_kinematics()[0] if positions is None else positions
    root = pos[:, 0]
    neck = sk.canonical_points.get("lowerneck") or sk.canonical_points.get("thorax")
    if neck is not None:
        up = pos[:, neck] - root
        tilt = np.degrees(np.arccos(np.clip(up[:, 2] / np.maximum(np.linalg.norm(up, axis=1), 1e-9), -1, 1)))
        if np.median(tilt) > 60:
            return "lying"
    knees = [sk.canonical_points[b] for b in ("lfemur", "rfemur") if b in sk.canonical_points]
    ankles = [sk.canonical_points[b] for b in ("ltibia", "rtibia") if b in sk.canonical_points]
    if knees and ankles:
        leg = np.linalg.norm(sk.offsets[knees[0]]) + np.linalg.norm(sk.offsets[ankles[0]])
        floor = np.percentile(body_low_points(motion, pos).min(axis=1), 5)
        pelvis = np.median(root[:, 2]) - floor
        knee = np.median(pos[:, knees, 2].mean(axis=1)) - floor
        if pelvis < 0.7 * leg and knee > 0.25:
            return "seated"
    return "standing"


def auto_support(motion: Motion, positions: np.ndarray | None = None) -> Prop | None:
    """A box under the torso (lying) or pelvis (seated), or None for a standing clip."""
    pos = motion.forward_kinematics()[0] if positions is None else positions
    kind = posture(motion, pos)
    if kind == "standing":
        return None
    nodes = _nodes(motion, TORSO_BONES if kind == "lying" else PELVIS_BONES)
    low = body_low_points(motion, pos)[:, nodes]
    top = float(np.percentile(low.min(axis=1), 2))
    if top < 0.08:  # it rests on the floor already
        return None
    xy = pos[:, nodes, :2].reshape(-1, 2)
    lo, hi = np.percentile(xy, 5, axis=0), np.percentile(xy, 95, axis=0)
    # a bench as long as the torso's path (plus a hand's breadth), at least 0.35 m wide
    size = (float(max(hi[0] - lo[0] + 0.1, 0.35)), float(max(hi[1] - lo[1] + 0.06, 0.35)), top)
    centre = (float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2))
    what = "bench" if kind == "lying" else "seat"
    return Prop(
        centre,
        size,
        why=f"auto: {kind} clip, {what} under the {'torso' if kind == 'lying' else 'pelvis'} "
        f"({size[0]:.2f} x {size[1]:.2f} m, top {top:.2f} m)",
    )


def _support_height(props: list[Prop], xy: np.ndarray) -> np.ndarray:
    """Height of what lies under each horizontal point (..., 2): a prop's top or the floor."""
    h = np.zeros(xy.shape[:-1])
    for p in props:
        h = np.where(p.covers(xy), np.maximum(h, p.top), h)
    return h


def support_gap(
    motion: Motion, props: list[Prop], positions: np.ndarray | None = None
) -> tuple[float, float]:
    """(deepest penetration below what supports it, m, >= 0; worst float above it, m).

    Penetration: the largest depth of any node's surface below the floor or into a prop
    top it is over. Float: per frame, the lowest surface of the body above what is under
    that point, minimum over the body (the part that should touch), maximum over frames
    (robust: the 98th percentile, so a jump does not count as floating)."""
    pos = motion.forward_kinematics()[0] if positions is None else positions
    low = body_low_points(motion, pos)
    under = _support_height(props, pos[..., :2])
    inside = np.zeros_like(low, dtype=bool)
    for p in props:  # a limb hanging beside the bench is not "in" it
        inside |= p.covers(pos[..., :2]) & (pos[..., 2] < p.top)
    depth = np.where(inside, 0.0, under - low)
    below = float(max(0.0, depth.max()))
    clear = np.where(inside, np.inf, low - under).min(axis=1)
    return below, float(np.percentile(clear, 98))


def settle(motion: Motion, props: list[Prop], smooth_s: float = 0.3) -> Motion:
    """Shift each frame vertically so the body rests on what is under it: never below the
    floor or a prop top, and a supported (lying, seated) body not floating above it; a
    standing clip is only lifted where a foot would go through the floor. The shift is
    smoothed over ``smooth_s`` and then raised where smoothing left a part below (a few
    passes: lifting a limb out of a prop changes which parts are over it)."""
    out = motion
    for _ in range(3):
        out = _settle_once(out, props, smooth_s, first=out is motion)
    return out


def _settle_once(motion: Motion, props: list[Prop], smooth_s: float, first: bool) -> Motion:
    pos, _ = motion.forward_kinematics()
    low = body_low_points(motion, pos)
    under = _support_height(props, pos[..., :2])
    inside = np.zeros_like(low, dtype=bool)
    for p in props:
        inside |= p.covers(pos[..., :2]) & (pos[..., 2] < p.top)
    clear = np.where(inside, np.inf, low - under).min(axis=1)  # (T,) lowest clearance
    if props and first:  # a supported body rests on its support: take the clearance out
        shift = -clear
    else:  # parts through the floor are lifted, feet in the air (a jump) are kept
        shift = np.maximum(-clear, 0.0)
    shift = gaussian_filter1d(shift, max(1e-6, smooth_s * motion.fps / 2), mode="nearest")
    shift = np.maximum(shift, np.maximum(-clear, 0.0) if not (props and first) else -clear)
    root = motion.root_positions.copy()
    root[:, 2] += shift
    return replace(motion, root_positions=root)
