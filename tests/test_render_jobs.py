"""`render`'s default --jobs: the usable cores, bounded by the available memory and the videos."""

from __future__ import annotations

import os

from rlfd_study.study.job_count import GIB, WORKER_BYTES, available_memory, default_jobs, usable_cores


def test_the_fewest_of_cores_memory_and_videos_wins():
    assert default_jobs(8, 64 * GIB, GIB, 100).jobs == 8  # cores
    assert default_jobs(8, int(3.5 * GIB), GIB, 100).jobs == 3  # memory: 3 whole workers
    assert default_jobs(8, 64 * GIB, GIB, 2).jobs == 2  # videos
    assert default_jobs(8, None, GIB, 100).jobs == 8  # memory unknown: no bound


def test_at_least_one_job():
    assert default_jobs(8, GIB // 2, GIB, 10).jobs == 1
    assert default_jobs(1, 64 * GIB, GIB, 0).jobs == 1


def test_the_reason_names_every_bound():
    choice = default_jobs(2, int(21.3 * GIB), int(1.1 * GIB), 17)
    assert choice.reason == (
        "jobs: 2 (2 cores, 21.3 GiB available, ~1.1 GiB per worker, 17 videos to render; --jobs N to choose)"
    )
    assert default_jobs(1, None, GIB, 1).reason == "jobs: 1 (1 core, 1 video to render; --jobs N to choose)"


def test_available_memory_reads_memavailable(tmp_path):
    meminfo = tmp_path / "meminfo"
    meminfo.write_text("MemTotal:       32768000 kB\nMemFree:  1000 kB\nMemAvailable:   22334524 kB\n")
    assert available_memory(meminfo) == 22334524 * 1024
    meminfo.write_text("MemTotal:       32768000 kB\n")  # a kernel older than 3.14
    assert available_memory(meminfo) is None
    assert available_memory(tmp_path / "missing") is None


def test_this_machine():
    assert usable_cores() == len(os.sched_getaffinity(0))  # the affinity, not every core of the host
    assert available_memory() > WORKER_BYTES  # Linux: /proc/meminfo has MemAvailable
