"""``rlfd-study sbatch``: write the SLURM scripts of a study (:mod:`rlfd_study.study.slurm`)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Optional

import typer

from rlfd_study.cliutil import OUT_DIR_METAVAR, App, example, study_dir
from rlfd_study.errors import InputError

app = App(help="SLURM: an array job of render shards and a merge job after it.")


@app.command(
    epilog=example(
        "rlfd-study sbatch configs/study.yaml --shards 8 --out /scratch/$USER/study --partition cpu"
    )
)
def sbatch(
    study: Path = typer.Argument(..., help="study YAML (e.g. configs/study.yaml)"),
    shards: int = typer.Option(..., "--shards", help="array tasks; task I renders --shard I/N"),
    out: Optional[Path] = typer.Option(
        None,
        "--out",
        metavar=OUT_DIR_METAVAR,
        help="output directory on a disk every node sees "
        "(default: output.dir of the study); the scripts go to OUT/slurm/",
    ),
    partition: Optional[str] = typer.Option(
        None, "--partition", help="SLURM partition (default: the cluster's)"
    ),
    time: str = typer.Option("02:00:00", "--time", help="time limit of each render task"),
    cpus: int = typer.Option(2, "--cpus", help="CPUs per render task (llvmpipe threads on CPU nodes)"),
    mem: str = typer.Option("4G", "--mem", help="memory per render task"),
    gpus: int = typer.Option(0, "--gpus", help="GPUs per render task (--gres=gpu:N; EGL renders on them)"),
    jobs: int = typer.Option(1, "--jobs", help="`render --jobs` inside each task (more pay on a GPU node)"),
    extra: list[str] = typer.Option(
        [],
        "--sbatch",
        metavar="LINE",
        help="an extra #SBATCH line for both jobs, e.g. --sbatch=--account=lab (repeatable)",
    ),
    setup: list[str] = typer.Option(
        [],
        "--setup",
        metavar="LINE",
        help="a shell line run before rlfd-study in each job, e.g. 'module load mesa' (repeatable)",
    ),
    job_name: Optional[str] = typer.Option(None, "--job-name", help="default: rlfd-<study name>"),
    merge_time: str = typer.Option("00:30:00", "--merge-time", help="time limit of the merge job"),
) -> None:
    """Write OUT/slurm/ (render.sbatch, merge.sbatch, submit.sh); run submit.sh on a login node."""
    from rlfd_study.study.config import input_problems, load_study
    from rlfd_study.study.plan import plan_study
    from rlfd_study.study.slurm import SlurmOptions, default_env, write_slurm

    cfg = load_study(study)
    problems = input_problems(cfg)
    if problems:  # fail here, not on the cluster an hour later
        raise InputError(problems=problems)
    planned = len(plan_study(cfg, hash_inputs=False))
    if shards > planned:
        raise InputError(
            f"the study has {planned} stimuli, so at most {planned} shards can have work; got {shards}",
            field="--shards",
        )
    name = job_name or "rlfd-" + (re.sub(r"[^A-Za-z0-9_.+-]+", "-", cfg.name).strip("-") or "study")
    opts = SlurmOptions(
        shards=shards,
        job_name=name,
        partition=partition,
        time=time,
        cpus=cpus,
        mem=mem,
        gpus=gpus,
        jobs=jobs,
        extra=tuple(extra),
        setup=tuple(setup),
        merge_time=merge_time,
        env=default_env(),
    )
    target = study_dir(cfg, out)
    files = write_slurm(study, target, opts)
    for path in files.values():
        typer.echo(f"wrote {path}")
    per = -(-planned // shards)
    typer.echo(
        f"{planned} stimuli in {shards} array tasks (at most {per} each); on a login node run: {files['submit']}"
    )
