"""Rendering speed: the full stimulus pipeline against the bare MuJoCo renderer, one run.

    python benchmarks/bench_render.py [--size 1280x720] [--seconds 2] [--mode AI]

1. *bare*: the physical limit of this machine's GL. The same composed scene, the same
   camera, the same poses; per frame only ``mj_kinematics`` + ``update_scene`` +
   ``Renderer.render`` (pixels read once), nothing encoded or written.
2. *pipeline*: :func:`rlfd_study.render.pipeline.render_clip` from the motion: robot
   trajectory (attention particle filters, imitation), scene composition and camera fit,
   per-frame qpos, rendering, H.264 encoding on the writer thread, MP4 + scene + poster +
   contact sheet written.

Prints both frame rates and their ratio (target: >= 0.9 at 1280x720). The two are run
alternately ``--repeat`` times and the best run of each is compared (every run is printed),
so other load on the machine shows up as spread instead of skewing the ratio. CPU
milliseconds per frame (all threads: llvmpipe's and the encoder's) are printed too.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from bare_render import render_bare

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--seconds", type=float, default=3.0, help="length of the clip rendered (30 fps)")
    parser.add_argument("--mode", default="AI")
    parser.add_argument("--clip", default=str(REPO / "mocap" / "demo_wave.bvh"))
    parser.add_argument("--repeat", type=int, default=3, help="interleaved runs of each; the best is reported")
    args = parser.parse_args()

    from rlfd_study.cliutil import parse_size
    from rlfd_study.render import gl

    width, height = parse_size(args.size)
    backend = gl.choose_backend()

    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render.pipeline import default_actors, frame_qpos, render_clip, stimulus_scene

    motion = load_motion(args.clip).resample(30.0).clip_seconds(0.0, args.seconds)
    tracked = ["lhand", "rhand", "head", "lfoot", "rfoot"]

    def trajectory():
        return robot_trajectory(motion, args.mode, delay_s=0.5, fps=30.0, tracked=tracked, seed=0, distance_m=2.0)

    actors = default_actors(motion, 2.0)
    scene = stimulus_scene(actors, "staged", width=width, height=height, distance_m=2.0)
    qpos = frame_qpos(scene, actors, trajectory())
    n = len(qpos)

    def bare() -> tuple[float, float]:
        return render_bare(scene, qpos, width, height)

    def pipeline(out: Path) -> tuple[float, float]:
        wall, cpu = time.perf_counter(), time.process_time()
        render_clip(motion, trajectory(), out, width=width, height=height)
        return time.perf_counter() - wall, time.process_time() - cpu

    bare_runs, full_runs = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):  # interleaved, so a change in load hits both alike
            bare_runs.append(bare())
            full_runs.append(pipeline(Path(tmp) / f"bench{k}.mp4"))
    bare_wall, bare_cpu = min(bare_runs)
    full_wall, full_cpu = min(full_runs)
    print(f"GL backend {backend} ({os.environ.get('MUJOCO_GL')}), {os.cpu_count()} CPUs, "
          f"{width}x{height}, {n} frames, mode {args.mode}, best of {args.repeat} interleaved runs")
    print(f"bare renderer : {n / bare_wall:6.2f} frames/s  (runs: {', '.join(f'{n / w:.2f}' for w, _ in bare_runs)}; "
          f"{1000 * bare_cpu / n:.0f} ms CPU/frame)")
    print(f"full pipeline : {n / full_wall:6.2f} frames/s  (runs: {', '.join(f'{n / w:.2f}' for w, _ in full_runs)}; "
          f"{1000 * full_cpu / n:.0f} ms CPU/frame; trajectory + scene + render + H.264 + sidecars)")
    print(f"ratio         : {bare_wall / full_wall:.3f}  (target >= 0.9)")


if __name__ == "__main__":
    main()
