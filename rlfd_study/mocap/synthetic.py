"""The bundled offline demo motion: an instructor raising the arms, waving, turning the head.

The study's offline default (``configs/smoke.yaml``) needs a clip that ships with the
project, so this module *generates* one, deterministically, and ``rlfd_study/data/mocap/demo_wave.bvh``
is its output (``python -m rlfd_study.mocap.synthetic rlfd_study/data/mocap/demo_wave.bvh`` rewrites it;
a test checks the committed file matches). The skeleton uses the cgspeed 3dsMax-friendly
joint names and channel orders, so canonical CMU names (``lhumerus``, ``rradius``,
``head``, ...) resolve exactly as for the real CMU BVHs. Units: meters, Y up, X = the
subject's left, Z forward; rest pose = standing with the arms hanging down.

Script (8 s at 30 fps): raise the left arm sideways and look at it; lower it; raise the
right arm forward; lift it sideways-up and wave; lower it while turning the head.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from rlfd_study.mocap.bvh import BvhData, format_bvh

FPS = 30.0
DURATION_S = 8.0

_SPINE = "Zrotation Yrotation Xrotation".split()
_ARM = "Zrotation Xrotation Yrotation".split()
_ROOT = "Xposition Yposition Zposition Zrotation Yrotation Xrotation".split()

# (name, parent, offset in meters, channels); "<name>_end" entries are End Sites.
_TREE: list[tuple[str, str | None, tuple[float, float, float], list[str]]] = [
    ("Hips", None, (0.0, 0.0, 0.0), _ROOT),
]


def _add_leg(side: str, sign: float) -> None:
    s = "L" if side == "Left" else "R"
    _TREE.extend(
        [
            (f"{s}HipJoint", "Hips", (0.0, 0.0, 0.0), _SPINE),
            (f"{side}Hip", f"{s}HipJoint", (sign * 0.09, -0.07, 0.0), _SPINE),
            (f"{side}Knee", f"{side}Hip", (0.0, -0.42, 0.0), _SPINE),
            (f"{side}Ankle", f"{side}Knee", (0.0, -0.42, 0.0), _SPINE),
            (f"{side}Toe", f"{side}Ankle", (0.0, -0.06, 0.12), _SPINE),
            (f"{side}Toe_end", f"{side}Toe", (0.0, 0.0, 0.06), []),
        ]
    )


def _add_arm(side: str, sign: float) -> None:
    s = "L" if side == "Left" else "R"
    h = "l" if side == "Left" else "r"
    _TREE.extend(
        [
            (f"{side}Collar", "Chest2", (0.0, 0.14, 0.0), _SPINE),
            (f"{side}Shoulder", f"{side}Collar", (sign * 0.17, 0.02, 0.0), _ARM),
            (f"{side}Elbow", f"{side}Shoulder", (0.0, -0.29, 0.0), _ARM),
            (f"{side}Wrist", f"{side}Elbow", (0.0, -0.25, 0.0), _ARM),
            (f"{h}hand", f"{side}Wrist", (0.0, 0.0, 0.0), _ARM),
            (f"{s}Fingers", f"{h}hand", (0.0, -0.08, 0.0), _ARM),
            (f"{s}Fingers_end", f"{s}Fingers", (0.0, -0.06, 0.0), []),
            (f"{s}Thumb", f"{side}Wrist", (0.0, 0.0, 0.0), _ARM),
            (f"{s}Thumb_end", f"{s}Thumb", (sign * 0.02, -0.04, 0.03), []),
        ]
    )


_add_leg("Left", 1.0)
_add_leg("Right", -1.0)
_TREE.extend(
    [
        ("lowerback", "Hips", (0.0, 0.0, 0.0), _SPINE),
        ("Chest", "lowerback", (0.0, 0.12, 0.0), _SPINE),
        ("Chest2", "Chest", (0.0, 0.12, 0.0), _SPINE),
        ("lowerneck", "Chest2", (0.0, 0.16, 0.0), _SPINE),
        ("Neck", "lowerneck", (0.0, 0.05, 0.0), _SPINE),
        ("Head", "Neck", (0.0, 0.05, 0.01), _SPINE),
        ("Head_end", "Head", (0.0, 0.18, 0.0), []),
    ]
)
_add_arm("Left", 1.0)
_add_arm("Right", -1.0)


def _ramp(t: np.ndarray, a: float, b: float) -> np.ndarray:
    """Smoothstep from 0 (t <= a) to 1 (t >= b)."""
    x = np.clip((t - a) / (b - a), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _pulse(t: np.ndarray, a: float, b: float, c: float, d: float) -> np.ndarray:
    return _ramp(t, a, b) - _ramp(t, c, d)


def _rotvecs(t: np.ndarray) -> dict[str, np.ndarray]:
    """Per joint, the local rotation as a rotation vector (T, 3), radians, file axes."""
    deg = np.pi / 180.0
    z = np.zeros_like(t)

    def vec(x=z, y=z, zz=z) -> np.ndarray:
        return np.stack([x * deg, y * deg, zz * deg], axis=1)

    left_up = _pulse(t, 0.8, 1.8, 2.6, 3.4)
    right_fwd = _pulse(t, 2.8, 3.8, 4.4, 5.0)
    right_side = _pulse(t, 4.4, 5.0, 6.6, 7.3)
    wave = _pulse(t, 4.7, 5.1, 6.3, 6.7) * np.sin(2 * np.pi * 1.6 * (t - 5.1))
    breath = np.sin(2 * np.pi * 0.25 * t)
    return {
        "Hips": vec(y=2.0 * np.sin(2 * np.pi * 0.125 * t)),
        "Chest": vec(x=1.0 * breath),
        "Chest2": vec(x=0.5 * breath, zz=-3.0 * left_up + 3.0 * right_side),
        # look at the raised left arm, then at the waving hand
        "Neck": vec(y=20.0 * left_up - 15.0 * right_side, x=5.0 * left_up),
        "Head": vec(y=15.0 * left_up - 15.0 * right_side + 10.0 * _pulse(t, 7.0, 7.4, 7.6, 7.95)),
        # left arm sideways to 80 degrees (about +Z: the hanging arm swings to +X, the left)
        "LeftShoulder": vec(zz=80.0 * left_up),
        "LeftElbow": vec(zz=10.0 * left_up),
        # right arm forward (about -X: the hanging arm swings to +Z), then sideways-up
        "RightShoulder": vec(x=-80.0 * right_fwd, zz=-130.0 * right_side),
        "RightElbow": vec(zz=-40.0 * right_side + 25.0 * wave, x=-15.0 * right_fwd),
        "RightWrist": vec(y=-30.0 * right_side),
        "rhand": vec(x=-10.0 * right_side),
    }


def demo_data(fps: float = FPS, duration_s: float = DURATION_S) -> BvhData:
    """The demo clip as BVH data (meters, degrees, Y up)."""
    names = [n for n, *_ in _TREE]
    index = {n: i for i, n in enumerate(names)}
    parents = [-1 if p is None else index[p] for _, p, _, _ in _TREE]
    offsets = np.array([o for _, _, o, _ in _TREE], dtype=float)
    channels = [list(c) for *_, c in _TREE]
    end_sites = {i for i, (n, *_rest) in enumerate(_TREE) if n.endswith("_end")}
    t = np.arange(int(round(duration_s * fps))) / fps
    pos = np.zeros_like(offsets)
    for j, p in enumerate(parents):
        if p >= 0:
            pos[j] = pos[p] + offsets[j]
    hip_height = -pos[:, 1].min()
    rotvecs = _rotvecs(t)
    cols = []
    for j, name in enumerate(names):
        chans = channels[j]
        if not chans:
            continue
        rv = rotvecs.get(name, np.zeros((len(t), 3)))
        rseq = "".join(c[0] for c in chans if c.endswith("rotation"))
        euler = Rotation.from_rotvec(rv).as_euler(rseq, degrees=True)
        by_axis = {}
        for k, c in enumerate(c for c in chans if c.endswith("rotation")):
            by_axis[c] = euler[:, k]
        root_pos = {
            "Xposition": np.zeros_like(t),
            "Yposition": hip_height + 0.005 * np.sin(2 * np.pi * 0.25 * t),
            "Zposition": np.zeros_like(t),
        }
        for c in chans:
            cols.append(by_axis[c] if c.endswith("rotation") else root_pos[c])
    values = np.stack(cols, axis=1)
    return BvhData(names, parents, offsets, channels, end_sites, 1.0 / fps, values)


def demo_bvh_text() -> str:
    return format_bvh(demo_data())


def write_demo(path: str | Path) -> Path:
    """Write the demo BVH atomically (temporary name in the same folder, then rename)."""
    from rlfd_study.fileio import atomic_write_text

    return atomic_write_text(path, demo_bvh_text(), newline="\n")


if __name__ == "__main__":  # pragma: no cover
    print(write_demo(sys.argv[1] if len(sys.argv) > 1 else "rlfd_study/data/mocap/demo_wave.bvh"))
