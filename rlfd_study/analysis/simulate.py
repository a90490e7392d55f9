"""Synthetic results exports (MTurk: batch results) from means and SDs, with planted bad responses.

The whole pipeline (survey -> results -> QC -> ANOVA -> report) can be shown without
workers, and QC tested against known answers. Pure: DataFrames in, DataFrames out.

Rating model, per survey item and participant ``i`` at factor level ``j`` (the mode, or
the pilot's delay)::

    latent_ij = mu_j + sigma_j * (sqrt(rho) u_i + sqrt(1 - rho) e_ij),   u, e ~ N(0, 1)
    rating_ij = clip(round(latent_ij), 1, 7)

``u_i`` is the participant's random effect (half of it shared by all items, half
item-specific). ``mu_j, sigma_j`` are solved so that the *rounded and clipped* rating
has the requested mean and SD (a normal discretised on the 7 points), and ``rho`` so
that the expected error term of the one-way repeated-measures ANOVA reproduces the F
reported for the paper's ``participants`` (conditional expectations over ``u`` by
Gauss-Hermite quadrature); without an F it is the file's ``correlation`` or 0.5. The
per-level standard normals are standardised over the participants (as
``MASS::mvrnorm(empirical=TRUE)``), so at n = 48 the simulated M and SD stay within
rounding noise of the requested ones.

Planted bad responses (``bad_per_kind`` of each kind the study's ``qc`` section checks,
as extra assignments, so the honest responses still cover every participant exactly
once), recorded in the ``planted`` table with the same names QC reports:

* ``straight_lining``: one value (above the manipulation threshold) for every Likert item;
* ``short_reason``: one reason empty or shorter than the minimum;
* ``duplicate_worker``: a worker who already submitted an honest HIT submits another,
  later;
* ``rejected``: ``AssignmentStatus`` Rejected (the answers look honest);
* ``manipulation_check``: every cued session rates its check item 1 or 2;
* ``screening``: the answer to one screening question fails its criterion (e.g. "yes, I
  have taught a robot before").

Simulated data is marked as such, so that it is never mistaken for a real batch: every
``WorkerId``, ``AssignmentId`` and ``HITId`` starts with ``SIM`` and the
``RequesterAnnotation`` says ``simulated`` instead of carrying a batch id; ``analyze``
puts a banner on top of a report made from it.

Each is otherwise a clean response, so it breaks exactly one rule (with
``qc.manipulation_checks`` on, honest responses only pass if the check means are well
above the threshold, which the paper's are not). Kinds a phase cannot have are skipped:
straight-lining needs two Likert items per session, short reasons a text item,
manipulation checks a check item.
"""

from __future__ import annotations

import functools
import string
from collections.abc import Callable
from dataclasses import KW_ONLY, dataclass

import numpy as np
import pandas as pd
from scipy import optimize
from scipy import stats as _st

from rlfd_study.analysis.qc import min_chars
from rlfd_study.analysis.results import FACTORS
from rlfd_study.errors import InputError
from rlfd_study.platforms import get_platform
from rlfd_study.platforms.base import SimulatedPosting, Submission
from rlfd_study.study.config import CUE_LETTER, StudyConfig, SurveyItem

KINDS = ("straight_lining", "short_reason", "duplicate_worker", "rejected", "manipulation_check", "screening")
#: prefix of every simulated WorkerId, AssignmentId and HITId (``analyze`` recognises it)
SIM_PREFIX = "SIM"
SIM_ANNOTATION = "simulated by rlfd-study simulate-responses (not an MTurk batch)"
_EDGES = np.array([-np.inf, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, np.inf])
_POINTS = np.arange(1, 8, dtype=float)
_ALNUM = np.array(list(string.ascii_uppercase + string.digits))
_PHASE_SALT = {"main": 4101, "pilot": 4102}


# ------------------------------------------------------------------ the rating model


def discrete_moments(mu: float, sigma: float) -> tuple[float, float]:
    """Mean and SD of ``clip(round(N(mu, sigma)), 1, 7)``."""
    p = np.diff(_st.norm.cdf((_EDGES - mu) / sigma))
    mean = float(p @ _POINTS)
    return mean, float(np.sqrt(max(p @ _POINTS**2 - mean**2, 0.0)))


@functools.lru_cache(maxsize=1024)
def latent_parameters(mean: float, sd: float) -> tuple[float, float]:
    """``(mu, sigma)`` whose rounded, clipped normal has this mean and SD (best fit)."""
    if not (1 <= mean <= 7) or sd < 0:
        raise ValueError(f"a 7-point rating cannot have mean {mean} and SD {sd}")
    fit = optimize.least_squares(
        lambda th: np.subtract(discrete_moments(th[0], np.exp(th[1])), (mean, sd)),
        x0=[mean, np.log(max(sd, 0.05))],
        bounds=([-10, np.log(0.01)], [18, np.log(20)]),
    )
    return float(fit.x[0]), float(np.exp(fit.x[1]))


def _conditional_means(mu: np.ndarray, sigma: np.ndarray, rho: float, u: np.ndarray) -> np.ndarray:
    """E[rating | u] for each level (rows) and quadrature node (columns)."""
    loc = mu[:, None] + sigma[:, None] * np.sqrt(rho) * u[None, :]
    scale = sigma[:, None] * np.sqrt(1 - rho)
    cdf = _st.norm.cdf((_EDGES[None, None, :] - loc[..., None]) / scale[..., None])
    return np.diff(cdf, axis=-1) @ _POINTS


def expected_error_ms(mu: np.ndarray, sigma: np.ndarray, sds: np.ndarray, rho: float) -> float:
    """Expected ANOVA error mean square: mean variance minus mean covariance of levels."""
    nodes, weights = np.polynomial.hermite_e.hermegauss(64)
    weights = weights / weights.sum()
    cond = _conditional_means(mu, sigma, rho, nodes)
    means = cond @ weights
    cov = (cond * weights) @ cond.T - np.outer(means, means)
    k = len(mu)
    mean_cov = (cov.sum() - np.trace(cov)) / (k * (k - 1))
    return float(np.mean(sds**2) - mean_cov)


def calibrate_rho(means: np.ndarray, sds: np.ndarray, f: float, n: int) -> float:
    """The random-effect share that makes the expected F at ``n`` participants ``f``.

    With the target level means ``M_j``, ``MS_effect = n sum_j (M_j - M)^2 / (k - 1)``;
    ``rho`` solves ``expected_error_ms(rho) = MS_effect / f`` (clipped to [0, 0.97]).
    """
    k = len(means)
    ms_effect = n * float(((means - means.mean()) ** 2).sum()) / (k - 1)
    target = ms_effect / f
    params = [latent_parameters(m, s) for m, s in zip(means, sds)]
    mu = np.array([p[0] for p in params])
    sigma = np.array([p[1] for p in params])

    def gap(rho: float) -> float:
        return expected_error_ms(mu, sigma, sds, rho) - target

    lo, hi = 0.0, 0.97
    if gap(lo) <= 0:
        return lo
    if gap(hi) >= 0:
        return hi
    return float(optimize.brentq(gap, lo, hi, xtol=1e-4))


# ------------------------------------------------------------------ means files


@dataclass(frozen=True)
class ItemSpec:
    """Requested rating distribution of one item: per level ``(mean, sd)`` and rho."""

    levels: dict
    rho: float


def _level_key(phase: str, key) -> object:
    return float(key) if phase == "pilot" else str(key)


def item_specs(
    means: dict, phase: str, items: list[SurveyItem], levels: list, source: str = "means"
) -> tuple[dict[str, ItemSpec], dict]:
    """Validate a means mapping (see :mod:`rlfd_study.analysis.paper_means`) for a phase."""
    block = means.get(phase) if isinstance(means, dict) else None
    if not isinstance(block, dict) or not isinstance(block.get("items"), dict):
        raise InputError(
            f"expected '{phase}: items:' with a mean and SD per item and level", file=source, field=phase
        )
    n_paper = int(block.get("participants", 48))
    specs = {}
    for item in items:
        if item.kind != "likert":
            continue
        entry = block["items"].get(item.id)
        if not isinstance(entry, dict) or not isinstance(entry.get("levels"), dict):
            raise InputError(
                f"no means for survey item {item.id!r} (pass --means FILE with "
                f"'{phase}: items: {item.id}: levels: ...')",
                file=source,
                field=f"{phase}.items.{item.id}",
            )
        table = {}
        for key, value in entry["levels"].items():
            try:
                table[_level_key(phase, key)] = (float(value["mean"]), float(value["sd"]))
            except (TypeError, KeyError, ValueError):
                raise InputError(
                    "expected {mean: <1..7>, sd: <number>}",
                    file=source,
                    field=f"{phase}.items.{item.id}.levels.{key}",
                ) from None
        lacking = [lv for lv in levels if lv not in table]
        if lacking:
            raise InputError(
                f"no mean/SD for levels {lacking}", file=source, field=f"{phase}.items.{item.id}.levels"
            )
        for lv, (m, s) in table.items():
            if not (1 <= m <= 7) or not (0 <= s <= 3):
                raise InputError(
                    f"a 7-point rating needs a mean in 1..7 and an SD in 0..3, got {m}, {s}",
                    file=source,
                    field=f"{phase}.items.{item.id}.levels.{lv}",
                )
        if "correlation" in entry:
            rho = float(entry["correlation"])
            if not 0 <= rho < 1:
                raise InputError(
                    "expected a correlation in [0, 1)",
                    file=source,
                    field=f"{phase}.items.{item.id}.correlation",
                )
        elif "F" in entry:
            level_means = np.array([table[lv][0] for lv in levels])
            level_sds = np.array([table[lv][1] for lv in levels])
            rho = calibrate_rho(level_means, level_sds, float(entry["F"]), n_paper)
        else:
            rho = 0.5
        specs[item.id] = ItemSpec(levels={lv: table[lv] for lv in levels}, rho=rho)
    return specs, dict(block.get("demographics") or {})


# ------------------------------------------------------------------ texts

_REASONS = {
    "high_imitation": [
        "It copied the coach's {skill} movements closely, so it looks like it is picking up the skill.",
        "The robot followed each {skill} move a moment after the coach, like a student practising.",
        "Its arms repeated what the instructor did, so I think it understood the {skill} motion.",
    ],
    "high_attention": [
        "It kept its eyes on the coach's arms during the {skill} demonstration, so it was focused.",
        "The robot looked at whichever body part the coach was moving, which shows it was paying attention.",
    ],
    "mid": [
        "Hard to say: it reacted to the coach a little, but I could not tell if it understood the {skill} moves.",
        "It seemed somewhat involved, though I am not sure it can reproduce the {skill} movements yet.",
    ],
    "low": [
        "The robot just stood there and did not react to the {skill} demonstration at all.",
        "Nothing it did suggested it was learning; it never moved while the coach showed the {skill} skill.",
        "It looked frozen, so I doubt it will ever master {skill} from this coaching.",
    ],
}
_SHORT = ["", "ok", "good", "yes", "idk", "nice robot"]


def _reason(rng: np.random.Generator, rating: float, mode: str, skill: str) -> str:
    if rating >= 5:
        key = "high_imitation" if "I" in mode else "high_attention" if "A" in mode else "mid"
    elif rating >= 4:
        key = "mid"
    else:
        key = "low"
    pool = _REASONS[key]
    return pool[int(rng.integers(len(pool)))].format(skill=skill.replace("_", " "))


# ------------------------------------------------------------------ the batch file


def _ids(rng: np.random.Generator, count: int, length: int, prefix: str = "") -> list[str]:
    out: list[str] = []
    seen: set[str] = set()
    while len(out) < count:
        value = prefix + "".join(rng.choice(_ALNUM, size=length - len(prefix)))
        if value not in seen:
            seen.add(value)
            out.append(value)
    return out


def _batch_inputs(
    cfg: StudyConfig, design: pd.DataFrame, phase: str, secret: str | None = None
) -> pd.DataFrame:
    """The batch input rows the survey would upload, from the one batch builder
    (the platform's :meth:`~rlfd_study.platforms.base.Platform.participant_rows`); instructor
    clips from the plan when configured."""
    instructor = None
    if cfg.survey.instructor_first:
        from rlfd_study.study.plan import instructor_ids, plan_study

        try:
            instructor = instructor_ids(plan_study(cfg, hash_inputs=False, secret=secret))
        except InputError:  # no catalog to plan with: simulated URLs need no real clip
            instructor = {}
        for skill in pd.unique(design["skill"]):
            instructor.setdefault((phase, str(skill)), f"sim-instructor-{skill}")
    platform = get_platform(cfg.platform)
    header, rows = platform.participant_rows(
        design.to_dict("records"), cfg.output.stimuli_base_url, phase, instructor
    )
    return pd.DataFrame(rows, columns=header)


@dataclass(frozen=True)
class _Design:
    """One phase of the assignments as the simulation needs it."""

    phase: str
    design: pd.DataFrame
    factor: str
    sessions: int
    participants: list
    levels: list
    likert: list[SurveyItem]
    texts: list[SurveyItem]
    screening: list
    specs: dict[str, ItemSpec]
    demo: dict

    def session(self, pid, k: int) -> pd.Series:
        return self.sessions_of[pid].loc[k]

    @functools.cached_property
    def sessions_of(self) -> dict:
        return {pid: part.set_index("session") for pid, part in self.design.groupby("participant_id")}


@dataclass(frozen=True)
class _Identities:
    """Who submits: the planted rows' hosts, the ids of workers, HITs and assignments, work times."""

    hosts: np.ndarray
    workers: list[str]
    hits: list[str]
    assignments: list[str]
    hit_type: str
    duration: np.ndarray
    offsets: np.ndarray


_START = pd.Timestamp("2024-03-04 16:00", tz="UTC")


@dataclass(frozen=True)
class _Sim:
    """One simulation run: its generator, study, phase design, identities and answer maker."""

    rng: np.random.Generator
    cfg: StudyConfig
    d: _Design
    ids: _Identities
    answers: Callable[[int, object], dict[str, str]]


@dataclass(frozen=True)
class SimulationSpec:
    """What one simulated batch is made from: the study, its assignments, the phase and the
    means/SDs (``source``: their name in messages).

    ``batch``: the batch input CSV (``participant_id, video_url_*``) if there is one;
    otherwise it is rebuilt from the assignments and ``output.stimuli_base_url`` (instructor
    clip ids from the plan, salted with ``secret``, the output folder's blinding secret).
    ``kinds``: which bad responses to plant (default: those the study's ``qc`` checks,
    so that QC leaves exactly one honest response per participant), ``bad_per_kind`` of
    each. ``seed`` defaults to the study seed; the generator is
    ``default_rng(SeedSequence([seed, <phase salt>]))``.
    """

    cfg: StudyConfig
    assignments: pd.DataFrame
    phase: str = "main"
    _: KW_ONLY
    means: dict
    batch: pd.DataFrame | None = None
    seed: int | None = None
    bad_per_kind: int = 2
    kinds: list[str] | None = None
    source: str = "means"
    secret: str | None = None


def simulate_results(spec: SimulationSpec) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Results CSV rows (all cells strings, download column order) and the planted table
    (see :class:`SimulationSpec`). The steps draw from one generator in a fixed order, so a
    seed gives the same bytes."""
    cfg = spec.cfg
    d = _phase_design(cfg, spec.assignments, spec.phase, spec.means, spec.source)
    rng = np.random.default_rng(
        np.random.SeedSequence([cfg.seed if spec.seed is None else spec.seed, _PHASE_SALT[spec.phase]])
    )
    n = len(d.participants)
    ratings = _honest_ratings(rng, d, n + spec.bad_per_kind * len(KINDS))
    plan = _planting_plan(spec, d)
    ids = _identities(rng, n, len(plan))
    sim = _Sim(rng, cfg, d, ids, functools.partial(_answers, rng, d, ratings))
    records = _honest_records(sim)
    planted = _plant(sim, records, plan)
    inputs = spec.batch if spec.batch is not None else _batch_inputs(cfg, d.design, spec.phase, spec.secret)
    return _results_table(rng, cfg, d, records, ids, inputs), planted


def _planting_plan(spec: SimulationSpec, d: _Design) -> list[str]:
    """The kind of each planted bad response, ``bad_per_kind`` of each chosen kind the phase can have."""
    applicable = _applicable(spec.cfg, d)
    return [
        kind
        for kind in _chosen_kinds(spec.cfg, spec.kinds)
        if applicable[kind]
        for _ in range(spec.bad_per_kind)
    ]


def _honest_records(sim: _Sim) -> list[dict]:
    """One honest submission per participant (table rows ``0 .. n-1``), in participant order."""
    ids = sim.ids
    return [
        {
            "row": row,
            "pid": pid,
            "worker": ids.workers[row],
            "aid": ids.assignments[row],
            "accept": _START + pd.Timedelta(seconds=float(ids.offsets[row])),
            "work": ids.duration[row],
            "kind": None,
            "answers": sim.answers(row, pid),
        }
        for row, pid in enumerate(sim.d.participants)
    ]


def _plant(sim: _Sim, records: list[dict], plan: list[str]) -> pd.DataFrame:
    """Append the planted bad submissions (kinds of ``plan``, each hosted by a drawn
    participant) to ``records``; returns the planted table that QC is checked against."""
    n = len(sim.d.participants)
    planted = []
    for p, (kind, host) in enumerate(zip(plan, sim.ids.hosts)):
        record = _planted_record(sim, records, kind, n + p, sim.d.participants[int(host)])
        records.append(record)
        planted.append(
            {
                "AssignmentId": record["aid"],
                "WorkerId": record["worker"],
                "participant_id": record["pid"],
                "kind": kind,
                "detail": record.pop("detail"),
            }
        )
    return pd.DataFrame(planted, columns=["AssignmentId", "WorkerId", "participant_id", "kind", "detail"])


def _phase_design(
    cfg: StudyConfig, assignments: pd.DataFrame, phase: str, means: dict, source: str
) -> _Design:
    if phase not in FACTORS:
        raise InputError(f"expected pilot or main, got {phase!r}", field="--phase")
    design = assignments[assignments["phase"] == phase]
    if design.empty:
        raise InputError(f"no {phase} sessions in the assignments", field="--assignments")
    factor = FACTORS[phase]
    levels = sorted(pd.unique(design[factor]), key=lambda v: (str(type(v)), v))
    if phase == "main" and cfg.main is not None:
        levels = [m for m in cfg.main.modes if m in levels] + [m for m in levels if m not in cfg.main.modes]
    items = cfg.items(phase)
    specs, demo = item_specs(means, phase, items, levels, source)
    return _Design(
        phase,
        design,
        factor,
        int(design["session"].max()),
        list(pd.unique(design["participant_id"])),
        levels,
        [i for i in items if i.kind == "likert"],
        [i for i in items if i.kind == "text"],
        cfg.survey.screening_items(phase),
        specs,
        demo,
    )


def _honest_ratings(rng: np.random.Generator, d: _Design, total: int) -> dict[str, np.ndarray]:
    """Per Likert item a ``(total, levels)`` table: one latent draw per participant and level
    (the first ``len(participants)`` rows standardised), each session takes its level's value."""
    n = len(d.participants)
    general = rng.standard_normal(total)
    ratings: dict[str, np.ndarray] = {}
    for item in d.likert:
        spec = d.specs[item.id]
        u = np.sqrt(0.5) * general + np.sqrt(0.5) * rng.standard_normal(total)
        e = rng.standard_normal((total, len(d.levels)))
        z = np.sqrt(spec.rho) * u[:, None] + np.sqrt(1 - spec.rho) * e
        z[:n] = (z[:n] - z[:n].mean(axis=0)) / z[:n].std(axis=0, ddof=1)
        values = np.empty_like(z)
        for j, lv in enumerate(d.levels):
            mu, sigma = latent_parameters(*spec.levels[lv])
            values[:, j] = np.clip(np.floor(mu + sigma * z[:, j] + 0.5), 1, 7)
        ratings[item.id] = values
    return ratings


def _answers(
    rng: np.random.Generator, d: _Design, ratings: dict[str, np.ndarray], row: int, pid
) -> dict[str, str]:
    """The form fields of one honest submission (table row ``row``, participant ``pid``)."""
    out: dict[str, str] = {}
    level_index = {lv: j for j, lv in enumerate(d.levels)}
    for k in range(1, d.sessions + 1):
        session = d.session(pid, k)
        mode, skill = str(session["mode"]), str(session["skill"])
        for item in d.likert:
            out[f"s{k}_{item.id}"] = f"{ratings[item.id][row, level_index[session[d.factor]]]:.0f}"
        for item in d.texts:
            base = item.id[: -len("_reason")] if item.id.endswith("_reason") else item.id
            rated = out.get(f"s{k}_{base}")
            out[f"s{k}_{item.id}"] = _reason(rng, float(rated) if rated is not None else 4.0, mode, skill)
    age = int(np.clip(np.rint(rng.normal(d.demo.get("mean_age", 32.0), d.demo.get("sd_age", 8.0))), 18, 75))
    out["age"] = str(age)
    out["gender"] = "female" if rng.random() < float(d.demo.get("female", 0.4)) else "male"
    for item in d.screening:
        out[f"screen_{item.id}"] = item.eligible
    out["participant_id"] = str(pid)  # the form's hidden field is submitted too
    return out


def _applicable(cfg: StudyConfig, d: _Design) -> dict[str, bool]:
    """Which kinds of bad response this phase can have at all."""
    return {
        "straight_lining": len(d.likert) >= 2,
        "short_reason": bool(d.texts) and any(min_chars(t, cfg.qc, cfg.survey) > 0 for t in d.texts),
        "duplicate_worker": len(d.participants) >= 2,
        "rejected": True,
        "manipulation_check": any(i.check for i in d.likert),
        "screening": bool(d.screening),
    }


def _chosen_kinds(cfg: StudyConfig, kinds: list[str] | None) -> list[str]:
    """``kinds``, or the kinds the study's QC checks."""
    enabled = {
        "straight_lining": cfg.qc.straight_lining,
        "short_reason": True,
        "duplicate_worker": cfg.qc.duplicate_workers,
        "rejected": cfg.qc.rejected_assignments,
        "manipulation_check": cfg.qc.manipulation_checks,
        "screening": cfg.qc.screening,
    }
    chosen = [k for k in KINDS if enabled[k]] if kinds is None else list(kinds)
    unknown = [k for k in chosen if k not in KINDS]
    if unknown:
        raise InputError(f"unknown kinds of bad response {unknown}; expected some of {list(KINDS)}")
    return chosen


def _identities(rng: np.random.Generator, n: int, planted: int) -> _Identities:
    hosts = rng.choice(n, size=planted, replace=planted > n)
    workers = _ids(rng, n + planted, 14, SIM_PREFIX)
    hits = _ids(rng, n, 30, SIM_PREFIX)
    assignments = _ids(rng, n + planted, 30, SIM_PREFIX)
    hit_type = _ids(rng, 1, 30, SIM_PREFIX)[0]
    duration = np.clip(rng.normal(900, 240, n + planted), 240, 3000).round()
    offsets = np.sort(rng.uniform(0, 6 * 3600, n))
    return _Identities(hosts, workers, hits, assignments, hit_type, duration, offsets)


def _planted_record(sim: _Sim, records: list[dict], kind: str, row: int, pid) -> dict:
    """One planted bad submission of participant ``pid``: an honest one that breaks the rule ``kind``."""
    ids = sim.ids
    record = {
        "row": row,
        "pid": pid,
        "worker": ids.workers[row],
        "aid": ids.assignments[row],
        "accept": _START + pd.Timedelta(seconds=float(sim.rng.uniform(6 * 3600, 9 * 3600))),
        "work": ids.duration[row],
        "kind": kind,
        "answers": sim.answers(row, pid),
    }
    record["detail"] = _PLANT[kind](sim, record, records)
    return record


def _plant_straight_lining(sim: _Sim, record: dict, records: list[dict]) -> str:
    rng, cfg, d = sim.rng, sim.cfg, sim.d
    a = record["answers"]
    value = int(rng.integers(min(int(np.floor(cfg.qc.manipulation_threshold)) + 1, 7), 8))
    likert_keys = {f"s{k}_{i.id}" for k in range(1, d.sessions + 1) for i in d.likert}
    for key in a:
        if key in likert_keys:
            a[key] = str(value)
    return f"every Likert answer {value}"


def _plant_short_reason(sim: _Sim, record: dict, records: list[dict]) -> str:
    rng, cfg, d = sim.rng, sim.cfg, sim.d
    a = record["answers"]
    k = int(rng.integers(1, d.sessions + 1))
    item = d.texts[int(rng.integers(len(d.texts)))]
    short = [s for s in _SHORT if len(s) < min_chars(item, cfg.qc, cfg.survey)]
    a[f"s{k}_{item.id}"] = short[int(rng.integers(len(short)))]
    return f"s{k}_{item.id} = {a[f's{k}_{item.id}']!r}"


def _plant_duplicate_worker(sim: _Sim, record: dict, records: list[dict]) -> str:
    rng, d = sim.rng, sim.d
    others = [i for i in range(len(d.participants)) if d.participants[i] != record["pid"]]
    first = others[int(rng.integers(len(others)))]
    record["worker"] = sim.ids.workers[first]
    record["accept"] = records[first]["accept"] + pd.Timedelta(hours=float(rng.uniform(2, 6)))
    return f"second HIT of worker {record['worker']}"


def _plant_manipulation_check(sim: _Sim, record: dict, records: list[dict]) -> str:
    rng, d = sim.rng, sim.d
    changed = []
    for k in range(1, d.sessions + 1):
        for item in d.likert:
            if item.check and CUE_LETTER[item.check] in str(d.session(record["pid"], k)["mode"]):
                record["answers"][f"s{k}_{item.id}"] = str(int(rng.integers(1, 3)))
                changed.append(f"s{k}_{item.id}")
    return "low " + ", ".join(changed)


def _plant_rejected(sim: _Sim, record: dict, records: list[dict]) -> str:
    return "rejected by the requester"


def _plant_screening(sim: _Sim, record: dict, records: list[dict]) -> str:
    rng, d = sim.rng, sim.d
    a = record["answers"]
    item = d.screening[int(rng.integers(len(d.screening)))]
    a[f"screen_{item.id}"] = "yes" if item.eligible == "no" else "no"
    return f"screen_{item.id} = {a[f'screen_{item.id}']}"


#: how each kind of bad response is planted into an honest one (returns the planted table's detail)
_PLANT = {
    "straight_lining": _plant_straight_lining,
    "short_reason": _plant_short_reason,
    "duplicate_worker": _plant_duplicate_worker,
    "manipulation_check": _plant_manipulation_check,
    "rejected": _plant_rejected,
    "screening": _plant_screening,
}


def _results_table(
    rng: np.random.Generator,
    cfg: StudyConfig,
    d: _Design,
    records: list[dict],
    ids: _Identities,
    inputs: pd.DataFrame,
) -> pd.DataFrame:
    """The platform's export of the records (by participant, then accept time), each with
    its batch row (from the batch file, or rebuilt)."""
    inputs = inputs.astype("str").set_index("participant_id", drop=False)
    lacking = [p for p in d.participants if p not in inputs.index]
    if lacking:
        raise InputError(
            f"participants {lacking[:5]} of the assignments are not in the batch file", field="participant_id"
        )
    task_of = dict(zip(d.participants, ids.hits))
    submissions = [
        Submission(
            participant_id=r["pid"],
            worker=r["worker"],
            submission=r["aid"],
            task=task_of[r["pid"]],
            accept=r["accept"],
            work_seconds=r["work"],
            rejected=r["kind"] == "rejected",
            answers=r["answers"],
        )
        for r in sorted(records, key=lambda r: (d.participants.index(r["pid"]), r["accept"]))
    ]
    posting = SimulatedPosting(_START - pd.Timedelta(minutes=30), ids.hit_type, SIM_ANNOTATION)
    return get_platform(cfg.platform).results_export(cfg, submissions, inputs, rng, posting)
