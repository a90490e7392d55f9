"""The QA report of a rendered study: ``qa.csv``, ``qa.md`` and one timeline PNG per stimulus.

:func:`stimulus_run` recomputes a stimulus's robot trajectory with the same function,
config and seed that ``render`` used (:func:`rlfd_study.study.stimulus.render_stimulus`:
``skill_staging`` then ``robot_trajectory``); everything in it is deterministic, so it is the
computation that drove the video. :func:`qa_table` evaluates :data:`.metrics.METRICS` on
each run; :func:`write_report` writes the files beside ``stimuli.csv`` (they reveal the
conditions: never into ``videos/``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from rlfd_study.csvfile import csv_text
from rlfd_study.errors import InputError
from rlfd_study.qa import body_contact, staging_metrics
from rlfd_study.qa.metrics import METRICS, StimulusRun, arm_directions, evaluate, measured_lag

if TYPE_CHECKING:
    from rlfd_study.engagement.settings import EngagementSettings
    from rlfd_study.study.config import StudyConfig

QA_DIR = "qa"  # timelines go to <out>/qa/<stimulus_id>.png

#: the modules that add their metric functions with :func:`rlfd_study.qa.metrics.register` when
#: imported (after the behaviour columns): the staging columns (seams, drift, support, span)
METRIC_MODULES = (body_contact, staging_metrics)


def stimulus_run(cfg: StudyConfig, row: dict) -> StimulusRun:
    """The run behind one stimuli.csv row (a robot stimulus)."""
    from rlfd_study.engagement.modes import robot_trajectory
    from rlfd_study.study.skills import skill_staging
    from rlfd_study.study.trajectory import trajectory_settings

    skill, mode = row["skill"], row["mode"]
    if skill not in cfg.skills:
        raise InputError(
            f"stimulus {row['stimulus_id']}: skill {skill!r} is not in the study "
            f"({', '.join(cfg.skills)}); was it rendered from another study file?",
            field="skill",
        )
    staging = skill_staging(cfg, skill)  # seams, clip and support for the staging metrics
    motion = staging.motion
    settings = trajectory_settings(cfg, skill, delay_s=row["delay_s"], seed=row["seed"])
    traj = robot_trajectory(motion, mode, settings)
    return StimulusRun(
        {k: "" if v is None else str(v) for k, v in row.items()},
        motion,
        traj,
        cast(float, settings.fps),  # trajectory_settings gives the study's fps and engagement
        cast("EngagementSettings", settings.engagement).imitation.style,
        extra={"staging": staging, "cfg": cfg},
        distance_m=settings.distance_m,
        robot=settings.robot,
    )


ID_COLUMNS = ["stimulus_id", "phase", "skill", "mode", "delay_s", "preset", "frames"]


def qa_table(runs: list[StimulusRun]) -> tuple[list[str], list[dict]]:
    """Header and rows: the stimulus's identity, then every metric column (union, first-seen order)."""
    rows, header = [], list(ID_COLUMNS)
    for run in runs:
        row: dict[str, str | float] = {k: run.row.get(k, "") for k in ID_COLUMNS}
        row["frames"] = str(run.trajectory.angles.shape[0])
        for k, v in evaluate(run).items():
            if k not in header:
                header.append(k)
            row[k] = v
        rows.append(row)
    return header, rows


def _fmt(v) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def qa_csv_text(header: list[str], rows: list[dict]) -> str:
    """``qa.csv``: figures to 4 significant digits, NaN and missing cells empty."""
    return csv_text(header, [{k: _fmt(row.get(k, "")) for k in header} for row in rows])


@dataclass(frozen=True)
class Column:
    """One column of a qa.md table: the qa.csv column, its heading with the unit, its target,
    and whether the figure is a share of frames (shown as a percentage)."""

    key: str
    heading: str
    target: str = ""
    percent: bool = False


#: qa.md's tables (title -> columns), narrow enough to read; qa.csv has every column
TABLES: dict[str, tuple[Column, ...]] = {
    "Gaze": (
        Column("attention_switches_per_s", "switches (1/s)", "<= 3"),
        Column("fixation_median_s", "fixation median (s)", ">= 0.3"),
        Column("fixation_p10_s", "fixation p10 (s)"),
        Column("gaze_miss_median_deg", "gaze miss median (deg)"),
        Column("attention_on_moving", "on the moving limb", percent=True),
    ),
    "Head and joint limits": (
        Column("head_speed_mean_dps", "head mean (deg/s)"),
        Column("head_speed_p95_dps", "head p95 (deg/s)"),
        Column("head_at_velocity_limit", "head at speed limit", "<= 2 %", percent=True),
        Column("head_at_joint_limit", "head at range limit", percent=True),
        Column("larm_at_velocity_limit", "L arm at speed limit", percent=True),
        Column("rarm_at_velocity_limit", "R arm at speed limit", percent=True),
        Column("arm_in_body", "arm through its body", "0 %", percent=True),
    ),
    "Imitation": (
        Column("imitation_lag_frames", "measured lag (frames)", "delay to delay + 1"),
        Column("imitation_delay_frames", "delay (frames)"),
        Column("imitation_fidelity_r", "fidelity r"),
    ),
    "Staging": (
        Column("seam_jump", "seam jump (x clip p99)", "<= 1"),
        Column("root_drift_m", "root drift (m)", "<= area_m"),
        Column("float_above_support_m", "float above support (m)", "<= 0.04"),
        Column("actors_span", "actors' span of the width", ">= 70 %", percent=True),
    ),
}


def significant(v: float, digits: int = 3) -> str:
    """``v`` to ``digits`` significant figures, without an exponent or trailing zeros
    (0.0001681 -> ``0.000168``, 16.47 -> ``16.5``, 129.04 -> ``129``)."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else str(v)
    places = digits - 1 - math.floor(math.log10(abs(v)))
    if places <= 0:
        return f"{round(v, places):.0f}"
    return f"{v:.{places}f}".rstrip("0").rstrip(".")


def _cell(v, column: Column) -> str:
    """A qa.md cell: 2-3 significant figures, a share as a percentage; empty where it does not apply."""
    if not isinstance(v, float):
        return str(v)
    if math.isnan(v):
        return ""
    return f"{significant(100 * v, 2)} %" if column.percent else significant(v)


def _table(title: str, columns: tuple[Column, ...], header: list[str], rows: list[dict]) -> list[str]:
    """One narrow table: the stimuli with a figure in it (none: no table)."""
    cols = [c for c in columns if c.key in header]
    cells = [(row, [_cell(row.get(c.key, ""), c) for c in cols]) for row in rows]
    cells = [(row, cs) for row, cs in cells if any(cs)]
    if not cells:
        return []
    lines = [f"## {title}", ""]
    lines.append(
        "| stimulus | skill | mode | delay (s) | preset | " + " | ".join(c.heading for c in cols) + " |"
    )
    lines.append("|---|---|---|---|---|" + "---|" * len(cols))
    lines.append("| | | | | target | " + " | ".join(c.target for c in cols) + " |")
    for row, cs in cells:
        lines.append(
            f"| {row['stimulus_id']} | {row['skill']} | {row['mode']} | {row['delay_s']} | {row.get('preset', '')} | "
            + " | ".join(cs)
            + " |"
        )
    return [*lines, ""]


def _flags(row: dict) -> list[str]:
    """What a reviewer should look at in this stimulus."""
    out = []
    g = lambda k: row.get(k, float("nan"))  # noqa: E731
    if g("attention_switches_per_s") > 3:
        out.append("attention switches > 3/s")
    if g("fixation_median_s") < 0.3:
        out.append("median fixation < 0.3 s")
    if g("head_at_velocity_limit") > 0.02:
        out.append("head at its velocity limit > 2 % of frames")
    if g("head_at_joint_limit") > 0.2:
        out.append(
            f"head at the end of its range in {g('head_at_joint_limit'):.0%} of frames "
            "(the attended joint is out of the head's reach there)"
        )
    lag, delay = g("imitation_lag_frames"), g("imitation_delay_frames")
    if not math.isnan(lag) and abs(lag - delay) > max(3, 0.2 * delay):
        out.append(f"measured imitation lag {lag:.0f} frames vs configured {delay:.0f}")
    if g("arm_in_body") > 0:
        out.append(f"an arm passes through the robot's own body in {g('arm_in_body'):.0%} of frames")
    if g("imitation_fidelity_r") < 0.5:
        out.append("imitation fidelity r < 0.5")
    return out


def markdown(header: list[str], rows: list[dict], images: dict[str, str], study_name: str) -> str:
    lines = [
        f"# Behaviour QA: {study_name}",
        "",
        "One row per stimulus, from the same computation that drove its video (`rlfd-study qa`). "
        "These figures reveal the conditions: keep this file off the video host.",
        "",
        "Figures to 2-3 significant digits; a percentage is a share of the stimulus's frames. "
        "The first row under each heading is the target. A stimulus a table does not apply to is "
        "left out of it. `preset`: the `engagement.preset` the stimulus was rendered with (stimuli.csv; "
        "docs/DEVIATIONS.md says what each does).",
        "",
    ]
    for title, columns in TABLES.items():
        lines += _table(title, columns, header, rows)
    lines += ["## Per stimulus", ""]
    for row in rows:
        sid = row["stimulus_id"]
        flags = _flags(row)
        lines.append(
            f"### {sid}: {row['skill']}, mode {row['mode']}"
            + (f", delay {row['delay_s']} s" if row["delay_s"] else "")
            + (f", preset {row['preset']}" if row.get("preset") else "")
        )
        lines.append("")
        lines.append("Check: " + "; ".join(flags) if flags else "No figure outside its target.")
        shares = {
            k[6:]: v
            for k, v in row.items()
            if k.startswith("share_") and isinstance(v, float) and not math.isnan(v)
        }
        if shares:
            lines.append("")
            lines.append(
                "Attention share: "
                + ", ".join(f"{j} {v:.0%}" for j, v in sorted(shares.items(), key=lambda kv: -kv[1]))
            )
        if sid in images:
            lines += ["", f"![timeline of {sid}]({images[sid]})"]
        lines.append("")
    lines += ["Full figures: `qa.csv` (every column; empty where a figure does not apply).", ""]
    return "\n".join(lines)


def timeline_png(run: StimulusRun, path: Path) -> Path:
    """Attended joint (and the filter's own choice) and head yaw/pitch over time; imitated vs
    instructor upper-arm direction. Written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rlfd_study.fileio import atomic_path

    tr = run.trajectory
    t = np.arange(tr.angles.shape[0]) / run.fps
    panels = (1 if run.has_attention else 0) + 1 + (1 if tr.fidelity is not None else 0)
    fig, grid = plt.subplots(panels, 1, figsize=(8, 1.8 * panels + 0.5), sharex=True, squeeze=False)
    axes = list(grid[:, 0])
    if run.has_attention:
        _attention_panel(axes.pop(0), run, t)
    _head_panel(axes[0], tr, t, run.robot)
    if tr.fidelity is not None:
        _imitation_panel(axes[1], run, t)
    axes[-1].set_xlabel("time (s)", fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=80, format="png")
    plt.close(fig)
    return path


def _attention_panel(ax, run: StimulusRun, t: np.ndarray) -> None:
    """The attended joint per frame, over the filter's own argmax."""
    tr = run.trajectory
    names = list(tr.tracked)
    if tr.filter_joint is not None:
        ax.plot(t, [names.index(j) for j in tr.filter_joint], ".", ms=2, color="0.7", label="filter's argmax")
    ax.plot(
        t,
        [names.index(j) for j in tr.attention_joint],
        drawstyle="steps-post",
        color="C0",
        lw=1.5,
        label="attended (gaze)",
    )
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    ax.set_title(
        f"{run.row.get('stimulus_id', '')}  {run.row.get('skill', '')}  mode {run.row.get('mode', '')}",
        fontsize=9,
    )


def _head_panel(ax, tr, t: np.ndarray, robot) -> None:
    """The head's yaw and pitch joints (``robot.head``) in degrees."""
    for k in robot.head:
        ax.plot(t, np.degrees(tr.angles[:, k]), label=robot.joint_names[k], lw=1)
    ax.set_ylabel("deg", fontsize=8)
    ax.legend(loc="upper right", fontsize=7, ncol=2)


#: the upper-arm elevation curves of the imitation panel: (who, direction component, style;
#: ``{robot}`` in a label is the robot's title)
_ARM_CURVES: list[tuple[str, int, dict[str, Any]]] = [
    ("human", 8, dict(color="0.3", lw=1, label="instructor R upper arm")),
    ("robot", 8, dict(color="C3", lw=1, label="{robot} R upper arm")),
    ("human", 2, dict(color="0.6", lw=1, ls="--", label="instructor L")),
    ("robot", 2, dict(color="C1", lw=1, ls="--", label="{robot} L")),
]


def _imitation_panel(ax, run: StimulusRun, t: np.ndarray) -> None:
    """Instructor's vs the robot's upper-arm elevation, with the measured lag and correlation."""
    tr = run.trajectory
    hum, rob = arm_directions(run)
    lag, r = measured_lag(hum, rob, int(3 * run.fps) + tr.delay_frames)
    # elevation of the upper arm (z of its direction in the torso frame), degrees
    for who, z, style in _ARM_CURVES:
        style = {**style, "label": style["label"].format(robot=run.robot.title)}
        ax.plot(t, np.degrees(np.arcsin(np.clip((hum if who == "human" else rob)[:, z], -1, 1))), **style)
    ax.set_ylabel("elevation deg", fontsize=8)
    ax.set_title(
        f"imitation: measured lag {lag:.1f} frames (configured {tr.delay_frames}), r = {r:.2f}", fontsize=8
    )
    ax.legend(loc="upper right", fontsize=6, ncol=4)


def write_report(
    out_dir: Path, runs: list[StimulusRun], study_name: str, *, timelines: bool = True
) -> tuple[Path, Path]:
    """``qa.csv`` and ``qa.md`` beside stimuli.csv, timelines in ``qa/``."""
    from rlfd_study.fileio import atomic_write_text

    header, rows = qa_table(runs)
    images = {}
    if timelines:
        (out_dir / QA_DIR).mkdir(exist_ok=True)
        for run in runs:
            sid = run.row.get("stimulus_id", "stimulus")
            timeline_png(run, out_dir / QA_DIR / f"{sid}.png")
            images[sid] = f"{QA_DIR}/{sid}.png"
    csv_path = atomic_write_text(out_dir / "qa.csv", qa_csv_text(header, rows))
    md_path = atomic_write_text(out_dir / "qa.md", markdown(header, rows, images, study_name), newline="\n")
    return csv_path, md_path


__all__ = ["stimulus_run", "qa_table", "write_report", "timeline_png", "METRICS"]
