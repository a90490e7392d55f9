"""Prolific (the survey on the lab's Turkle) as a :class:`~rlfd_study.platforms.base.Platform`:
each method hands over to the module of its format (see the package docstring)."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from rlfd_study.platforms.mturk.platform import BatchFormat, turkle_template_notes
from rlfd_study.platforms.prolific import layout, results, workers

#: every per-participant file of an output folder
GLOB = "prolific_batch_*.csv"


class Prolific(BatchFormat):
    """Prolific as a :class:`~rlfd_study.platforms.base.Platform`."""

    name = "prolific"
    participant_glob = GLOB

    def task_files(self, cfg, phase: str) -> dict[str, str]:
        return {layout.layout_name(phase): layout.build_prolific_layout(cfg, phase)}

    def layout_file(self, phase: str) -> str:
        return layout.layout_name(phase)

    def task_notes(self, files: dict[str, str], phase: str) -> list[str]:
        return turkle_template_notes(
            files, layout.layout_name(phase), ": raise TURKLE_TEMPLATE_LIMIT in its local_settings.py"
        )

    def participant_file(self, directory: str | os.PathLike[str], phase: str) -> Path:
        return Path(directory) / f"prolific_batch_{phase}.csv"

    def participant_files(self, directory: str | os.PathLike[str]) -> list[Path]:
        return sorted(Path(directory).glob(GLOB))

    def read_results(self, path):
        return results.read_results(path)

    def results_export(self, cfg, submissions, inputs, rng, posting):
        return results.results_export(cfg, submissions, inputs, rng, posting)

    def read_worker_list(self, path) -> list[str]:
        return workers.read_worker_list(path)

    def qualification_table(self, workers_: list[str], qualification: str, score: int = 1):
        return pd.DataFrame({"PROLIFIC_PID": workers_})

    def qualification_text(self, workers_: list[str], qualification: str, score: int = 1) -> str:
        return workers.block_list(workers_)
