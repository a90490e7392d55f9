"""Mutated study configs through ``validate``, ``counterbalance``, ``survey`` and ``render-one``.

Every outcome is success or exit 2 with the study file's ``file:line``, never a traceback, and
nothing ``validate`` accepts fails later. The mutations are the concrete ones that once crashed
or were read wrong, then random ones: a YAML fragment (numbers of any size, booleans, YAML 1.1
forms, text, lists, null) put at a random key of configs/smoke.yaml or of the schema.
"""

from __future__ import annotations

import copy
import json
import os
import re
import tempfile
import traceback
from pathlib import Path
from types import UnionType
from typing import Union, get_args, get_origin

import annotated_types
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel
from render_cli import render_one_argv
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.study.config import StudyConfig, _models

REPO = Path(__file__).resolve().parents[1]
runner = CliRunner()


def _base() -> dict:
    data = yaml.safe_load((REPO / "configs" / "smoke.yaml").read_text())
    data["mocap"]["dir"] = str(REPO / "mocap")
    return data


BASE = _base()


def _leaf_paths(node, path: tuple = ()) -> list[tuple]:
    """Every key path of the smoke study down to a scalar or a list item, and every section."""
    out = [path] if path else []
    if isinstance(node, dict):
        return out + [p for k, v in node.items() for p in _leaf_paths(v, path + (k,))]
    if isinstance(node, list):
        return out + [path + (i,) for i in range(len(node))]
    return out


def _schema_paths(model: type[BaseModel], path: tuple = (), seen: tuple = ()) -> list[tuple]:
    """Every setting of the schema as a key path (skills as the smoke study's ``wave``)."""
    out = []
    for name, field in model.model_fields.items():
        if name == "base_dir":
            continue
        here = path + (name,) + (("wave",) if (model is StudyConfig and name == "skills") else ())
        out.append(here)
        for sub in _models(field.annotation):
            if sub not in seen and "list" not in str(field.annotation):
                out += _schema_paths(sub, here, seen + (model,))
    return out


PATHS = sorted(set(_leaf_paths(BASE)) | set(_schema_paths(StudyConfig)), key=str)

#: the YAML fragments that once crashed a command or were read wrong, and their neighbours
SPECIAL = [
    "1:30",
    "0x10",
    "0o17",
    "010",
    "1_000",
    "yes",
    "no",
    "on",
    "off",
    "true",
    "false",
    "~",
    "''",
    ".nan",
    ".inf",
    "-.inf",
    "1e308",
    "-1e308",
    "1e-308",
    "1e999",
    "0",
    "-1",
    "1",
    "2",
    "0.5",
    "7.99",
    "2001-12-14",
    "[]",
    "{}",
    "[1, 1]",
    "[1, 2]",
    "[0.5, 0.5]",
    "[[head], lhand]",
    "[head, head]",
    "{pos: [0, 0], size: [1, 1, 1]}",
    "{position: [1e308, 0, 1], lookat: [0, 0, 1]}",
    '"demo\\0wave.bvh"',
    "a" * 300 + ".bvh",
    "9" * 4301,
    "-" + "9" * 40,
    "18446744073709551616",
]

fragments = st.one_of(
    st.sampled_from(SPECIAL),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.text(max_size=12).map(json.dumps),
    st.lists(st.integers(min_value=-2, max_value=300), max_size=3).map(str),
)


def _field_at(path: tuple):
    """The schema field a key path names (None for a list item or a dict key)."""
    models, field = [StudyConfig], None
    for part in path:
        if part == "wave" and field is not None and "dict" in str(field.annotation):
            continue
        found = [m.model_fields[part] for m in models if isinstance(part, str) and part in m.model_fields]
        if not found:
            return None
        field = found[0]
        models = _models(field.annotation)
    return field


def _numeric_kind(field) -> type | None:
    """int or float for a scalar number setting (optional or not), else None."""
    union = get_origin(field.annotation) in (Union, UnionType)
    kinds = set(get_args(field.annotation) if union else (field.annotation,)) - {type(None)}
    return kinds.pop() if len(kinds) == 1 and kinds <= {int, float} else None


def bounds(field) -> tuple[float | None, float | None, bool, bool]:
    """``(low, high, low_open, high_open)`` of a numeric field (None where unbounded)."""
    low = high = None
    low_open = high_open = False
    for m in field.metadata:
        if isinstance(m, (annotated_types.Ge, annotated_types.Gt)):
            low, low_open = (m.ge, False) if isinstance(m, annotated_types.Ge) else (m.gt, True)
        if isinstance(m, (annotated_types.Le, annotated_types.Lt)):
            high, high_open = (m.le, False) if isinstance(m, annotated_types.Le) else (m.lt, True)
    return low, high, low_open, high_open


#: every numeric setting of the schema: (key path, field)
NUMERIC = [(p, f) for p in PATHS if (f := _field_at(p)) is not None and _numeric_kind(f) is not None]


def _in_bounds(path: tuple, field) -> st.SearchStrategy:
    low, high, low_open, high_open = bounds(field)
    if _numeric_kind(field) is int:
        lo, hi = int(low) + low_open, int(high) - high_open
        values = st.one_of(st.sampled_from([lo, hi]), st.integers(lo, hi))
    else:
        floats = st.floats(low, high, exclude_min=low_open, exclude_max=high_open)
        values = st.one_of(floats, floats.map(lambda v: float(round(v))).filter(lambda v: low <= v <= high))
    return st.tuples(st.just(path), values.map(repr))


#: a value inside its setting's declared bounds: what validate may accept, so what must run
in_bounds = st.sampled_from(NUMERIC).flatmap(lambda pf: _in_bounds(*pf))
mutations = st.lists(
    st.one_of(st.tuples(st.sampled_from(PATHS), fragments), in_bounds), min_size=1, max_size=3
)


def _set(data, path: tuple, value) -> None:
    for part in path[:-1]:
        if isinstance(data, list):
            data = data[part]
            continue
        if not isinstance(data.get(part), dict):
            data[part] = {}
        data = data[part]
    data[path[-1]] = value


def study_text(changes: list[tuple[tuple, str]]) -> str:
    """The smoke study with each (key path, raw YAML fragment) put in, later ones winning."""
    data = copy.deepcopy(BASE)
    for i, (path, _) in enumerate(changes):
        _set(data, path, f"__fuzz{i}__")
    text = yaml.safe_dump(data, sort_keys=False, width=10_000)
    for i, (_, fragment) in enumerate(changes):
        text = text.replace(f"__fuzz{i}__", fragment)
    return text


def _invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def check_outcome(res, study: Path, what: str) -> None:
    """Success, or exit 2 with the study file's name and a line; never a traceback."""
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        tb = "".join(traceback.format_exception(res.exception))
        pytest.fail(f"{what} raised on\n{study.read_text()}\n{tb}")
    assert res.exit_code in (0, 2), f"{what}: exit {res.exit_code}\n{res.output}"
    if res.exit_code == 2:
        assert re.search(rf"{re.escape(study.name)}:\d+: ", res.output), f"{what}: no file:line\n{res.output}"


def run_study(text: str, folder: Path, *, render: bool = False) -> int:
    """validate, counterbalance and survey (each a success or exit 2 at a line of the study), then,
    with ``render``, a 0.5 s render-one: each must succeed once validate has accepted. The exit
    code of validate."""
    study = folder / "study.yaml"
    study.write_text(text)
    res = _invoke("validate", study)
    check_outcome(res, study, "validate")
    accepted = res.exit_code == 0
    for args in (
        ("counterbalance", study, "--out", folder / "out"),
        ("survey", study, "--out", folder / "survey"),
    ):
        res = _invoke(*args)
        check_outcome(res, study, args[0])
        assert res.exit_code == 0 or not accepted, (
            f"validate accepted, {args[0]} refused:\n{text}\n{res.output}"
        )
    if not accepted:
        return 2
    if render:
        argv = render_one_argv(study, "AI", folder / "AI.mp4", "--seconds", "0.5", "--size", "64x36")
        res = runner.invoke(app, argv)
        check_outcome(res, study, "render-one")
        assert res.exit_code == 0, f"validate accepted, render-one refused:\n{text}\n{res.output}"
    return 0


def test_every_numeric_setting_is_bounded_on_both_sides():
    """A render can honour only a bounded setting: each number has a lowest and a highest value."""
    unbounded = [".".join(map(str, p)) for p, f in NUMERIC if None in bounds(f)[:2]]
    assert len(NUMERIC) > 40 and unbounded == []


def _mutated(*edits: tuple[str, str]) -> str:
    return study_text([(tuple(int(p) if p.isdigit() else p for p in key.split(".")), v) for key, v in edits])


#: (mutation, the field the error names): each once crashed or was accepted wrongly
REFUSED = [
    ((("render.crf", "0"),), "render.crf"),
    ((("render.crf", "true"),), "render.crf"),
    ((("engagement.gaze.min_fixation_s", "1e308"),), "engagement.gaze.min_fixation_s"),
    ((("skills.wave.file", "a" * 300 + ".bvh"),), "skills.wave.file"),
    ((("skills.wave.file", '"demo\\0wave.bvh"'),), "skills.wave.file"),
    ((("skills.wave.tracked", "[[head], lhand]"),), "skills.wave.tracked[0]"),
    ((("seed", "9" * 4301),), "seed"),
    ((("seed", "1:30"),), "seed"),
    ((("seed", "0x10"),), "seed"),
    ((("seed", "true"),), "seed"),
    ((("skills.wave.frames", "[1, 1]"), ("render.equal_length", "true")), "skills.wave.frames"),
    ((("qc.min_age", "90"), ("qc.max_age", "80")), "qc.min_age"),
    ((("survey.main_items", "[]"),), "survey.main_items"),
    ((("render.seconds", "1e-308"),), "render.seconds"),
    ((("skills.wave.start_s", "7.99"),), "skills.wave.start_s"),
    ((("skills.wave.end_s", "1e-308"),), "skills.wave.end_s"),
]


@pytest.mark.parametrize("edits, field", REFUSED, ids=[f for _, f in REFUSED])
def test_each_known_bad_config_is_one_error_at_its_field(tmp_path, edits, field):
    study = tmp_path / "study.yaml"
    study.write_text(_mutated(*edits))
    res = _invoke("validate", study)
    check_outcome(res, study, "validate")
    assert res.exit_code == 2
    assert re.search(rf"study\.yaml:\d+: {re.escape(field)}: ", res.output), res.output


def test_yes_no_answers_are_text():
    screening = "[{id: x, text: t, phases: [main], criterion: c, eligible: no}]"
    with tempfile.TemporaryDirectory() as folder:
        assert run_study(_mutated(("survey.screening", screening)), Path(folder)) == 0


#: the edges of the bounds, which render must honour (mode AI: gaze and imitation both run)
EDGES = [
    (
        ("render.crf", "1"),
        ("engagement.gaze.min_fixation_s", "60"),
        ("engagement.gaze.saccade_s_per_deg", "1"),
        ("skills.wave.start_s", "7.5"),
    ),
    (("render.equal_length", "true"), ("skills.wave.frames", "[1, 2]")),
]


@pytest.mark.parametrize("edits", EDGES, ids=["crf-gaze-start", "two-frame-loop"])
def test_what_validate_accepts_at_the_bounds_renders(tmp_path, edits):
    assert run_study(_mutated(*edits), tmp_path, render=True) == 0


#: examples of the random test: 30 keep it near 20 s on 2 cores; set RLFD_FUZZ_EXAMPLES for a deeper run
FUZZ_EXAMPLES = int(os.environ.get("RLFD_FUZZ_EXAMPLES", "30"))


@settings(
    max_examples=FUZZ_EXAMPLES,
    deadline=None,
    derandomize=not os.environ.get("RLFD_FUZZ_EXAMPLES"),
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(mutations)
def test_random_mutations_are_accepted_whole_or_refused_at_a_line(changes):
    with tempfile.TemporaryDirectory() as folder:
        run_study(study_text(changes), Path(folder))


#: the settings a render reads beyond the schema's own checks (the engagement, the staging, the encoder)
RENDERED = [
    pf
    for pf in NUMERIC
    if pf[0][0] in ("engagement", "skills") or pf[0] in (("render", "crf"), ("render", "fps"))
]


@settings(
    max_examples=int(os.environ.get("RLFD_FUZZ_RENDERS", "2")),
    deadline=None,
    derandomize=not os.environ.get("RLFD_FUZZ_RENDERS"),
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(st.lists(st.sampled_from(RENDERED).flatmap(lambda pf: _in_bounds(*pf)), min_size=2, max_size=4))
def test_settings_within_their_bounds_render(changes):
    with tempfile.TemporaryDirectory() as folder:
        run_study(study_text(changes), Path(folder), render=True)
