"""``publish`` and ``collect`` of a Prolific study: its project and batch on the lab's Turkle
(through :mod:`.turkle_api`), the study URL for Prolific, the Prolific study fields (written,
never sent) and the batch's results downloaded.

One project and one batch per study phase, found again by name, so publishing twice reuses
them: the project's layout is updated, the batch (one row per counterbalanced sequence) is
created once; a batch of the same name whose rows differ is refused, not duplicated."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rlfd_study.csvfile import read_text
from rlfd_study.errors import InputError
from rlfd_study.platforms.prolific.layout import PROLIFIC_FIELDS, completion_code, completion_url
from rlfd_study.platforms.prolific.turkle_api import TurkleApi
from rlfd_study.study.config import StudyConfig

#: minutes for the introduction, the demographics and the screening questions
INTRO_MINUTES = 2.0


@dataclass(frozen=True)
class Published:
    project_id: int
    batch_id: int
    batch_created: bool
    study_url: str
    completion_code: str
    places: int
    minutes: int | None
    fields_file: Path


def turkle_url(cfg: StudyConfig) -> str:
    if not cfg.prolific.turkle_url:
        raise InputError(
            "a Prolific study needs the address of the lab's Turkle server", field="prolific.turkle_url"
        )
    return cfg.prolific.turkle_url


def study_name(cfg: StudyConfig, phase: str) -> str:
    """The name of the phase's Turkle project and batch (how a re-publish finds them)."""
    return f"rlfd-study {cfg.name} {phase}"


def study_url(base: str, batch_id: int) -> str:
    """The URL to paste into Prolific: the batch's next task, Prolific's placeholders appended."""
    query = "&".join(f"{name}={{{{%{name}%}}}}" for name in PROLIFIC_FIELDS)
    return f"{base}/batch/{batch_id}/accept_next_task/?{query}"


def estimated_minutes(cfg: StudyConfig, durations_s: list[float] | None, sessions: int) -> int | None:
    """Minutes a participant needs: the longest sequence's videos watched once, each session's
    questions (``prolific.session_minutes``) and the introduction, rounded up (None: the
    videos are not rendered yet)."""
    if durations_s is None:
        return None
    video_s = max(durations_s, default=0.0)
    return math.ceil(INTRO_MINUTES + video_s / 60 + sessions * cfg.prolific.session_minutes)


def sequence_seconds(out: Path, phase: str, instructor_first: bool) -> list[float] | None:
    """Per participant of the phase, the seconds of every video they watch (from assignments.csv
    and stimuli.csv in ``out``; None without stimuli.csv)."""
    from rlfd_study.study.assignments import read_assignments
    from rlfd_study.study.manifest import read_manifest

    if not (out / "stimuli.csv").is_file():
        return None
    rows = read_manifest(out / "stimuli.csv")
    seconds = {r["stimulus_id"]: float(r["duration_s"]) for r in rows}
    instructor = {
        r["skill"]: float(r["duration_s"])
        for r in rows
        if r.get("role") == "instructor" and r["phase"] == phase
    }
    table = read_assignments(out / "assignments.csv")
    table = table[table["phase"] == phase]
    totals = []
    for _, group in table.groupby("participant_id"):
        total = sum(seconds.get(s, 0.0) for s in group["stimulus_id"])
        if instructor_first:
            total += sum(instructor.get(s, 0.0) for s in group["skill"])
        totals.append(total)
    return totals


def _find(items: list[dict], name: str) -> dict | None:
    return next((i for i in items if i.get("name") == name), None)


def _rows(text: str) -> list[tuple]:
    """A CSV's rows, each as its sorted (column, value) pairs, sorted (Turkle's input download
    orders the columns its own way)."""
    import csv
    import io

    return sorted(tuple(sorted(row.items())) for row in csv.DictReader(io.StringIO(text)))


def _lines(text: str) -> list[str]:
    return [line for line in text.replace("\r\n", "\n").split("\n") if line]


def publish(
    cfg: StudyConfig, api: TurkleApi, phase: str, layout_html: str, batch_file: Path, out: Path
) -> Published:
    """Create or update the phase's project (no login, one assignment per task) and create its
    batch once; write ``prolific_study_<phase>.json`` (the Prolific study fields) into ``out``."""
    import json

    from rlfd_study.fileio import atomic_write_text

    code = completion_code(cfg)
    completion_url(cfg)
    name = study_name(cfg, phase)
    batch_csv = read_text(batch_file, "the per-participant file")
    places = len(_lines(batch_csv)) - 1
    if places < 1:
        raise InputError("no participant rows: run counterbalance first", file=batch_file)
    project_fields = {
        "name": name,
        "filename": f"prolific_layout_{phase}.html",
        "html_template": layout_html,
        "login_required": False,
        "assignments_per_task": 1,
    }
    project = _find(api.pages("/api/projects/"), name)
    if project is None:
        project = api.json("POST", "/api/projects/", project_fields)
    else:
        project = api.json("PATCH", f"/api/projects/{project['id']}/", project_fields)
    batch: Any = _find(api.pages(f"/api/projects/{project['id']}/batches/"), name)
    created = batch is None
    if created:
        batch = api.json(
            "POST",
            "/api/batches/",
            {
                "name": name,
                "project": project["id"],
                "filename": batch_file.name,
                "csv_text": batch_csv,
                "login_required": False,
                "assignments_per_task": 1,
            },
        )
    else:
        served = api.call("GET", f"/api/batches/{batch['id']}/input/").decode("utf-8")
        if _rows(served) != _rows(batch_csv):
            raise InputError(
                f"Turkle already has a batch {name!r} (id {batch['id']}) with other rows than {batch_file.name}: "
                "the design changed after publishing; rename the study (name:) to publish it as a new one",
                file=batch_file,
            )
    url = study_url(api.url, batch["id"])
    minutes = estimated_minutes(
        cfg, sequence_seconds(out, phase, cfg.survey.instructor_first), _sessions(cfg, phase)
    )
    fields = {
        "title": cfg.survey.title,
        "description": cfg.survey.background,
        "external_study_url": url,
        "completion_code": code,
        "completion_url": completion_url(cfg),
        "total_available_places": places,
        "estimated_completion_time_minutes": minutes,
        "device_compatibility": ["desktop"],
    }
    fields_file = atomic_write_text(out / f"prolific_study_{phase}.json", json.dumps(fields, indent=2) + "\n")
    return Published(project["id"], batch["id"], created, url, code, places, minutes, fields_file)


def _sessions(cfg: StudyConfig, phase: str) -> int:
    from rlfd_study.survey.layout import session_count

    return session_count(cfg, phase)


def collect(cfg: StudyConfig, api: TurkleApi, phase: str, out_dir: Path) -> tuple[Path, int]:
    """Download the phase's batch results into ``out_dir/prolific_results_<phase>.csv``
    (what ``analyze`` reads); returns the file and the number of submissions."""
    from rlfd_study.fileio import atomic_write_text

    name = study_name(cfg, phase)
    project = _find(api.pages("/api/projects/"), name)
    batch = None if project is None else _find(api.pages(f"/api/projects/{project['id']}/batches/"), name)
    if batch is None:
        raise InputError(f"Turkle has no batch {name!r}: publish the study first", field="--phase")
    text = api.call("GET", f"/api/batches/{batch['id']}/results/").decode("utf-8")
    path = atomic_write_text(out_dir / f"prolific_results_{phase}.csv", text, newline="\n")
    return path, max(len(_lines(text)) - 1, 0)
