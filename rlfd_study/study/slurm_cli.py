"""``rlfd-study sbatch``: write the SLURM scripts of a study (:mod:`rlfd_study.study.slurm`)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, StudyArg, example, request_from, study_dir
from rlfd_study.errors import InputError

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig

app = App(help="SLURM: an array job of render shards and a merge job after it.")


def _line_option(flag: str, help: str) -> Any:
    """A repeatable option whose every value is one whole line (``LINE``)."""
    return typer.Option(flag, metavar="LINE", help=help)


@app.command(
    epilog=example(
        "rlfd-study sbatch configs/study.yaml --shards 8 --out /scratch/$USER/study --partition cpu"
    )
)
def sbatch(
    ctx: typer.Context,
    study: StudyArg,
    shards: Annotated[int, typer.Option("--shards", help="array tasks; task I renders --shard I/N")],
    out: Annotated[
        Optional[Path],
        typer.Option(
            "--out",
            metavar=OUT_DIR_METAVAR,
            help="output directory on a disk every node sees "
            "(default: output.dir of the study); the scripts go to OUT/slurm/",
        ),
    ] = None,
    partition: Annotated[
        Optional[str], typer.Option("--partition", help="SLURM partition (default: the cluster's)")
    ] = None,
    time: Annotated[str, typer.Option("--time", help="time limit of each render task")] = "02:00:00",
    cpus: Annotated[
        int, typer.Option("--cpus", help="CPUs per render task (llvmpipe threads on CPU nodes)")
    ] = 2,
    mem: Annotated[str, typer.Option("--mem", help="memory per render task")] = "4G",
    gpus: Annotated[
        int, typer.Option("--gpus", help="GPUs per render task (--gres=gpu:N; EGL renders on them)")
    ] = 0,
    jobs: Annotated[
        int, typer.Option("--jobs", help="`render --jobs` inside each task (more pay on a GPU node)")
    ] = 1,
    extra: Annotated[
        list[str],
        _line_option(
            "--sbatch", "an extra #SBATCH line for both jobs, e.g. --sbatch=--account=lab (repeatable)"
        ),
    ] = [],  # noqa: B006 - typer's default for a repeatable option, never mutated
    setup: Annotated[
        list[str],
        _line_option(
            "--setup", "a shell line run before rlfd-study in each job, e.g. 'module load mesa' (repeatable)"
        ),
    ] = [],  # noqa: B006 - typer's default for a repeatable option, never mutated
    job_name: Annotated[Optional[str], typer.Option("--job-name", help="default: rlfd-<study name>")] = None,
    merge_time: Annotated[str, typer.Option("--merge-time", help="time limit of the merge job")] = "00:30:00",
) -> None:
    """Write OUT/slurm/ (render.sbatch, merge.sbatch, submit.sh); run submit.sh on a login node."""
    from rlfd_study.study.slurm import SlurmOptions, default_env, write_slurm

    cfg, planned = _sharded_study(study, shards)
    opts = request_from(
        ctx,
        SlurmOptions,
        job_name=job_name or _default_job_name(cfg.name),
        extra=tuple(extra),
        setup=tuple(setup),
        env=default_env(),
    )
    files = write_slurm(study, study_dir(cfg, out), opts)
    for path in files.values():
        typer.echo(f"wrote {path}")
    per = -(-planned // shards)
    typer.echo(
        f"{planned} stimuli in {shards} array tasks (at most {per} each); on a login node run: {files['submit']}"
    )


def _sharded_study(study: Path, shards: int) -> tuple[StudyConfig, int]:
    """The study and its stimulus count; an InputError for a missing input or more shards
    than stimuli (here, not on the cluster an hour later)."""
    from rlfd_study.study.config import load_study
    from rlfd_study.study.plan import plan_study
    from rlfd_study.study.validation import input_problems

    cfg = load_study(study)
    problems = input_problems(cfg)
    if problems:
        raise InputError(problems=problems)
    planned = len(plan_study(cfg, hash_inputs=False))
    if shards > planned:
        raise InputError(
            f"the study has {planned} stimuli, so at most {planned} shards can have work; got {shards}",
            field="--shards",
        )
    return cfg, planned


def _default_job_name(study_name: str) -> str:
    """``rlfd-<study name>``, with what SLURM rejects in a job name replaced by ``-``."""
    return "rlfd-" + (re.sub(r"[^A-Za-z0-9_.+-]+", "-", study_name).strip("-") or "study")
