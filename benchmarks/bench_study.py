"""Whole-study rendering time of configs/study-offline.yaml at its size (1280x720): projected
from measured CPU time, or measured (``--measure``: renders the whole study).

    python benchmarks/bench_study.py [--study configs/study-offline.yaml] [--sample 24] [--jobs N]
    python benchmarks/bench_study.py --measure [--jobs 2]     # the real thing, ~13 min on 2 cores

*Projection* (default, what a loaded machine can still tell): the study's own plan gives
every video render renders (a video two phases share counts once) and its length (robot videos and instructor-alone clips, each skill as staged:
loops, equal length). For each skill, the real pipeline pieces run with the study's render
settings: staging, the full robot trajectory (attention + imitation), the scene with its
fitted camera, the moving window; then ``--sample`` frames spread over the whole clip go
through the window renderer, the post filter, RGB -> YUV and x264 (VideoWriter), robot and
instructor-alone alike. CPU seconds are summed over the study and shared out over the cores
(``render --jobs <cores>`` gives each worker one llvmpipe thread; CPU time, unlike wall
time, barely moves with other load on the machine): the videos are dealt to the workers in
the order render does (sorted ids, each to the first free worker), and the last worker to
finish gives the projected time.

*Measure* (``--measure``): ``render_study`` on the whole study into a temporary directory,
wall clock and CPU; only meaningful on an otherwise idle machine.

Prints the load average beside every figure.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from rlfd_study.robot.registry import load_robot

os.environ.setdefault("MUJOCO_GL", "egl")

REPO = Path(__file__).resolve().parents[1]
#: on the developers' 2-core machine (the issue's target: 15 min on a slower one, <= 12 min here)
TARGET_MIN = 12.0


def load() -> str:
    return "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def plan_frames(cfg) -> tuple[dict, list, int]:
    """(skill -> frames as staged, [(role, skill), ...] one per video render renders, the
    number of ids in the plan): a video two phases share is rendered once (shared_videos.py)."""
    from rlfd_study.study.plan import plan_study
    from rlfd_study.study.shared_videos import share
    from rlfd_study.study.skills import skill_staging

    plan = plan_study(cfg)
    frames = {s.skill: skill_staging(cfg, s.skill).motion.n_frames for s in plan}
    plan = sorted(plan, key=lambda s: s.stimulus_id)  # the order render hands them to the workers
    rendered = share(plan, plan, {}).render
    return frames, [(s.role, s.skill) for s in rendered], len(plan)


def skill_costs(cfg, skill: str, sample: int) -> dict[str, tuple[float, float]]:
    """role -> (fixed CPU s per video, CPU s per frame) for one skill, from the real pieces."""
    import numpy as np

    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.render.gl import import_mujoco, make_renderer
    from rlfd_study.render.partial import WindowRenderer, moving_windows, window_fraction
    from rlfd_study.render.pipeline import RenderSettings, Staging, default_actors, frame_qpos, stimulus_scene
    from rlfd_study.render.quality import post_filter
    from rlfd_study.render.video import EncoderSettings, VideoWriter
    from rlfd_study.study.skills import skill_camera, skill_staging
    from rlfd_study.study.trajectory import trajectory_settings

    mujoco = import_mujoco()
    r = cfg.render
    robot = load_robot(cfg.robot)
    out = {}
    for role in ("robot", "instructor"):
        c0 = time.process_time()
        staged = skill_staging(cfg, skill)
        motion = staged.motion
        if role == "robot":
            delay = cfg.main.delay if cfg.main else 1.0
            traj = robot_trajectory(
                motion, "AI", trajectory_settings(cfg, skill, delay_s=delay, seed=cfg.seed)
            )
            angles = traj.angles
        else:
            angles = np.repeat(robot.rest_pose[None, :], motion.n_frames, axis=0)
        actors = default_actors(motion, float(r.distance_m), support=staged.support, robot=robot)
        staging = Staging(
            skill_camera(cfg, skill), float(r.distance_m), actors, include_robot=role == "robot"
        )
        settings = RenderSettings(r.width, r.height, antialias=r.antialias, shadow_size=r.shadow_size)
        scene = stimulus_scene(staging, settings)
        qpos = frame_qpos(scene, actors, type("T", (), {"angles": angles})())
        windows = moving_windows(scene, qpos, r.width, r.height)
        fixed = time.process_time() - c0
        picks = np.linspace(0, len(qpos) - 1, min(sample, len(qpos))).astype(int)
        data = mujoco.MjData(scene.model)
        renderer = make_renderer(scene.model, r.width, r.height)
        # each sampled frame drawn in its own window (what it costs; the picture is not kept)
        frames = WindowRenderer(
            renderer, r.width, r.height, None if windows is None else windows[[picks[0], *picks]]
        )
        filt = post_filter(r.antialias)
        with tempfile.TemporaryDirectory() as tmp:
            writer = VideoWriter(
                Path(tmp) / "x.mp4", r.width, r.height, r.fps, EncoderSettings(crf=r.crf)
            ).open()
            try:
                for k, t in enumerate([picks[0], *picks]):  # the first: background frame + shader warm-up
                    if k == 1:
                        c1 = time.process_time()
                    data.qpos[:] = qpos[t]
                    mujoco.mj_kinematics(scene.model, data)
                    mujoco.mj_camlight(scene.model, data)
                    renderer.update_scene(data, camera=scene.camera_id)
                    frame = frames.render()
                    writer.write(frame if filt is None else filt(frame))
                writer.close()  # flushes x264: its CPU counts (encoder threads are in process_time)
                per_frame = (time.process_time() - c1) / len(picks)
            finally:
                writer.abort()
                renderer.close()
        frac = window_fraction(windows, r.width, r.height)
        out[role] = (fixed, per_frame)
        print(
            f"   {skill:9s} {role:10s} {len(qpos):4d} frames; window {100 * frac:3.0f} % of the frame; "
            f"{1e3 * per_frame:6.1f} ms CPU/frame, {fixed:5.1f} s CPU per video before the frames ({load()})",
            flush=True,
        )
    return out


def measure(cfg, jobs: int, keep: str | None = None) -> None:
    from rlfd_study.study.run import RunRequest, render_study

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(keep) if keep else Path(tmp) / "out"
        print(f"rendering the whole study with --jobs {jobs} into {out} ({load()}) ...", flush=True)
        t0, c0 = time.perf_counter(), os.times()
        summary = render_study(cfg, out, RunRequest(jobs=jobs, progress=False, log=lambda s: None))
        wall = time.perf_counter() - t0
        c1 = os.times()
        cpu = (c1.user + c1.system + c1.children_user + c1.children_system) - (
            c0.user + c0.system + c0.children_user + c0.children_system
        )
    verdict = "met" if wall / 60 <= TARGET_MIN else "NOT met"
    print(
        f"MEASURED: {summary.planned} ids: {len(summary.rendered)} videos rendered, {len(summary.shared)} ids "
        f"shared (copies of a video another phase shows), in {wall / 60:.1f} min wall, {cpu / 60:.1f} min CPU "
        f"(--jobs {jobs}, {load()}); target <= {TARGET_MIN:g} min: {verdict}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default=str(REPO / "configs" / "study-offline.yaml"))
    parser.add_argument("--sample", type=int, default=24, help="frames rendered per skill and role")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores)")
    parser.add_argument("--measure", action="store_true", help="render the whole study instead of projecting")
    parser.add_argument(
        "--keep", metavar="DIR", help="with --measure: render into DIR (a new folder) and keep it"
    )
    args = parser.parse_args()

    from rlfd_study.study.config import load_study
    from rlfd_study.study.validation import input_problems

    n_cores = cores()
    jobs = args.jobs or n_cores
    os.environ.setdefault(
        "LP_NUM_THREADS", str(max(1, n_cores // jobs))
    )  # as render --jobs sets it per worker
    cfg = load_study(args.study)
    problems = input_problems(cfg)
    if problems:
        raise SystemExit("\n".join(map(str, problems)))
    r = cfg.render
    print(
        f"{Path(args.study).name}: {r.width}x{r.height} at {r.fps:g} fps, antialias {r.antialias}, shadow map "
        f"{r.shadow_size}; {n_cores} cores, --jobs {jobs}, LP_NUM_THREADS={os.environ['LP_NUM_THREADS']}; {load()}"
    )
    if args.measure:
        measure(cfg, jobs, args.keep)
        return
    frames, videos, ids = plan_frames(cfg)
    total = {role: sum(frames[s] for ro, s in videos if ro == role) for role in ("robot", "instructor")}
    print(
        f"plan: {ids} ids, {len(videos)} videos to render ({ids - len(videos)} ids shared), {sum(total.values())} frames "
        f"({sum(ro == 'robot' for ro, _ in videos)} robot videos, {total['robot']} frames; "
        f"{sum(ro == 'instructor' for ro, _ in videos)} instructor-alone, {total['instructor']} frames)"
    )
    costs = {skill: skill_costs(cfg, skill, args.sample) for skill in dict.fromkeys(s for _, s in videos)}
    each = [costs[s][ro][0] + frames[s] * costs[s][ro][1] for ro, s in videos]
    cpu = sum(each)
    workers = [0.0] * min(jobs, n_cores)
    for c in each:  # each video to the first free worker
        workers[workers.index(min(workers))] += c
    wall = max(workers)
    verdict = "met" if wall / 60 <= TARGET_MIN else "NOT met"
    print(
        f"PROJECTED (from CPU time, not a measured run): {cpu / 60:.1f} min CPU for the whole study, "
        f"about {wall / 60:.1f} min on {min(jobs, n_cores)} cores with --jobs {jobs} (perfect sharing: "
        f"{cpu / min(jobs, n_cores) / 60:.1f} min) "
        f"(target <= {TARGET_MIN:g} min: {verdict}); {sum(total.values()) / wall:.1f} frames/s"
    )


if __name__ == "__main__":
    main()
