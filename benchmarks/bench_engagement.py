"""Per-frame cost of the engagement cues on a real CMU clip, against the 30 fps frame budget.

Attention: the particle-filter bank over all 31 CMU joints with M = 500 particles, with the
compiled kernels (the default) and, for comparison, the plain-numpy reference.
Imitation: Algorithm 2 and the direction method per frame, including the instructor's
forward kinematics they need (one pass over the clip), the correspondence and the
alignment, the delay, clamping and rate limiting; the body clearance (an offline step over
the whole clip) is timed apart. Also prints the imitation fidelity of
both methods (mean angle between the instructor's and Pepper's upper-arm / forearm).

    python benchmarks/bench_engagement.py [CLIP.amc|.bvh] [--asf SKELETON] [--seconds S] [--repeat N]

Run it on an otherwise idle core (``taskset -c 0`` on Linux) for figures worth reporting.
Target: FK + attention + gaze + imitation under 1 % of the 33.3 ms frame budget (the
instructor FK is inside the imitation figure). The machine may be shared: figures are noisy.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

BUDGET_US = 1e6 / 30.0
HERE = Path(__file__).resolve().parent
DEFAULT_CLIP = (
    Path(os.environ.get("RLFD_MOCAP_DIR", HERE.parent.parent / "shared" / "mocap" / "cmu")) / "13_17.amc"
)


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clip", nargs="?", default=str(DEFAULT_CLIP))
    ap.add_argument("--asf", default=None)
    ap.add_argument("--seconds", type=float, default=20.0, help="length of clip to time (default 20 s)")
    ap.add_argument("--repeat", type=int, default=3, help="best of N runs (default 3)")
    ap.add_argument("--particles", type=int, default=500)
    args = ap.parse_args()

    from rlfd_study.choices import IMITATION_METHODS
    from rlfd_study.engagement import imitation as imit
    from rlfd_study.engagement.attention import FilterSettings, instant_attention
    from rlfd_study.engagement.modes import default_tracked
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.robot.registry import load_robot

    robot = load_robot("pepper")
    motion = load_motion(args.clip, args.asf).clip_seconds(0, args.seconds).resample(30.0)
    n = motion.n_frames
    names = default_tracked(motion)
    pos, _ = motion.forward_kinematics()
    idx = [motion.skeleton.point_index(j) for j in names]
    points = pos[:, idx]
    print(
        f"clip {Path(args.clip).name}: {n} frames at 30 fps ({n / 30:.1f} s), {len(names)} tracked joints, "
        f"M = {args.particles}"
    )

    instant_attention(
        points[:3], names, FilterSettings(particles=args.particles)
    )  # compile (or load) the kernels first
    t_att = (
        best_of(
            args.repeat,
            lambda: instant_attention(points, names, FilterSettings(particles=args.particles), seed=0),
        )
        / n
        * 1e6
    )
    t_ref = (
        best_of(
            args.repeat,
            lambda: instant_attention(
                points, names, FilterSettings(particles=args.particles, kernel="numpy"), seed=0
            ),
        )
        / n
        * 1e6
    )
    results = {"attention": t_att}
    fid = {}
    for method in IMITATION_METHODS:

        def run(method=method):
            human = imit.HumanPose.of(motion)
            settings = imit.ImitationSettings(method=method, body_clearance=False)  # the per-frame mapping
            q = imit.imitate(robot, motion, settings, delay_s=1.0, fps=30.0, human=human)
            return q, human

        results[f"imitation ({method})"] = best_of(args.repeat, run) / n * 1e6
        q, human = run()
        fid[method] = imit.fidelity(robot, q, human, imit.delay_frames(1.0, 30.0))

    t_fk = best_of(args.repeat, lambda: imit.HumanPose.of(motion)) / n * 1e6
    # the body clearance (engagement.imitation_body_clearance, default on) looks ahead over the
    # clip: an offline step after the mapping, reported apart from the per-frame figures
    from rlfd_study.engagement.body_clearance import clear_of_body

    mapped, _ = run("algorithm2")
    t_clear = best_of(args.repeat, lambda: clear_of_body(robot, mapped, 30.0, hold=30)) / n * 1e6

    # gaze: the controller (smoothing, ties, hysteresis, fixation, shifts, pursuit) and the
    # closed-form head angles, on the attention trace of all tracked joints
    from rlfd_study.engagement.gaze import gaze_angles
    from rlfd_study.engagement.gaze_controller import head_motion, select_attention
    from rlfd_study.engagement.settings import DEFAULT_GAZE

    g = DEFAULT_GAZE
    bp, by = robot.base_pose(2.0)
    trace0 = instant_attention(points, names, FilterSettings(particles=args.particles), seed=0)

    def gaze():
        sel = select_attention(trace0.sigma, points, 30.0, g)
        target = gaze_angles(robot, points[np.arange(n), sel.joint], None, bp, by)
        return head_motion(target, sel.shifts, 30.0, g, start=robot.rest_pose[robot.head], robot=robot)

    results["gaze controller + head"] = best_of(args.repeat, gaze) / n * 1e6
    for key, us in results.items():
        print(f"{key:28s} {us:8.1f} us/frame  {100 * us / BUDGET_US:6.2f} % of the 33.3 ms budget")
    print(f"{'  of which instructor FK':28s} {t_fk:8.1f} us/frame  (HumanPose.of, shared by both methods)")
    print(
        f"{'attention, numpy reference':28s} {t_ref:8.1f} us/frame  {100 * t_ref / BUDGET_US:6.2f} % "
        "(kernel='numpy': the same trace, not used by default)"
    )
    total = t_att + results["imitation (algorithm2)"] + results["gaze controller + head"]
    verdict = "within" if total < 0.01 * BUDGET_US else "OVER"
    print(
        f"{'FK+attention+gaze+imitation':28s} {total:8.1f} us/frame  {100 * total / BUDGET_US:6.2f} % ({verdict} the 1 % target)"
    )
    print(
        f"{'body clearance (offline)':28s} {t_clear:8.1f} us/frame  (clear_of_body over the clip, after the mapping)"
    )
    print("imitation fidelity at a 1 s delay (mean angle, degrees; lower is closer):")
    for method, f in fid.items():
        print(
            f"  {method:12s} upper arm {f['upper_arm']:5.1f}  forearm {f['forearm']:5.1f}  mean {f['mean']:5.1f}"
        )
    trace = instant_attention(points, names, FilterSettings(particles=args.particles), seed=0)
    share = sorted(trace.share().items(), key=lambda kv: -kv[1])[:5]
    print(
        f"attention: {trace.switches} switches in {n} frames; most attended: "
        + ", ".join(f"{k} {v:.0%}" for k, v in share)
    )


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
