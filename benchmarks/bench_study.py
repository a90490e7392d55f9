"""Whole-study rendering speed: one process with every thread vs N one-thread processes.

    python benchmarks/bench_study.py [--size 1280x720] [--seconds 2] [--jobs N]

1. *bare*: the machine's best GL throughput on the same scene, measured in this run both
   ways (one spawned process with llvmpipe on every core; N spawned processes with
   ``LP_NUM_THREADS=1`` rendering at once, frames summed): per frame only kinematics +
   camera/lights + ``update_scene`` + ``render``, nothing encoded.
2. *study*: ``render_study`` on a small study (the bundled demo motion, modes N, A, I, AI,
   ``--seconds`` each) with ``--jobs 1`` (all threads) and ``--jobs N`` (cores shared out).

Prints whole-study frames per second of each, their ratio to the best bare throughput
(target: >= 0.9), and how long the paper's 19 stimuli (configs/study.yaml: at most 20 s
each at 30 fps) would take at this size with the faster way. On a GPU server run it with
a larger ``--jobs``: rasterising is cheap there, and encoding and Python dominate.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from bare_render import render_bare

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "mocap" / "demo_wave.bvh"

STUDY = """\
name: bench
seed: 0
mocap: {{catalog: {catalog}, dir: {mocap}}}
skills:
  wave: {{file: demo_wave.bvh, tracked: [head, lhand, rhand]}}
render: {{width: {w}, height: {h}, fps: 30, seconds: {seconds}}}
pilot: null
main: {{modes: [N, A, I, AI], skills: [wave], delay: 0.5, participants: 4}}
"""


def _bare(args: tuple[int, int, float, int | None]) -> tuple[int, float]:
    """Frames rendered and seconds taken, in a fresh (spawned) process."""
    width, height, seconds, threads = args
    if threads is not None:
        os.environ["LP_NUM_THREADS"] = str(threads)
    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render.pipeline import default_actors, frame_qpos, stimulus_scene

    motion = load_motion(DEMO).resample(30.0).clip_seconds(0.0, seconds)
    traj = robot_trajectory(motion, "AI", delay_s=0.5, fps=30.0, tracked=["head", "lhand", "rhand"], seed=0, distance_m=2.0)
    actors = default_actors(motion, 2.0)
    scene = stimulus_scene(actors, "staged", width=width, height=height, distance_m=2.0)
    qpos = frame_qpos(scene, actors, traj)
    wall, _ = render_bare(scene, qpos, width, height)
    return len(qpos), wall


def bare_fps(width: int, height: int, seconds: float, jobs: int, threads: int | None) -> float:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        results = list(pool.map(_bare, [(width, height, seconds, threads)] * jobs))
    # concurrent processes: frames summed over the slowest one's time
    return sum(f for f, _ in results) / max(t for _, t in results)


def study_fps(width: int, height: int, seconds: float, jobs: int) -> tuple[float, int, float]:
    from rlfd_study.study.config import load_study
    from rlfd_study.study.run import render_study

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.yaml"
        path.write_text(STUDY.format(catalog=REPO / "mocap" / "catalog.yaml", mocap=REPO / "mocap",
                                     w=width, h=height, seconds=seconds))
        cfg = load_study(path)
        t0 = time.perf_counter()
        summary = render_study(cfg, Path(tmp) / "out", jobs=jobs, show_progress=False, log=lambda s: None)
        wall = time.perf_counter() - t0
        from rlfd_study.study.manifest import read_manifest

        frames = sum(r["frames"] for r in read_manifest(Path(tmp) / "out" / "stimuli.csv"))
        assert len(summary.rendered) == 4
    return frames / wall, frames, wall


def paper_frames() -> int:
    """Frames of the paper's 19 stimuli per configs/study.yaml (each cut to render.seconds)."""
    import yaml

    cfg = yaml.safe_load((REPO / "configs" / "study.yaml").read_text())
    return 19 * int(cfg["render"]["seconds"] * cfg["render"]["fps"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--seconds", type=float, default=2.0, help="length of each of the 4 stimuli")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores)")
    args = parser.parse_args()

    from rlfd_study.cliutil import parse_size
    from rlfd_study.study.run import threads_per_job

    width, height = parse_size(args.size)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    jobs = args.jobs or cores
    print(f"{width}x{height}, {cores} cores, 4 stimuli x {args.seconds:g} s; --jobs {jobs} gives each worker "
          f"LP_NUM_THREADS={threads_per_job(jobs, cores)}")
    bare_1 = bare_fps(width, height, args.seconds, 1, None)
    bare_n = bare_fps(width, height, args.seconds, jobs, 1)
    best = max(bare_1, bare_n)
    print(f"bare renderer: 1 process all threads {bare_1:6.2f} fps | {jobs} one-thread processes {bare_n:6.2f} fps")
    rows = []
    for j in (1, jobs):
        fps, frames, wall = study_fps(width, height, args.seconds, j)
        rows.append((j, fps))
        print(f"study --jobs {j}: {frames} frames in {wall:6.1f} s = {fps:6.2f} fps  ({fps / best:4.2f} of the best bare)")
    best_jobs, best_study = max(rows, key=lambda r: r[1])
    # Short benchmark stimuli are dominated by fixed costs (worker start-up, EGL context,
    # scene compile, camera fit, sidecars). Rendering the same study at twice the length
    # separates them: the marginal rate is the steady-state throughput, the rest is a fixed
    # cost per study run; both project the paper's study (19 stimuli of up to 20 s).
    fps2, frames2, wall2 = study_fps(width, height, 2 * args.seconds, best_jobs)
    _, frames1, wall1 = study_fps(width, height, args.seconds, best_jobs)
    marginal = (frames2 - frames1) / max(wall2 - wall1, 1e-9)
    fixed = max(wall1 - frames1 / marginal, 0.0)
    print(f"study --jobs {best_jobs} at {2 * args.seconds:g} s: {frames2} frames in {wall2:6.1f} s = {fps2:6.2f} fps; "
          f"steady state {marginal:6.2f} fps ({marginal / best:4.2f} of the best bare), "
          f"fixed cost {fixed:4.1f} s per run of 4 stimuli")
    n = paper_frames()
    paper_wall = n / marginal + fixed * 19 / 4
    paper_ratio = n / paper_wall / best
    print(f"paper's 19 stimuli ({n} frames at most) at {width}x{height}: about {paper_wall / 60:.1f} min "
          f"(--jobs {best_jobs}); whole-study ratio {paper_ratio:.2f} of the best bare "
          f"(target >= 0.9: {'met' if paper_ratio >= 0.9 else 'NOT met'}); "
          f"at this benchmark's {args.seconds:g} s stimuli: {best_study / best:.2f}")


if __name__ == "__main__":
    main()
