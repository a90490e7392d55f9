"""SLURM job scripts for a study: one array task per shard, a merge job after them.

``rlfd-study sbatch STUDY --shards N --out DIR`` writes ``DIR/slurm/``:

* ``render.sbatch``: an array job ``1-N``; task ``I`` runs ``rlfd-study render STUDY
  --out DIR --shard I/N`` (the I-th of every N stimuli in sorted-id order, its own
  manifest ``stimuli.shard-I-of-N.csv``). ``--requeue``: a preempted or failed node's task
  starts again and skips every video it already finished (``render`` resumes by inputs
  hash), its log appended to.
* ``merge.sbatch``: submitted with ``--dependency=afterok:<array id>`` (runs only once
  every task succeeded): ``rlfd-study manifest merge`` of the N shard manifests into
  ``DIR/stimuli.csv``, then ``rlfd-study manifest check DIR``.
* ``submit.sh``: run on a login node; submits both and prints their job ids.

The scripts call the Python interpreter that ran ``sbatch`` (a venv's interpreter works
without activation), with ``MUJOCO_GL`` (default ``egl``) and ``RLFD_MOCAP_DIR`` as they
were, unless the job's environment sets them; ``LP_NUM_THREADS`` follows the CPUs SLURM
gave the task, so llvmpipe stays inside its allocation on a shared node. With ``--gpus``
SLURM sets ``CUDA_VISIBLE_DEVICES`` and MuJoCo's EGL renders on that GPU
(``MUJOCO_EGL_DEVICE_ID``, if set, is passed through).

The builders here are pure (text in, text out); :func:`write_slurm` writes the files.
"""

from __future__ import annotations

import os
import re
import shlex
import sys
from dataclasses import dataclass, field
from pathlib import Path

from rlfd_study.errors import InputError

#: SLURM's time formats: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S
_TIME = re.compile(r"^(\d+-\d+(:\d+){0,2}|\d+(:\d+){0,2})$")
_NAME = re.compile(r"^[A-Za-z0-9_.,+-]+$")
_MEM = re.compile(r"^\d+[KMGT]?$")


@dataclass(frozen=True)
class SlurmOptions:
    """Resources and environment of the render tasks (the merge job takes 1 CPU, no GPU)."""

    shards: int
    job_name: str = "rlfd-study"
    partition: str | None = None
    time: str = "02:00:00"  # per render task
    cpus: int = 2  # per render task (llvmpipe threads on a CPU node)
    mem: str = "4G"  # per render task
    gpus: int = 0  # per render task: --gres=gpu:N
    jobs: int = 1  # `render --jobs` inside a task
    extra: tuple[str, ...] = ()  # extra #SBATCH lines for both jobs (account, qos, constraint ...)
    setup: tuple[str, ...] = ()  # shell lines run before rlfd-study (module load ...)
    merge_time: str = "00:30:00"
    python: str = field(default_factory=lambda: sys.executable)
    env: tuple[tuple[str, str], ...] = ()  # defaults baked in; the job's own environment wins

    def check(self) -> None:
        """InputError naming the option for anything SLURM would reject later, on the cluster."""
        if self.shards < 1:
            raise InputError(f"needs at least 1 shard, got {self.shards}", field="--shards")
        for name, count in (("--cpus", self.cpus), ("--jobs", self.jobs)):
            if count < 1:
                raise InputError(f"must be at least 1, got {count}", field=name)
        if self.gpus < 0:
            raise InputError(f"must be 0 (CPU rendering) or more, got {self.gpus}", field="--gpus")
        for name, value in (("--time", self.time), ("--merge-time", self.merge_time)):
            if not _TIME.match(value):
                raise InputError(
                    f"expected a SLURM time such as 90, 02:00:00 or 1-00:00:00, got {value!r}", field=name
                )
        if not _MEM.match(self.mem):
            raise InputError(
                f"expected a SLURM memory size such as 4G or 8000M, got {self.mem!r}", field="--mem"
            )
        for name, label in (("--partition", self.partition), ("--job-name", self.job_name)):
            if label is not None and not _NAME.match(label):
                raise InputError(f"expected letters, digits and _.,+- only, got {label!r}", field=name)
        for line in self.extra:
            if "\n" in line or not extra_line(line).startswith("#SBATCH --"):
                raise InputError(
                    f"expected one sbatch option such as --account=lab or '#SBATCH --qos=long', got {line!r}",
                    field="--sbatch",
                )
        for line in self.setup:
            if "\n" in line:
                raise InputError(f"one shell line per --setup, got {line!r}", field="--setup")


def extra_line(text: str) -> str:
    """``--account=lab`` or ``#SBATCH --account=lab`` -> ``#SBATCH --account=lab``."""
    text = text.strip()
    return text if text.startswith("#SBATCH") else f"#SBATCH {text}"


def shard_manifests(shards: int) -> list[str]:
    """The manifest names the N array tasks write (``rlfd_study.study.run.shard_manifest``)."""
    return [f"stimuli.shard-{i}-of-{shards}.csv" for i in range(1, shards + 1)]


def _environment(opts: SlurmOptions) -> list[str]:
    lines = []
    for key, value in opts.env:
        lines.append(f'export {key}="${{{key}:-{_dq(value)}}}"')
    return lines


def _dq(value: str) -> str:
    """``value`` safe inside a double-quoted shell word."""
    return re.sub(r'([\\"$`])', r"\\\1", value)


@dataclass(frozen=True)
class _Job:
    """The resources one job script asks for: the render tasks' come from the options,
    the merge job's are fixed (1 CPU, 2G, no GPU)."""

    name: str
    log: Path  # SLURM's --output pattern
    time: str
    cpus: int
    mem: str
    gpus: int


def _header(opts: SlurmOptions, job: _Job) -> list[str]:
    lines = [
        "#!/usr/bin/env bash",
        f"#SBATCH --job-name={job.name}",
        f"#SBATCH --time={job.time}",
        "#SBATCH --nodes=1",
        "#SBATCH --ntasks=1",
        f"#SBATCH --cpus-per-task={job.cpus}",
        f"#SBATCH --mem={job.mem}",
    ]
    if opts.partition:
        lines.append(f"#SBATCH --partition={opts.partition}")
    if job.gpus:
        lines.append(f"#SBATCH --gres=gpu:{job.gpus}")
    lines.append(f"#SBATCH --output={job.log}")
    lines.append("#SBATCH --open-mode=append")
    lines += [extra_line(e) for e in opts.extra]
    return lines


def render_script(study: Path, out: Path, opts: SlurmOptions) -> str:
    """The array job: task I of N renders shard I/N of the study into ``out``."""
    slurm = out / "slurm"
    log = slurm / "logs" / "render-%A_%a.out"
    lines = _header(opts, _Job(opts.job_name, log, opts.time, opts.cpus, opts.mem, opts.gpus))
    lines += [
        f"#SBATCH --array=1-{opts.shards}",
        "#SBATCH --requeue",
        "",
        f"# Renders shard $SLURM_ARRAY_TASK_ID/{opts.shards} of {study.name}; written by `rlfd-study sbatch`.",
        "# A requeued task skips the videos it already finished (render resumes by inputs hash).",
        "set -euo pipefail",
        *_environment(opts),
        'export LP_NUM_THREADS="${LP_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}"  # llvmpipe: the CPUs allocated',
        *opts.setup,
        'echo "shard ${SLURM_ARRAY_TASK_ID}/'
        + str(opts.shards)
        + ' on $(hostname), restart ${SLURM_RESTART_COUNT:-0}"',
        f"{shlex.quote(opts.python)} -m rlfd_study.cli render {shlex.quote(str(study))} "
        f'--out {shlex.quote(str(out))} --shard "${{SLURM_ARRAY_TASK_ID}}/{opts.shards}" '
        f"--jobs {opts.jobs} --no-progress",
        "",
    ]
    return "\n".join(lines)


def merge_script(study: Path, out: Path, opts: SlurmOptions) -> str:
    """The merge job: the N shard manifests -> ``out/stimuli.csv``, then check every video."""
    slurm = out / "slurm"
    log = slurm / "logs" / "merge-%j.out"
    lines = _header(opts, _Job(f"{opts.job_name}-merge", log, opts.merge_time, cpus=1, mem="2G", gpus=0))
    manifests = " ".join(shlex.quote(str(out / m)) for m in shard_manifests(opts.shards))
    py = shlex.quote(opts.python)
    lines += [
        "",
        f"# Merges the {opts.shards} shard manifests of {study.name} and checks the videos (after every",
        "# render task succeeded: submitted with --dependency=afterok). Written by `rlfd-study sbatch`.",
        "set -euo pipefail",
        *_environment(opts),
        *opts.setup,
        f"{py} -m rlfd_study.cli manifest merge {manifests} --out {shlex.quote(str(out / 'stimuli.csv'))}",
        f"{py} -m rlfd_study.cli manifest check {shlex.quote(str(out))}",
        "",
    ]
    return "\n".join(lines)


def submit_script(out: Path, opts: SlurmOptions) -> str:
    """``submit.sh``: submit the array, then the merge job after it; print both ids."""
    slurm = out / "slurm"
    q = shlex.quote
    return "\n".join(
        [
            "#!/usr/bin/env bash",
            "# Run on a login node: submits the render array and the merge job that waits for it.",
            "set -euo pipefail",
            f"mkdir -p {q(str(slurm / 'logs'))}",
            f"array=$(sbatch --parsable {q(str(slurm / 'render.sbatch'))})",
            "array=${array%%;*}  # --parsable prints id[;cluster]",
            f"merge=$(sbatch --parsable --dependency=afterok:${{array}} --kill-on-invalid-dep=yes {q(str(slurm / 'merge.sbatch'))})",
            "merge=${merge%%;*}",
            f'echo "render array job ${{array}} ({opts.shards} tasks, logs {slurm / "logs"}/render-${{array}}_<task>.out)"',
            f'echo "merge job ${{merge}} (after every render task succeeds: {out / "stimuli.csv"})"',
            'echo "watch: squeue -j ${array},${merge}"',
            "",
        ]
    )


def default_env() -> tuple[tuple[str, str], ...]:
    """Environment the jobs need, as it is where ``sbatch`` runs (the job's own wins)."""
    env = [("MUJOCO_GL", os.environ.get("MUJOCO_GL") or "egl")]
    for key in ("RLFD_MOCAP_DIR", "MUJOCO_EGL_DEVICE_ID"):
        if os.environ.get(key):
            env.append((key, os.environ[key]))
    return tuple(env)


def write_slurm(
    study: str | os.PathLike[str], out: str | os.PathLike[str], opts: SlurmOptions
) -> dict[str, Path]:
    """Write ``out/slurm/{render.sbatch, merge.sbatch, submit.sh}`` (scripts executable)
    and create ``out/slurm/logs``; paths in them are absolute. Returns the paths by name."""
    from rlfd_study.fileio import atomic_write_text

    opts.check()
    study, out = Path(study).resolve(), Path(out).resolve()
    slurm = out / "slurm"
    (slurm / "logs").mkdir(parents=True, exist_ok=True)
    files = {
        "render": (slurm / "render.sbatch", render_script(study, out, opts)),
        "merge": (slurm / "merge.sbatch", merge_script(study, out, opts)),
        "submit": (slurm / "submit.sh", submit_script(out, opts)),
    }
    for path, text in files.values():
        atomic_write_text(path, text)
        os.chmod(path, 0o755)
    return {name: path for name, (path, _) in files.items()}
