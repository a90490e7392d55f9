"""How many worker processes ``render`` starts when ``--jobs`` is not given.

As many as there are usable cores, but no more than the available memory holds at
:data:`WORKER_BYTES` each, nor more than the videos to render; at least one. The choice
is :func:`default_jobs` (pure); :func:`usable_cores` and :func:`available_memory` read
the machine. An explicit ``--jobs N`` is used as given.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

GIB = 1024**3

#: peak resident memory of one render worker, with headroom. Measured with
#: ``/usr/bin/time -v`` ("Maximum resident set size"), Mesa llvmpipe, 2 cores:
#: configs/smoke.yaml (320x180, 2 s) 0.47 GiB with ``render --jobs 1`` and 0.44 GiB for the
#: largest process of ``--jobs 2``; one 1280x720 20 s video of configs/study-offline.yaml
#: (``render-one ... --skill boxing --mode AI``, 600 frames) 0.56 GiB. 1 GiB leaves room for
#: longer clips, larger frames and the parent process.
WORKER_BYTES = 1 * GIB


@dataclass(frozen=True)
class JobsChoice:
    """The number of workers and the line ``render`` prints to say why."""

    jobs: int
    reason: str


def default_jobs(cores: int, available_bytes: int | None, worker_bytes: int, videos: int) -> JobsChoice:
    """The fewest of ``cores``, what ``available_bytes`` holds at ``worker_bytes`` per worker
    (no bound when unknown) and ``videos``; at least 1."""
    limits = {f"{cores} core{'s' if cores != 1 else ''}": cores}
    if available_bytes is not None:
        memory = f"{available_bytes / GIB:.1f} GiB available, ~{worker_bytes / GIB:.1f} GiB per worker"
        limits[memory] = available_bytes // worker_bytes
    limits[f"{videos} video{'s' if videos != 1 else ''} to render"] = videos
    jobs = max(1, min(limits.values()))
    return JobsChoice(jobs, f"jobs: {jobs} ({', '.join(limits)}; --jobs N to choose)")


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity, e.g. a SLURM or container limit)."""
    if hasattr(os, "process_cpu_count"):  # Python 3.13+
        return os.process_cpu_count() or 1
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def available_memory(meminfo: Path = Path("/proc/meminfo")) -> int | None:
    """``MemAvailable`` of ``/proc/meminfo`` in bytes (None where there is no such file or line)."""
    try:
        text = meminfo.read_text()
    except OSError:
        return None
    for line in text.splitlines():
        name, _, value = line.partition(":")
        if name == "MemAvailable" and value.split():
            return int(value.split()[0]) * 1024  # kB
    return None


def choose_jobs(videos: int) -> JobsChoice:
    """The default number of jobs on this machine for ``videos`` videos."""
    return default_jobs(usable_cores(), available_memory(), WORKER_BYTES, videos)
