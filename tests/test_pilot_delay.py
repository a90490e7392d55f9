"""``main.delay: from_pilot``: the main delay decided from a simulated pilot, as the paper decides
it (highest learning rating, above every other delay by the Bonferroni post hoc tests)."""

from __future__ import annotations

import hashlib
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest
from analysis_design import design
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.errors import InputError
from rlfd_study.study.config import load_study
from rlfd_study.study.pilot_delay import choose_pilot_delay, main_delay_s, pilot_delay, pilot_pending

SKILLS = {"boxing": "13_17", "rowing": "126_03", "swimming": "126_10", "frisbee": "124_01"}  # shared clips
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def means_yaml(path: Path, m05: float, m10: float, m20: float, sd: float) -> Path:
    path.write_text(
        "pilot:\n  items:\n    learning:\n      levels:\n"
        f"        0.5: {{mean: {m05}, sd: {sd}}}\n        1.0: {{mean: {m10}, sd: {sd}}}\n"
        f"        2.0: {{mean: {m20}, sd: {sd}}}\n"
    )
    return path


@pytest.fixture()
def study(tmp_path: Path) -> dict[str, Path]:
    path = tmp_path / "study.yaml"
    path.write_text(
        "name: from-pilot\nseed: 3\nskills:\n"
        + "".join(f"  {s}: {{clip: '{c}'}}\n" for s, c in SKILLS.items())
        + "main:\n  delay: from_pilot\n"
    )
    assignments = tmp_path / "assignments.csv"
    design().to_csv(assignments, index=False)
    return {
        "study": path,
        "assignments": assignments,
        "dir": tmp_path,
        "analysis": tmp_path / "out/analysis/pilot",
    }


def analysed_pilot(study, means: Path) -> None:
    """simulate-responses --phase pilot with ``means``, then analyze --phase pilot into the default folder."""
    results = study["dir"] / "pilot.csv"
    sim = invoke(
        "simulate-responses", "--study", study["study"], "--assignments", study["assignments"],
        "--phase", "pilot", "--means", means, "--output", results,
    )  # fmt: skip
    assert sim.exit_code == 0, sim.output
    res = invoke(
        "analyze", results, "--study", study["study"], "--assignments", study["assignments"],
        "--phase", "pilot", "--out", study["analysis"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output


def test_the_decision_needs_the_highest_mean_and_every_bonferroni_test():
    desc = pd.DataFrame({"measure": ["learning"] * 3, "delay_s": [0.5, 1.0, 2.0], "mean": [3.0, 6.0, 4.0]})
    post = pd.DataFrame(
        {
            "measure": ["learning"] * 3,
            "delay_s_a": [0.5, 0.5, 1.0],
            "delay_s_b": [1.0, 2.0, 2.0],
            "p_bonf": [0.001, 0.2, 0.003],
            "mean_diff": [-3.0, -1.0, 2.0],
        }
    )
    assert choose_pilot_delay(desc, post, "learning").delay_s == 1.0
    weak = post.assign(p_bonf=[0.001, 0.2, 0.08])  # 1.0 vs 2.0 not significant
    d = choose_pilot_delay(desc, weak, "learning")
    assert d.delay_s is None and "p_bonf = 0.08" in d.figures() and "1 s M = 6.00" in d.figures()
    assert choose_pilot_delay(desc, post, "other").delay_s is None


def test_before_the_pilot_is_analysed_render_says_what_to_run_first(study):
    res = invoke("render", study["study"])
    assert res.exit_code == 2, res.output
    text = " ".join(res.output.split())
    assert "not analysed yet" in text and "--phase pilot" in text and "--only pilot" in text, text
    assert str(study["analysis"]) in text.replace(" ", "") or "analysis/pilot" in text
    cfg = load_study(study["study"])
    assert pilot_pending(cfg) is not None
    from rlfd_study.study.plan import plan_study

    assert {s.phase for s in plan_study(cfg, hash_inputs=False)} == {"pilot"}  # the pilot can go ahead


def test_a_pilot_with_1s_clearly_best_gives_1s(study):
    analysed_pilot(study, means_yaml(study["dir"] / "means.yaml", 3.0, 6.0, 4.2, 1.0))
    cfg = load_study(study["study"])
    assert pilot_pending(cfg) is None and main_delay_s(cfg) == 1.0
    chosen = pilot_delay(cfg)
    assert chosen.sha256 == hashlib.sha256((study["analysis"] / "posthoc.csv").read_bytes()).hexdigest()
    from rlfd_study.study.job import manifest_row
    from rlfd_study.study.plan import plan_study

    plan = plan_study(cfg, hash_inputs=False)
    main = [s for s in plan if s.phase == "main" and s.role == "robot"]
    assert main and {s.delay_s for s in main} == {1.0}
    info = SimpleNamespace(path=study["dir"] / main[0].file, sha256="x", bytes=1, frames=1, fps=30.0)
    info = SimpleNamespace(**vars(info), width=2, height=2, duration_s=0.1)
    row = manifest_row(cfg, main[0], info, study["dir"])
    assert (row["delay_s"], row["pilot_sha256"], row["preset"]) == (1.0, chosen.sha256, "natural")
    pilot_row = manifest_row(cfg, next(s for s in plan if s.phase == "pilot"), info, study["dir"])
    assert pilot_row["pilot_sha256"] == ""


def test_a_pilot_without_a_clear_winner_stops_with_the_figures(study):
    analysed_pilot(study, means_yaml(study["dir"] / "means.yaml", 5.0, 5.1, 4.9, 1.5))
    cfg = load_study(study["study"])
    with pytest.raises(InputError) as err:
        main_delay_s(cfg)
    text = str(err.value)
    assert "M = " in text and "p_bonf = " in text and "set main.delay" in text, text
    assert "study.yaml" in text
    res = invoke("counterbalance", study["study"])
    assert res.exit_code == 2 and "p_bonf" in res.output, res.output
