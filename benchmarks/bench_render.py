"""Rendering cost and quality of one stimulus frame, and the pipeline against the bare renderer.

    python benchmarks/bench_render.py [--size 1280x720] [--frames 24] [--seconds 3] [--repeat 3]
                                      [--skip-quality] [--skip-ratio]

Runs with ``LP_NUM_THREADS=1`` unless set (one core's cost per frame: what ``render --jobs 2``
gives each worker on a 2-core machine), and prints the load average beside every figure.
Scene: the boxing stimulus of configs/study-offline.yaml (CMU 13_17 from $RLFD_MOCAP_DIR or
../shared/mocap/cmu), else the bundled demo motion.

1. *profile*: where one frame's time goes, for each anti-aliasing setting: pose + scene
   update, the main colour pass, the shadow passes (MuJoCo renders the key light's depth
   map and then the whole scene again, lit by that light), MSAA resolve + readback, the
   post filter, RGB -> YUV 4:2:0, x264 (CPU milliseconds, best of two passes).
2. *quality*: each candidate (anti-aliasing x shadow-map size) against a reference of the
   same frames with 16 samples per pixel (MSAA 4x at twice the width and height, 4096
   shadow map, box-filtered down): SSIM (whole frame and thin limbs), PSNR, and the
   flicker of thin limbs (image_metrics.py), with each candidate's CPU ms per frame.
3. *ratio*: :func:`render_clip` (trajectory, scene, render, post filter, H.264, sidecars)
   against the bare renderer with the same settings (moving window, post filter; and
   MuJoCo's whole-frame ``Renderer`` for scale), interleaved runs, best of each; target >= 0.9.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("LP_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from bare_render import bundled, render_bare
from image_metrics import downsample, quality, thin_mask

from rlfd_study.robot.registry import load_robot

REPO = Path(__file__).resolve().parents[1]
#: (render.antialias, render.shadow_size) compared in the quality table
CANDIDATES = [
    ("msaa4", 2048),
    ("none", 2048),
    ("fxaa", 2048),
    ("msaa4", 1024),
    ("none", 1024),
    ("fxaa", 1024),
]
#: capsules, spheres and cylinders thinner than this radius are "thin limbs" (arms, hands, fingers)
THIN_RADIUS_M = 0.05


def load() -> str:
    return "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def stimulus_frames(width: int, height: int, frames: int, start_s: float = 2.0):
    """(scene built for 2x the size, qpos of ``frames`` consecutive frames, what it is)."""
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.render.pipeline import RenderSettings, Staging, default_actors, frame_qpos, stimulus_scene

    cmu = Path(os.environ.get("RLFD_MOCAP_DIR", REPO.parent / "shared" / "mocap" / "cmu"))
    if (cmu / "13.asf").exists():
        from rlfd_study.study.config import load_study
        from rlfd_study.study.skills import skill_motion

        cfg = load_study(REPO / "configs" / "study-offline.yaml")
        motion = skill_motion(cfg, "boxing", seconds=start_s + frames / 30.0 + 0.5)
        tracked, what = list(cfg.skills["boxing"].tracked), "boxing (CMU 13_17), mode AI"
    else:
        from rlfd_study.mocap.load import load_motion

        motion = load_motion(bundled("mocap", "demo_wave.bvh")).resample(30.0)
        start_s = 0.0
        tracked, what = ["head", "lhand", "rhand"], "demo_wave.bvh (no CMU clips here), mode AI"
    traj = robot_trajectory(
        motion, "AI", TrajectorySettings(delay_s=1.0, fps=30.0, tracked=tracked, seed=0, distance_m=2.0)
    )
    actors = default_actors(motion, 2.0, robot=load_robot("pepper"))
    scene = stimulus_scene(
        Staging("staged", actors=actors), RenderSettings(width=2 * width, height=2 * height)
    )
    first = int(round(start_s * 30))
    return scene, frame_qpos(scene, actors, traj)[first : first + frames], what


class Frames:
    """Renders rows of qpos with given quality settings (set before the GL context is made)."""

    def __init__(self, scene, qpos):
        from rlfd_study.render.gl import import_mujoco

        self.mj = import_mujoco()
        self.scene, self.qpos = scene, qpos
        self.data = self.mj.MjData(scene.model)

    def renderer(self, width, height, antialias, shadow):
        from rlfd_study.render.quality import msaa_samples

        m = self.scene.model
        m.vis.quality.offsamples = msaa_samples(antialias)
        m.vis.quality.shadowsize = shadow
        return self.mj.Renderer(m, height=height, width=width)

    def pose(self, q, r):
        mj = self.mj
        self.data.qpos[:] = q
        mj.mj_kinematics(self.scene.model, self.data)
        mj.mj_camlight(self.scene.model, self.data)
        r.update_scene(self.data, camera=self.scene.camera_id)

    def render(self, width, height, antialias, shadow, segmentation=False):
        """(frames (T, H, W, 3) before any post filter, CPU ms per frame of render())."""
        r = self.renderer(width, height, antialias, shadow)
        if segmentation:
            r.enable_segmentation_rendering()
        out, cpu = [], 0.0
        try:
            self.pose(self.qpos[0], r)
            r.render()  # warm-up: shaders
            for q in self.qpos:
                self.pose(q, r)
                c = time.process_time()
                out.append(r.render().copy())
                cpu += time.process_time() - c
        finally:
            r.close()
        return np.stack(out), 1e3 * cpu / len(self.qpos)


def profile(fr: Frames, width: int, height: int, settings) -> None:
    import av
    from OpenGL import GL

    from rlfd_study.render.quality import post_filter

    mj = fr.mj
    print(
        f"\n1. profile of one {width}x{height} frame, CPU ms (LP_NUM_THREADS={os.environ['LP_NUM_THREADS']}; {load()})"
    )
    print(
        f"   {'setting':16s} {'pose+scene':>10s} {'main pass':>9s} {'shadows':>8s} {'resolve+read':>12s} "
        f"{'filter':>6s} {'RGB->YUV':>8s} {'x264':>6s} {'total':>6s}"
    )
    for antialias, shadow in settings:
        r = fr.renderer(width, height, antialias, shadow)
        ctx, scn, rect = r._mjr_context, r._scene, r._rect
        rgb = np.empty((height, width, 3), np.uint8)
        filt = post_filter(antialias)
        best = None
        try:
            for _ in range(2):
                t = np.zeros(5)
                for q in fr.qpos:
                    c0 = time.process_time()
                    fr.pose(q, r)
                    c1 = time.process_time()
                    mj.mjr_setBuffer(mj.mjtFramebuffer.mjFB_OFFSCREEN, ctx)
                    scn.flags[mj.mjtRndFlag.mjRND_SHADOW] = 0
                    mj.mjr_render(rect, scn, ctx)
                    GL.glFinish()
                    c2 = time.process_time()
                    scn.flags[mj.mjtRndFlag.mjRND_SHADOW] = 1
                    mj.mjr_render(rect, scn, ctx)
                    GL.glFinish()
                    c3 = time.process_time()
                    mj.mjr_readPixels(rgb, None, rect, ctx)
                    c4 = time.process_time()
                    frame = np.flipud(rgb).copy()
                    if filt is not None:
                        frame = filt(frame)
                    c5 = time.process_time()
                    t += [c1 - c0, c2 - c1, (c3 - c2) - (c2 - c1), c4 - c3, c5 - c4]
                best = t if best is None or t.sum() < best.sum() else best
        finally:
            r.close()
        conv, enc = _encode_cost(av, rgb if filt is None else frame, fr, width, height)
        ms = 1e3 * best / len(fr.qpos)
        total = ms.sum() + conv + enc
        print(
            f"   {antialias + ' / ' + str(shadow):16s} {ms[0]:10.1f} {ms[1]:9.1f} {ms[2]:8.1f} {ms[3]:12.1f} "
            f"{ms[4]:6.1f} {conv:8.1f} {enc:6.1f} {total:6.1f}"
        )
    print(
        "   (main pass: the frame without shadows; shadows: the key light's depth map + the scene drawn again lit by it)"
    )


_ENCODE: dict = {}


def _encode_cost(av, frame, fr, width, height) -> tuple[float, float]:
    """CPU ms per frame of RGB->YUV and of x264 (veryfast, crf 20, 4 threads: VideoWriter's settings),
    measured once on rendered frames."""
    if _ENCODE:
        return _ENCODE["conv"], _ENCODE["enc"]
    frames, _ = fr.render(width, height, "none", 1024)
    with tempfile.TemporaryDirectory() as tmp:
        c = av.open(str(Path(tmp) / "x.mp4"), "w")
        s = c.add_stream(
            "libx264", rate=30, options={"crf": "20", "preset": "veryfast", "profile": "high", "threads": "4"}
        )
        s.width, s.height, s.pix_fmt = width, height, "yuv420p"
        t0 = time.process_time()
        yuv = [av.VideoFrame.from_ndarray(f, format="rgb24").reformat(format="yuv420p") for f in frames]
        t1 = time.process_time()
        for i, f in enumerate(yuv):
            f.pts = i
            for p in s.encode(f):
                c.mux(p)
        for p in s.encode(None):
            c.mux(p)
        t2 = time.process_time()
        c.close()
    _ENCODE.update(conv=1e3 * (t1 - t0) / len(frames), enc=1e3 * (t2 - t1) / len(frames))
    return _ENCODE["conv"], _ENCODE["enc"]


def quality_table(fr: Frames, width: int, height: int) -> None:
    from rlfd_study.render.quality import post_filter

    mj = fr.mj
    t0 = time.perf_counter()
    big, _ = fr.render(2 * width, 2 * height, "msaa4", 4096)
    ref = downsample(big, 2)
    del big
    seg, _ = fr.render(width, height, "none", 4096, segmentation=True)
    m = fr.scene.model
    ids = np.where(seg[..., 1] == int(mj.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
    kinds = [int(mj.mjtGeom.mjGEOM_SPHERE), int(mj.mjtGeom.mjGEOM_CAPSULE), int(mj.mjtGeom.mjGEOM_CYLINDER)]
    thin_geoms = np.flatnonzero((m.geom_size[:, 0] < THIN_RADIUS_M) & np.isin(m.geom_type, kinds))
    thin = thin_mask(ids, thin_geoms)
    print(
        f"\n2. quality against 16 samples per pixel (reference in {time.perf_counter() - t0:.0f} s; "
        f"{len(fr.qpos)} frames; thin limbs: {len(thin_geoms)} geoms thinner than {100 * THIN_RADIUS_M:.0f} cm, "
        f"{100 * thin.mean():.1f} % of the pixels; {load()})"
    )
    print(f"   {'setting':16s} {'CPU ms':>7s} {'SSIM':>7s} {'SSIM thin':>9s} {'PSNR dB':>7s} {'flicker':>7s}")
    rows = {}
    for antialias, shadow in CANDIDATES:
        frames, cpu = fr.render(width, height, antialias, shadow)
        filt = post_filter(antialias)
        if filt is not None:
            filt(frames[0])  # compiled once before timing
            c = time.process_time()
            frames = np.stack([filt(f) for f in frames])
            cpu += 1e3 * (time.process_time() - c) / len(frames)
        q = quality(frames, ref, thin)
        rows[(antialias, shadow)] = q
        print(
            f"   {antialias + ' / ' + str(shadow):16s} {cpu:7.1f} {q['ssim']:7.4f} {q['ssim_thin']:9.4f} "
            f"{q['psnr']:7.2f} {q['flicker']:7.2f}"
        )
    print("   (flicker: RMS luma error of the frame-to-frame change on thin limbs; lower is steadier)")
    # thresholds: the look of the 16-spp reference within SSIM 0.995 (0.975 on thin limbs), and at
    # least half of the thin-limb crawl that MSAA 4x removes removed (MSAA was turned on for it)
    limit = 0.5 * (rows[("none", 2048)]["flicker"] + rows[("msaa4", 2048)]["flicker"])
    for key, q in rows.items():
        ok = q["ssim"] >= 0.995 and q["ssim_thin"] >= 0.975 and q["flicker"] <= limit
        print(
            f"   {key[0] + ' / ' + str(key[1]):16s} {'meets' if ok else 'misses'} SSIM >= 0.995, thin SSIM >= 0.975, "
            f"flicker <= {limit:.2f}"
        )


def ratio(args, width: int, height: int) -> None:
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render.pipeline import (
        RenderSettings,
        Staging,
        default_actors,
        frame_qpos,
        render_clip,
        stimulus_scene,
    )
    from rlfd_study.render.quality import DEFAULT_ANTIALIAS, DEFAULT_SHADOW_SIZE, post_filter

    motion = load_motion(args.clip).resample(30.0).clip_seconds(0.0, args.seconds)
    tracked = ["lhand", "rhand", "head", "lfoot", "rfoot"]

    def trajectory():
        return robot_trajectory(
            motion,
            args.mode,
            TrajectorySettings(delay_s=0.5, fps=30.0, tracked=tracked, seed=0, distance_m=2.0),
        )

    actors = default_actors(motion, 2.0, robot=load_robot("pepper"))
    scene = stimulus_scene(Staging("staged", actors=actors), RenderSettings(width=width, height=height))
    qpos = frame_qpos(scene, actors, trajectory())
    n = len(qpos)
    from rlfd_study.render.partial import moving_windows, window_fraction

    window = moving_windows(scene, qpos, width, height)
    bare_runs, filt_runs, full_runs = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):  # interleaved, so a change in load hits all alike
            bare_runs.append(render_bare(scene, qpos, width, height))
            filt_runs.append(
                render_bare(scene, qpos, width, height, post=post_filter(DEFAULT_ANTIALIAS), window=window)
            )
            wall, cpu = time.perf_counter(), time.process_time()
            render_clip(motion, trajectory(), Path(tmp) / f"bench{k}.mp4", RenderSettings(width, height))
            full_runs.append((time.perf_counter() - wall, time.process_time() - cpu))
    (bw, bc), (fw, fc), (pw, pc) = min(bare_runs), min(filt_runs), min(full_runs)
    print(
        f"\n3. pipeline vs bare renderer, {width}x{height}, render.antialias={DEFAULT_ANTIALIAS}, "
        f"shadow_size={DEFAULT_SHADOW_SIZE}, {n} frames of {Path(args.clip).name}, mode {args.mode}, "
        f"best of {args.repeat} interleaved runs ({load()})"
    )
    for name, runs, (w, c) in (
        ("bare renderer", bare_runs, (bw, bc)),
        ("bare, window + filter", filt_runs, (fw, fc)),
        ("full pipeline", full_runs, (pw, pc)),
    ):
        print(
            f"   {name}: {n / w:6.2f} frames/s  (runs: {', '.join(f'{n / x:.2f}' for x, _ in runs)}; "
            f"{1000 * c / n:.0f} ms CPU/frame)"
        )
    frac = window_fraction(window, width, height)
    print(
        f"   ratio: {fw / pw:.3f} of the bare renderer with the same settings (window {100 * frac:.0f} % of the frame "
        f"+ post filter; target >= 0.9); {bw / pw:.3f} of MuJoCo's whole-frame Renderer"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--frames", type=int, default=24, help="consecutive frames profiled and compared")
    parser.add_argument(
        "--seconds", type=float, default=3.0, help="length of the clip of the ratio run (30 fps)"
    )
    parser.add_argument("--mode", default="AI")
    parser.add_argument(
        "--clip", default=str(bundled("mocap", "demo_wave.bvh")), help="motion of the ratio run"
    )
    parser.add_argument(
        "--repeat", type=int, default=3, help="interleaved runs of each; the best is reported"
    )
    parser.add_argument("--skip-quality", action="store_true")
    parser.add_argument("--skip-ratio", action="store_true")
    args = parser.parse_args()

    from rlfd_study.cliutil import parse_size
    from rlfd_study.render import gl

    width, height = parse_size(args.size)
    backend = gl.choose_backend()
    scene, qpos, what = stimulus_frames(width, height, args.frames)
    print(
        f"GL backend {backend}, {os.cpu_count()} CPUs, {width}x{height}, {len(qpos)} frames of {what}; {load()}"
    )
    fr = Frames(scene, qpos)
    profile(fr, width, height, [("msaa4", 2048), ("none", 2048), ("fxaa", 2048), ("fxaa", 1024)])
    if not args.skip_quality:
        quality_table(fr, width, height)
    if not args.skip_ratio:
        ratio(args, width, height)


if __name__ == "__main__":
    main()
