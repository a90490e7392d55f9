"""Gaze behaviour of the A and AI stimuli against Algorithm 1's own choice, on every skill of
a study at its settings, the trade-off the defaults were chosen from, and the synthetic swing.

1. Per skill and mode (A, AI), 5 seeds, the study's settings (``engagement.preset`` as set):
   ``alg1 %``: frames whose attended joint is Algorithm 1's choice, the argmax over joints of
   a causal exponential average (time constant 0.5 s) of log sigma, computed from the same
   run's ``sigma`` (the trace's ``sigma_<joint>`` columns); worst seed. ``switch/s``,
   ``fix med s``, ``vlim %`` (head at its velocity limit): worst seed. ``limb agree %``: the
   worst pair of seeds, frames attending the same limb (:data:`LIMB`). ``ms/frame``:
   FK + attention + gaze + imitation of one AI run per frame (best of the seeds; the machine
   may be shared). Then the same for ``preset: paper`` (the filter's raw argmax).
2. The trade-off (mode A's selection on the filters' sigma, no head): particles M x draws K,
   EMA window, hysteresis factor, minimum fixation, return to the joint just left; worst
   skill of each column.
3. The synthetic swing (10 gliding joints, one swinging from 1 s to 3 s): latency to take the
   attention and share of the swing held, both filter kernels.

    RLFD_MOCAP_DIR=/work/shared/mocap/cmu python benchmarks/bench_gaze.py [configs/study-offline.yaml] [--seeds 5]

Targets: alg1 >= 80 %, switches <= 3/s, median fixation >= 0.3 s, <= 2 % of frames at the head
velocity limit, limb agreement >= 85 %, swing taken within 0.5 s, engagement < 1 ms per frame.
A few minutes on one core.
"""

from __future__ import annotations

import argparse
import itertools
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ALG1_TAU_S = 0.5  # the window of "Algorithm 1's choice" the targets are measured on

#: CMU bone (the point at its end) -> the limb a gaze on it looks at. The hand end of one arm
#: (radius, wrist, hand, fingers, thumb: a few cm apart) is one limb; the elbow (humerus end),
#: shoulder, knee (femur end), ankle (tibia end) and foot are limbs of their own; the rest
#: (head, neck, spine, root) the trunk, except the head.
LIMB: dict[str, str] = {
    "head": "head",
    **{
        f"{side}{bone}": f"{side} {part}"
        for side in "lr"
        for part, bones in (
            ("hand", ("radius", "wrist", "hand", "fingers", "thumb")),
            ("elbow", ("humerus",)),
            ("shoulder", ("clavicle",)),
            ("knee", ("femur",)),
            ("ankle", ("tibia",)),
            ("foot", ("foot", "toes")),
        )
        for bone in bones
    },
}


def limb(joint: str) -> str:
    return LIMB.get(joint, "trunk")


def alg1_choice(sigma: np.ndarray, fps: float) -> np.ndarray:
    """Algorithm 1's choice per frame: argmax of the causal EMA (0.5 s) of log sigma."""
    from rlfd_study.engagement.gaze_controller import smooth_log_sigma

    return np.argmax(smooth_log_sigma(sigma, ALG1_TAU_S, fps), axis=1)


def figures(trajs, fps: float, robot) -> dict[str, float]:
    """The targets' figures over runs of one skill and mode with different seeds."""
    from rlfd_study.qa.metrics import at_velocity_limit, fixations, switches_per_s

    alg, limbs = [], []
    for t in trajs:
        joint = np.array([t.tracked.index(j) for j in t.attention_joint])
        alg.append(float(np.mean(joint == alg1_choice(t.sigma, fps))))
        limbs.append(np.array([limb(j) for j in t.attention_joint]))
    pairs = list(itertools.combinations(limbs, 2))
    return {
        "alg1 %": 100 * min(alg),
        "switch/s": max(switches_per_s(t.attention_joint, fps) for t in trajs),
        "fix med s": min(float(np.median(fixations(t.attention_joint))) / fps for t in trajs),
        "vlim %": 100
        * max(
            float(np.mean(at_velocity_limit(robot, t.angles, fps, robot.head, robot.rest_pose)))
            for t in trajs
        ),
        "limb agree %": 100 * min(float(np.mean(a == b)) for a, b in pairs) if pairs else 100.0,
    }


def stimulus_table(cfg, eng, seeds: list[int], label: str) -> None:
    """Section 1 for one engagement setting (an EngagementConfig): every skill, A and AI."""
    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.study.skills import skill_motion
    from rlfd_study.study.trajectory import engagement_settings, trajectory_settings

    fps = float(cfg.render.fps)
    delay = float(cfg.main.delay if cfg.main else 1.0)
    cols = ["alg1 %", "switch/s", "fix med s", "vlim %", "limb agree %", "ms/frame"]
    print(f"\n{label}")
    print(f"{'skill':10s} {'mode':4s} " + " ".join(f"{c:>12s}" for c in cols))
    for skill in cfg.skills:
        motion = skill_motion(cfg, skill)
        base = trajectory_settings(cfg, skill, delay_s=delay, seed=cfg.seed)
        for mode in ("A", "AI"):
            trajs, cost = [], []
            for seed in seeds:
                t0 = time.perf_counter()
                s = replace(
                    base,
                    engagement=engagement_settings(eng),
                    seed=seed,
                    delay_s=delay if mode == "AI" else 0.0,
                )
                trajs.append(robot_trajectory(motion, mode, s))
                cost.append((time.perf_counter() - t0) / motion.n_frames * 1e3)
            row = figures(trajs, fps, base.robot) | {"ms/frame": min(cost)}
            print(f"{skill:10s} {mode:4s} " + " ".join(f"{row[c]:12.2f}" for c in cols))


def tradeoff_table(cfg, eng, seeds: list[int]) -> None:
    """Section 2: filters (M x K) x selection (EMA, hysteresis, minimum fixation), mode A's
    selection on each skill's tracked joints; each cell the worst skill."""
    from rlfd_study.engagement.attention import instant_attention
    from rlfd_study.engagement.gaze_controller import select_attention
    from rlfd_study.qa.metrics import fixations, switches_per_s
    from rlfd_study.study.skills import skill_motion
    from rlfd_study.study.trajectory import engagement_settings

    fps = float(cfg.render.fps)
    settings = engagement_settings(eng)
    tracked = {}
    for skill in cfg.skills:
        motion = skill_motion(cfg, skill)
        pos, _ = motion.forward_kinematics()
        names = list(cfg.skills[skill].tracked)
        tracked[skill] = (names, pos[:, [motion.skeleton.point_index(j) for j in names]])
    filters = [(500, 1), (2000, 1), (500, 4), (250, 8), (125, 16)]
    # (EMA s, hysteresis, minimum fixation s, return to the joint just left after s)
    selections = [(0.5, 1.0, 0.0, 0.0), (0.5, 1.0, 0.3, 0.3), (0.5, 1.02, 0.2, 0.2), (0.5, 1.02, 0.25, 0.25)]
    selections += [(0.5, 1.02, 0.3, 0.3), (0.5, 1.02, 0.3, 0.0), (0.5, 1.02, 0.3, 0.1), (0.5, 1.1, 0.3, 0.1)]
    selections += [(0.5, 1.2, 0.3, 0.1), (0.3, 1.02, 0.3, 0.1), (0.7, 1.02, 0.3, 0.1)]
    cols = ["alg1 %", "switch/s", "fix med s", "limb agree %"]
    print("\ntrade-off (mode A selection, no head; worst skill, worst seed / seed pair)")
    print(
        f"{'M':>5s} {'K':>3s} {'ema s':>6s} {'hyst':>5s} {'fix s':>6s} {'back s':>6s} "
        + " ".join(f"{c:>12s}" for c in cols)
    )
    for m, k in filters:
        fs = replace(settings.filters, particles=m, draws=k)
        sig = {
            s: [instant_attention(p, n, fs, seed=seed).sigma for seed in seeds]
            for s, (n, p) in tracked.items()
        }
        for tau, ratio, dwell, back in selections:
            g = replace(
                settings.gaze,
                selection="largest_cloud",
                sigma_tau_s=tau,
                switch_ratio=ratio,
                min_fixation_s=dwell,
                return_fixation_s=back,
            )
            worst = {"alg1 %": 100.0, "switch/s": 0.0, "fix med s": 99.0, "limb agree %": 100.0}
            for s, (names, p) in tracked.items():
                joints = [select_attention(x, p, fps, g).joint for x in sig[s]]
                alg = min(float(np.mean(j == alg1_choice(x, fps))) for j, x in zip(joints, sig[s]))
                limbs = [np.array([limb(names[i]) for i in j]) for j in joints]
                agree = min(float(np.mean(a == b)) for a, b in itertools.combinations(limbs, 2))
                worst["alg1 %"] = min(worst["alg1 %"], 100 * alg)
                worst["switch/s"] = max(worst["switch/s"], max(switches_per_s(j, fps) for j in joints))
                worst["fix med s"] = min(
                    worst["fix med s"], min(np.median(fixations(j)) / fps for j in joints)
                )
                worst["limb agree %"] = min(worst["limb agree %"], 100 * agree)
            print(
                f"{m:5d} {k:3d} {tau:6.2f} {ratio:5.2f} {dwell:6.2f} {back:6.2f} "
                + " ".join(f"{worst[c]:12.2f}" for c in cols),
                flush=True,
            )


def swing_figures(kernel: str, eng, seeds=range(5)):
    """Synthetic clip: 10 joints gliding at constant velocity, joint 5 swinging from 1 s to
    3 s, then still again (rest 1 s): latency (s) and share of the swing attended."""
    from rlfd_study.engagement.attention import instant_attention
    from rlfd_study.engagement.gaze_controller import select_attention
    from rlfd_study.engagement.settings import UNIT_SCALE
    from rlfd_study.study.trajectory import engagement_settings

    fps, frames, on, off = 30.0, 120, 30, 90
    t = np.arange(frames) / fps
    base = np.random.default_rng(1).normal(size=(10, 3)) * 0.3
    pos = base[None] + np.array([1.0, 0.2, 0.0])[None, None] * t[:, None, None]
    s = np.clip(t - on / fps, 0, (off - on) / fps)
    pos[:, 5, 2] += 0.25 * np.sin(2 * np.pi * 1.5 * s)
    pos[:, 5, 0] += 0.15 * np.sin(2 * np.pi * 2.3 * s)
    names = [f"j{i}" for i in range(10)]
    settings = engagement_settings(eng)
    out = []
    for seed in seeds:
        tr = instant_attention(pos, names, replace(settings.filters, kernel=kernel), seed=seed)
        sel = select_attention(tr.sigma, pos, fps, settings.gaze, scale=UNIT_SCALE[eng.length_unit])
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
    ap.add_argument("--no-tradeoff", action="store_true", help="skip the trade-off table")
    args = ap.parse_args()

    from rlfd_study.study.config import load_study

    cfg = load_study(args.study)
    eng = cfg.engagement_resolved()
    seeds = [cfg.seed + args.seed_offset + k for k in range(args.seeds)]
    stimulus_table(cfg, eng, seeds, f"the study's settings (engagement.preset: {eng.preset}), seeds {seeds}")
    stimulus_table(cfg, eng.with_preset("paper"), seeds, "engagement.preset: paper (the filter's raw argmax)")
    if not args.no_tradeoff:
        tradeoff_table(cfg, eng, seeds)
    for kernel in ("numba", "numpy"):
        lat, held = swing_figures(kernel, eng)
        print(
            f"synthetic swing, {kernel} kernel, 5 seeds: taken within {lat:.2f} s (target 0.5), "
            f"held {100 * held:.0f} % of the swing"
        )


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
