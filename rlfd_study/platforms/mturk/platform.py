"""MTurk as a :class:`~rlfd_study.platforms.base.Platform`: each method hands over to the
module that owns the file format (see the package docstring)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from rlfd_study.platforms.mturk import batch, question, results, workers

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig

#: Turkle's default TURKLE_TEMPLATE_LIMIT (KB): larger layouts are refused by a stock Turkle site
TURKLE_TEMPLATE_KB = 64


def layout_name(phase: str) -> str:
    return f"hit_layout_{phase}.html"


def question_name(phase: str) -> str:
    return f"hit_question_{phase}.xml"


def turkle_template_notes(files: dict[str, str], name: str, advice: str) -> list[str]:
    """A note when the layout ``name`` of ``files`` is over Turkle's default template limit
    (``advice``: what to raise, in the platform's words)."""
    size_kb = len(files[name].encode("utf-8")) / 1024
    if size_kb <= TURKLE_TEMPLATE_KB:
        return []
    return [
        f"{name} is {size_kb:.0f} KB, above Turkle's default template limit of {TURKLE_TEMPLATE_KB} KB{advice}"
    ]


class BatchFormat:
    """The per-participant files in MTurk's batch format (``${variable}`` cells), which
    Turkle reads too: what every platform served through a batch shares."""

    def fill_variables(self, text: str, row: dict[str, str]) -> str:
        return question.fill_batch_row(text, row)

    def participant_variables(self, cfg: StudyConfig, phase: str) -> list[str]:
        return question.batch_variables(cfg, phase)

    def participant_rows(self, rows, base_url, phase, instructor=None):
        return batch.batch_rows(rows, base_url, phase, instructor)

    def write_participants(self, path, header, rows) -> Path:
        return batch.write_batch(path, header, rows)

    def read_participants(self, path, *, pad_short_rows: bool = False):
        return batch.read_batch(path, pad_short_rows=pad_short_rows)


class MTurk(BatchFormat):
    """MTurk as a :class:`~rlfd_study.platforms.base.Platform`."""

    name = "mturk"
    participant_glob = batch.GLOB
    #: CreateHIT's limit on the filled HTMLQuestion (bytes): a larger one is refused
    max_question_bytes = question.MAX_QUESTION_BYTES

    def task_files(self, cfg: StudyConfig, phase: str) -> dict[str, str]:
        """The layout and the HTMLQuestion; InputError when the filled question is over
        :attr:`max_question_bytes` (with the figure and what each item costs)."""
        from rlfd_study.survey.layout import build_layout

        xml_text = question.build_question_xml(cfg, phase)
        question.check_question_size(cfg, phase, xml_text, self.max_question_bytes)
        return {layout_name(phase): build_layout(cfg, phase), question_name(phase): xml_text}

    def layout_file(self, phase: str) -> str:
        return layout_name(phase)

    def task_notes(self, files: dict[str, str], phase: str) -> list[str]:
        return turkle_template_notes(
            files, layout_name(phase), " (raise TURKLE_TEMPLATE_LIMIT in its settings to use it there)"
        )

    def participant_file(self, directory: str | os.PathLike[str], phase: str) -> Path:
        return batch.batch_path(directory, phase)

    def participant_files(self, directory: str | os.PathLike[str]) -> list[Path]:
        return sorted(Path(directory).glob(batch.GLOB))

    def read_results(self, path):
        return results.read_results(path)

    def results_export(self, cfg: StudyConfig, submissions, inputs, rng, posting):
        return results.results_export(cfg, submissions, inputs, rng, posting)

    def read_worker_list(self, path) -> list[str]:
        return workers.read_worker_list(path)

    def qualification_table(self, workers_: list[str], qualification: str, score: int = 1):
        return workers.qualification_upload(workers_, qualification, score)

    def qualification_text(self, workers_: list[str], qualification: str, score: int = 1) -> str:
        return self.qualification_table(workers_, qualification, score).to_csv(
            index=False, lineterminator="\n"
        )
