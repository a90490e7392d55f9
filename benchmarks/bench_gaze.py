"""Gaze behaviour of the A stimuli: Algorithm 1 taken literally (``controller: paper``) vs
the gaze controller (``controller: natural``), on every skill of a study, at its settings.

Prints per skill: attention switches/s, median fixation (s), share of frames with the head
at its velocity limit (A, and AI where the imitated torso moves the neck), the share of
frames on the filter's own argmax (and on the same limb as it), the lowest agreement on the attended joint between any two of 5
seeds, head speed (mean, p95 deg/s), HeadYaw reversals, and the share of attention on a
moving limb; then the synthetic swing (a limb that starts to swing while the rest is still)
for both filter kernels: latency to take the attention and share of the swing held.

    RLFD_MOCAP_DIR=../shared/mocap/cmu python benchmarks/bench_gaze.py [configs/study-offline.yaml] [--seeds 5]

Targets of the gaze controller: switches <= 3/s, median fixation >= 0.3 s, <= 2 % of frames at the
head velocity limit, every seed pair agrees >= 85 %, swing taken within 0.5 s and held >= 80 %.
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def summarise(trajs, motion, fps, robot):
    from rlfd_study.qa.metrics import (
        at_velocity_limit,
        fixations,
        head_speed_dps,
        moving_share,
        switches_per_s,
    )

    tr = trajs[0]
    head = tr.angles[:, robot.head]
    speed = head_speed_dps(head, fps, robot.rest_pose[robot.head])
    dyaw = np.diff(head[:, 0])
    rev = np.mean(np.sign(dyaw[1:]) * np.sign(dyaw[:-1]) < 0) if len(dyaw) > 1 else 0.0
    joints = [np.array(t.attention_joint) for t in trajs]
    agree = min(np.mean(a == b) for a, b in itertools.combinations(joints, 2)) if len(joints) > 1 else 1.0
    idx = [motion.skeleton.point_index(j) for j in tr.tracked]
    pos, _ = motion.forward_kinematics()
    jidx = np.array([tr.tracked.index(j) for j in tr.attention_joint])
    return {
        "switch/s": max(switches_per_s(j, fps) for j in joints),
        "fix med s": min(float(np.median(fixations(j))) / fps for j in joints),
        "at vlim %": 100
        * max(
            float(np.mean(at_velocity_limit(robot, t.angles, fps, robot.head, robot.rest_pose)))
            for t in trajs
        ),
        "seed agree %": 100 * agree,
        "head dps mean": float(np.mean(speed)),
        "p95": float(np.percentile(speed, 95)),
        "yaw rev %": 100 * float(rev),
        "on moving %": 100 * moving_share(pos[:, idx], jidx, fps),
        "= filter %": 100 * float(np.mean(np.array(tr.attention_joint) == np.array(tr.filter_joint))),
        "filter limb %": 100
        * float(np.mean([limb(a) == limb(b) for a, b in zip(tr.attention_joint, tr.filter_joint)])),
    }


_ARM = ("clavicle", "humerus", "radius", "wrist", "hand", "fingers", "thumb")
_LEG = ("hipjoint", "femur", "tibia", "foot", "toes")


def limb(joint: str) -> str:
    """CMU bone name -> left/right arm/leg, else trunk (head, spine, root)."""
    side, bone = joint[:1], joint[1:]
    if side in "lr" and bone in _ARM:
        return side + " arm"
    if side in "lr" and bone in _LEG:
        return side + " leg"
    return "trunk"


def swing_figures(kernel: str, eng, seeds=range(5)):
    """Synthetic clip: 10 joints gliding at constant velocity, joint 5 swinging from 1 s to
    3 s, then still again (rest 1 s): latency (s) and share of the swing attended."""
    from rlfd_study.engagement.attention import UNIT_SCALE, FilterSettings, instant_attention
    from rlfd_study.engagement.gaze_controller import select_attention

    fps, frames, on, off = 30.0, 120, 30, 90
    t = np.arange(frames) / fps
    base = np.random.default_rng(1).normal(size=(10, 3)) * 0.3
    pos = base[None] + np.array([1.0, 0.2, 0.0])[None, None] * t[:, None, None]
    s = np.clip(t - on / fps, 0, (off - on) / fps)
    pos[:, 5, 2] += 0.25 * np.sin(2 * np.pi * 1.5 * s)
    pos[:, 5, 0] += 0.15 * np.sin(2 * np.pi * 2.3 * s)
    names = [f"j{i}" for i in range(10)]
    g = eng.gaze
    out = []
    for seed in seeds:
        tr = instant_attention(pos, names, FilterSettings(kernel=kernel), seed=seed)
        sel = select_attention(tr.sigma, pos, fps, g, scale=UNIT_SCALE[eng.length_unit])
        during = sel.joint[on:off] == 5
        first = int(np.argmax(during)) if during.any() else off - on
        out.append((first / fps, float(np.mean(during))))
    return max(o[0] for o in out), min(o[1] for o in out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", default=str(HERE.parent / "configs" / "study-offline.yaml"))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument(
        "--seed-offset",
        type=int,
        default=0,
        help="seeds study seed + offset ... (e.g. 100: seeds not used to choose the defaults)",
    )
    args = ap.parse_args()

    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.qa.metrics import at_velocity_limit
    from rlfd_study.study.config import load_study
    from rlfd_study.study.skills import skill_motion
    from rlfd_study.study.trajectory import trajectory_settings

    cfg = load_study(args.study)
    fps = float(cfg.render.fps)
    cols = None
    for skill in cfg.skills:
        motion = skill_motion(cfg, skill)
        base = trajectory_settings(
            cfg, skill, delay_s=float(cfg.main.delay if cfg.main else 1.0), seed=cfg.seed
        )
        eng = base.engagement
        paper = replace(eng, gaze=replace(eng.gaze, controller="paper"))
        natural = replace(eng, gaze=replace(eng.gaze, controller="natural"))
        for label, e in (("paper", paper), ("natural", natural)):
            trajs = [
                robot_trajectory(
                    motion,
                    "A",
                    replace(base, delay_s=0.0, engagement=e, seed=cfg.seed + args.seed_offset + k),
                )
                for k in range(args.seeds)
            ]
            row = summarise(trajs, motion, fps, base.robot)
            ai = robot_trajectory(motion, "AI", replace(base, engagement=e, seed=cfg.seed + args.seed_offset))
            row["AI at vlim %"] = 100 * float(
                np.mean(at_velocity_limit(base.robot, ai.angles, fps, base.robot.head, base.robot.rest_pose))
            )
            if cols is None:
                cols = list(row)
                print(f"{'skill':10s} {'gaze':8s} " + " ".join(f"{c:>13s}" for c in cols))
            print(f"{skill:10s} {label:8s} " + " ".join(f"{row[c]:13.2f}" for c in cols))
    print(
        f"(switch/s, fix med, at vlim: worst of {args.seeds} seeds from {cfg.seed + args.seed_offset}; seed agree: "
        f"worst pair of them; the rest, and AI: the first seed)"
    )
    for kernel in ("numba", "numpy"):
        lat, held = swing_figures(kernel, natural)
        print(
            f"synthetic swing, {kernel} kernel, 5 seeds: taken within {lat:.2f} s (target 0.5), "
            f"held {100 * held:.0f} % of the swing (target 80)"
        )


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
