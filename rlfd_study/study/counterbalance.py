"""Counterbalanced within-subject designs and their checks (pure: no I/O).

Each phase shows every participant every *condition* once (pilot: the delays; main: the
modes), one per session, each with a skill. A design is a *block* of session sequences,
each block balanced on its own; the participant count must be made of whole blocks (of
one size, or for 4 modes x 4 skills of two sizes, 8 and 12), and a seeded shuffle decides
which participant gets which sequence.

Condition orders
    pilot (``orders="all"``): every permutation of the K delays (3 delays: 3! = 6 orders),
    so each order is used equally often (30 participants: 5 per order).
    main (``orders="williams"``): a Williams square (K rows for even K, 2K for odd K):
    each condition appears once per position and follows every other condition equally
    often (first-order carry-over balanced).
Skills
    one skill: every session shows it. K skills: each participant sees every skill once;
    the block repeats the condition rows r times with skill permutations found by a
    deterministic search so that each skill appears equally often per position and each
    (condition, skill) pair equally often; r is the smallest repeat that works. For 4 modes
    x 4 skills r = 1 is impossible (no 4x4 Williams square has an orthogonal mate; no
    row-complete 4x4 Latin square does), so the block is 8 and 48 = 6 blocks.
Counts between the blocks
    4 modes x 4 skills also have a second block of 12 sequences (``_BLOCK_12``, found
    once by integer programming, verified by the tests), so any 8a + 12b participants
    balance: every multiple of 4 from 8 on (20 = 8 + 12, 28 = 8 + 8 + 12). 4 itself cannot.
    A count that is a multiple of the 8-block uses 8-blocks only (as before).
Randomisation
    conditions and skills are relabelled by a seeded permutation (which square is used),
    then the block rows are dealt to participants in a seeded random order that also draws
    on the study's blinding secret, and each participant's id is an HMAC token of it
    (:mod:`rlfd_study.study.blinding`): the YAML alone does not say which HIT shows which
    sequence.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field, replace
from math import factorial, gcd
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from rlfd_study.choices import PHASES
from rlfd_study.errors import InputError, Problem
from rlfd_study.study.assignments import COLUMNS as ASSIGNMENT_COLUMNS
from rlfd_study.study.assignments import Condition
from rlfd_study.study.blinding import deal_entropy, participant_token

if TYPE_CHECKING:
    from rlfd_study.study.config import StudyConfig

#: search budget (nodes) for the skill arrangement before falling back to a Latin crossing
_SEARCH_BUDGET = 200_000

#: 4 modes x 4 skills: a balanced block of 12 (mode order, skill order) sequences, so that
#: counts that are multiples of 4 but not of 8 (12, 20, 28, ...) balance too. Found once
#: with scipy.optimize.milp (HiGHS): 0/1 use of each of the 4! x 4! sequences, equality
#: constraints "each mode and each skill 3 times per position, each (mode, skill) pair 3
#: times, each ordered pair of different modes 3 times as (previous, next)". Embedded as
#: data (the solve takes about a second and its answer could change with the solver);
#: tests/test_counterbalance.py verifies every property of it.
_BLOCK_12: tuple[tuple[tuple[int, ...], tuple[int, ...]], ...] = (
    ((0, 2, 1, 3), (3, 0, 2, 1)),
    ((0, 2, 3, 1), (1, 2, 3, 0)),
    ((0, 3, 1, 2), (0, 1, 2, 3)),
    ((1, 0, 2, 3), (1, 2, 0, 3)),
    ((1, 0, 3, 2), (2, 0, 3, 1)),
    ((1, 3, 2, 0), (3, 1, 0, 2)),
    ((2, 1, 0, 3), (2, 1, 3, 0)),
    ((2, 1, 3, 0), (3, 0, 2, 1)),
    ((2, 3, 0, 1), (1, 2, 0, 3)),
    ((3, 0, 1, 2), (0, 3, 1, 2)),
    ((3, 1, 2, 0), (0, 3, 1, 2)),
    ((3, 2, 0, 1), (2, 3, 1, 0)),
)


def williams_square(k: int) -> list[tuple[int, ...]]:
    """Rows of a Williams design for ``k`` conditions: balanced for position and for
    first-order carry-over (``k`` rows for even ``k``, ``2k`` for odd ``k``)."""
    if k < 1:
        raise ValueError("need at least one condition")
    first, lo, hi = [0], 1, k - 1
    while len(first) < k:
        first.append(lo)
        lo += 1
        if len(first) < k:
            first.append(hi)
            hi -= 1
    rows = [tuple((c + i) % k for c in first) for i in range(k)]
    if k % 2 and k > 1:
        rows += [tuple(reversed(r)) for r in rows]
    return rows


def all_orders(k: int) -> list[tuple[int, ...]]:
    """Every permutation of ``k`` conditions (k! rows)."""
    return list(itertools.permutations(range(k)))


def _search_skills(rows: list[tuple[int, ...]], k: int, budget: int) -> list[tuple[int, ...]] | None:
    """Skill permutations, one per row, with each skill ``q`` times per position and each
    (condition, skill) pair ``q`` times (``q = len(rows) / k``); None if there is none
    (or the search budget runs out)."""
    n = len(rows)
    if n % k:
        return None
    q = n // k
    perms = list(itertools.permutations(range(k)))
    col = np.zeros((k, k), int)  # position x skill
    pair = np.zeros((k, k), int)  # condition x skill
    chosen: list[tuple[int, ...]] = []
    nodes = 0

    def rec(i: int) -> bool:
        nonlocal nodes
        if i == n:
            return True
        r = rows[i]
        for s in perms:
            nodes += 1
            if nodes > budget:
                return False
            if any(col[p, s[p]] >= q or pair[r[p], s[p]] >= q for p in range(k)):
                continue
            for p in range(k):
                col[p, s[p]] += 1
                pair[r[p], s[p]] += 1
            chosen.append(s)
            if rec(i + 1):
                return True
            chosen.pop()
            for p in range(k):
                col[p, s[p]] -= 1
                pair[r[p], s[p]] -= 1
        return False

    return chosen if rec(0) else None


def block_sequences(
    k: int, n_skills: int, orders: str
) -> tuple[list[tuple[int, ...]], list[tuple[int, ...]], str]:
    """The design block: condition rows, skill rows (indices) and a sentence saying how."""
    base = williams_square(k) if orders == "williams" else all_orders(k)
    what = (
        f"a Williams square of {len(base)} rows for {k} conditions"
        if orders == "williams"
        else f"all {len(base)} orders of {k} conditions"
    )
    if n_skills == 1:
        return base, [tuple([0] * k)] * len(base), what
    if n_skills != k:
        raise ValueError("n_skills must be 1 or k")
    for reps in range(1, k + 1):
        rows = base * reps
        skills = _search_skills(rows, k, _SEARCH_BUDGET)
        if skills is not None:
            return (
                rows,
                skills,
                f"{what}, repeated {reps}x with skill orders balancing skill x position and condition x skill",
            )
    # Latin crossing: always balanced (each condition row with every cyclic skill shift)
    rows = [r for r in base for _ in range(k)]
    skills = [tuple((p + j) % k for p in range(k)) for _ in base for j in range(k)]
    return rows, skills, f"{what} crossed with a {k}x{k} Latin square of skills"


@dataclass(frozen=True)
class Design:
    """A phase's design: its conditions, skills and the block(s) of session sequences.

    ``rows``/``skill_rows`` are the main block; ``alt_rows``/``alt_skill_rows`` an optional
    second balanced block of another size (4 modes x 4 skills: 12), so that any count of
    whole blocks of either size balances (``blocks_for``)."""

    phase: str
    factor: str  # "mode" or "delay_s"
    conditions: tuple  # modes (str) or delays (float), config order
    skills: tuple[str, ...]
    rows: tuple[tuple[int, ...], ...]  # condition index per session
    skill_rows: tuple[tuple[int, ...], ...]
    how: str = ""
    alt_rows: tuple[tuple[int, ...], ...] = ()
    alt_skill_rows: tuple[tuple[int, ...], ...] = ()
    alt_how: str = ""

    @property
    def block(self) -> int:
        return len(self.rows)

    @property
    def alt_block(self) -> int:
        return len(self.alt_rows)

    @property
    def sessions(self) -> int:
        return len(self.conditions)

    def blocks_for(self, n: int) -> tuple[int, int] | None:
        """``n`` participants as (main blocks, alt blocks), or None if ``n`` cannot be
        balanced. Main blocks alone where they divide ``n`` (so 48 is 6 x 8, as it always
        was), else alt blocks alone, else the fewest alt blocks (20 = 8 + 12)."""
        if n < 1:
            return None
        if n % self.block == 0:
            return n // self.block, 0
        if not self.alt_block:
            return None
        if n % self.alt_block == 0:
            return 0, n // self.alt_block
        for b in range(1, n // self.alt_block + 1):
            if (n - b * self.alt_block) % self.block == 0:
                return (n - b * self.alt_block) // self.block, b
        return None

    def balanced(self, n: int) -> bool:
        return self.blocks_for(n) is not None

    def valid_counts(self, upto: int) -> list[int]:
        """Every balanced participant count up to ``upto`` (at least the first one)."""
        top = max(upto, self.block if not self.alt_block else min(self.block, self.alt_block))
        return [c for c in range(1, top + 1) if self.balanced(c)]

    def sequences(self, n: int) -> list[tuple[tuple[int, ...], tuple[int, ...]]]:
        """(condition row, skill row) of ``n`` participants in block order (``n`` balanced)."""
        parts = self.blocks_for(n)
        if parts is None:
            raise ValueError(f"{n} participants cannot be balanced")
        a, b = parts
        return list(zip(self.rows, self.skill_rows)) * a + list(zip(self.alt_rows, self.alt_skill_rows)) * b

    def for_count(self, n: int) -> Design:
        """This design as used for ``n`` (balanced) participants, as one block that ``n``
        is a whole multiple of, so ``n // block`` and ``how`` describe it truthfully
        (20 participants: one block of 20 = 8 + 12). Assigns exactly as this design."""
        blocks = self.blocks_for(n)
        if blocks is None:
            raise ValueError(f"{n} participants cannot be balanced")
        a, b = blocks
        if b == 0:
            return self
        bare: dict[str, Any] = dict(alt_rows=(), alt_skill_rows=(), alt_how="")
        if a == 0:
            return replace(self, rows=self.alt_rows, skill_rows=self.alt_skill_rows, how=self.alt_how, **bare)
        seqs = self.sequences(n)
        how = (
            f"{a} block{'s' * (a > 1)} of {self.block} sequences ({self.how}) and {b} block{'s' * (b > 1)} "
            f"of {self.alt_block} sequences ({self.alt_how})"
        )
        return replace(
            self, rows=tuple(r for r, _ in seqs), skill_rows=tuple(s for _, s in seqs), how=how, **bare
        )

    def count_rule(self) -> tuple[str, int]:
        """Which counts balance, in words, and the step from which every multiple of the
        step balances (``"a multiple of 4 and at least 8", 8``)."""
        if not self.alt_block:
            return f"a multiple of {self.block}", self.block
        step = gcd(self.block, self.alt_block)
        span = self.block * self.alt_block  # past the Frobenius number every multiple of step balances
        start = next(
            c
            for c in range(step, 2 * span + 1, step)
            if all(self.balanced(c + i * step) for i in range(span // step + 1))
        )
        return (f"a multiple of {step}" + (f" and at least {start}" if start > step else ""), start)

    def refusal(self, n: int) -> str:
        """Why ``n`` participants cannot be balanced, the valid counts and the nearest ones."""
        rule, start = self.count_rule()
        upto = max(n, 3 * max(self.block, self.alt_block)) + max(self.block, self.alt_block)
        valid = self.valid_counts(upto)
        near = [
            c
            for c in (
                max((c for c in valid if c < n), default=0),
                min((c for c in valid if c > n), default=0),
            )
            if c > 0
        ]
        if self.alt_block:
            why = (
                f"the design combines blocks of {self.block} sequences ({self.how}) and of "
                f"{self.alt_block} sequences ({self.alt_how})"
            )
            step = gcd(self.block, self.alt_block)
            if n % step == 0 and n < start:
                why += (
                    f"; no {n} sequences balance {self.sessions} "
                    f"{'modes' if self.factor == 'mode' else 'delays'} x {len(self.skills)} skills"
                )
        else:
            why = f"the design repeats a block of {self.block} sequences ({self.how})"
        return (
            f"{n} participants cannot be balanced: {why}; use {rule} "
            f"({', '.join(map(str, valid[:8]))}, ...), e.g. {' or '.join(map(str, near))}; "
            f"or pass --allow-imbalance"
        )


def make_design(phase: str, factor: str, conditions: list, skills: list[str], orders: str) -> Design:
    """The minimal balanced block for ``conditions`` x ``skills`` (see the module doc), and
    for 4 modes x 4 skills the second block of 12."""
    k = len(conditions)
    if k < 1:
        raise InputError("the design needs at least one condition", field=f"{phase}")
    if len(skills) not in (1, k):
        raise InputError(
            f"{len(skills)} skills cannot be shown with {k} {'modes' if factor == 'mode' else 'delays'}: "
            f"each participant sees every {'mode' if factor == 'mode' else 'delay'} once and every skill once, "
            f"so list either 1 skill or {k} skills",
            field=f"{phase}.skills",
        )
    rows, skill_rows, how = block_sequences(k, len(skills), orders)
    alt: dict = {}
    if orders == "williams" and k == 4 and len(skills) == 4:
        alt = dict(
            alt_rows=tuple(r for r, _ in _BLOCK_12),
            alt_skill_rows=tuple(s for _, s in _BLOCK_12),
            alt_how="12 sequences balancing position, mode x skill and carry-over, "
            "found by integer programming",
        )
    return Design(phase, factor, tuple(conditions), tuple(skills), tuple(rows), tuple(skill_rows), how, **alt)


def design_for_phase(cfg: StudyConfig, phase: str) -> Design:
    """The design of a study phase for its participant count (``Design.for_count``);
    refuses (InputError) a count that cannot be balanced, naming the valid counts."""
    design = _design(cfg, phase)
    n = getattr(cfg, phase).participants
    if not design.balanced(n):
        raise InputError(problems=[imbalance_problem(cfg, design, n)])
    return design.for_count(n)


def _design(cfg: StudyConfig, phase: str) -> Design:
    sec = getattr(cfg, phase)
    try:
        if phase == "pilot":
            return make_design(phase, "delay_s", list(sec.delays), list(sec.skills), "all")
        return make_design(phase, "mode", list(sec.modes), list(sec.skills), "williams")
    except InputError as exc:
        p = exc.problems[0]
        loc = tuple(p.field.split(".")) if p.field else (phase,)
        raise InputError(problems=[cfg.problem(p.message, *loc)]) from None


def imbalance_problem(cfg: StudyConfig, design: Design, n: int) -> Problem:
    return cfg.problem(design.refusal(n), design.phase, "participants")


@dataclass
class Assignment:
    participant_id: str
    phase: str
    session: int
    skill: str
    mode: str
    delay_s: float
    stimulus_id: str = ""

    @property
    def condition(self) -> Condition:
        return Condition.of(self.phase, self.skill, self.mode, self.delay_s)


def assign(
    design: Design,
    n: int,
    seed: int,
    *,
    mode: str | None = None,
    delay_s: float | None = None,
    allow_imbalance: bool = False,
    secret: str | None = None,
) -> list[list[Assignment]]:
    """Session sequences for ``n`` participants: seeded relabelling of conditions and
    skills, whole blocks (plus, with ``allow_imbalance``, the largest balanced count below
    ``n`` and part of a main block), seeded dealing.

    ``secret`` (the study's blinding secret): the dealing also draws on it and participant
    ids are its HMAC tokens, so which participant carries which sequence cannot be
    recomputed from the public YAML (permuting whole participants keeps every block, so
    the balance is the same); None: the public dealing and ``<phase>_001`` ids."""
    if n < 1:
        raise InputError("need at least one participant", field=f"{design.phase}.participants")
    balanced = design.balanced(n)
    if not balanced and not allow_imbalance:
        raise InputError(design.refusal(n), field=f"{design.phase}.participants")
    rng = np.random.default_rng([seed, 0 if design.phase == "pilot" else 1])
    k = design.sessions
    cond_label = rng.permutation(k)
    skill_label = rng.permutation(len(design.skills))
    if balanced:
        seqs = design.sequences(n)
    else:
        below = max((c for c in range(1, n) if design.balanced(c)), default=0)
        seqs = design.sequences(below) if below else []
        block = list(zip(design.rows, design.skill_rows))
        rest = n - below
        seqs += block * (rest // design.block)
        if rest % design.block:
            extra = rng.permutation(design.block)[: rest % design.block]
            seqs += [block[i] for i in sorted(extra)]
    order = rng.permutation(n)
    if secret is not None:
        phase_no = 0 if design.phase == "pilot" else 1
        order = order[
            np.random.default_rng([seed, phase_no, deal_entropy(secret, design.phase)]).permutation(n)
        ]
    width = max(3, len(str(n)))
    out: list[list[Assignment]] = []
    for pi in range(n):
        crow, srow = seqs[order[pi]]
        pid = (
            f"{design.phase}_{pi + 1:0{width}d}"
            if secret is None
            else participant_token(secret, design.phase, pi + 1)
        )
        sessions = []
        for s in range(k):
            cond = design.conditions[cond_label[crow[s]]]
            skill = design.skills[skill_label[srow[s]]]
            sessions.append(
                Assignment(
                    pid,
                    design.phase,
                    s + 1,
                    skill,
                    cast(str, cond if design.factor == "mode" else mode),  # the caller fixes the other factor
                    float(cast(float, delay_s if design.factor == "mode" else cond)),
                )
            )
        out.append(sessions)
    return out


# -- checks ----------------------------------------------------------------------------


@dataclass
class BalanceReport:
    """Balance tables of one phase and the properties that failed (empty = balanced)."""

    phase: str
    factor: str
    participants: int
    tables: dict = field(default_factory=dict)  # name -> pandas DataFrame
    failures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.failures


def _uniform(table, name: str, failures: list[str], off_diagonal: bool = False) -> None:
    values = table.to_numpy()
    if off_diagonal:
        mask = (
            ~np.eye(values.shape[0], dtype=bool)
            if values.shape[0] == values.shape[1]
            else np.ones_like(values, bool)
        )
        values = values[mask]
    if values.size and values.min() != values.max():
        failures.append(f"{name} is unbalanced: counts range from {values.min()} to {values.max()}")


def check_assignments(df) -> list[BalanceReport]:
    """Verify an assignments table (``ASSIGNMENT_COLUMNS``) phase by phase against the
    design properties; returns each phase's balance tables and failures."""
    missing = [c for c in ASSIGNMENT_COLUMNS if c not in df.columns]
    if missing:
        raise InputError(
            f"assignments table lacks columns {', '.join(missing)}; expected {','.join(ASSIGNMENT_COLUMNS)}"
        )
    if df.empty:
        raise InputError("the assignments table has no rows: there is nothing to check")
    df = _numeric_columns(df)
    reports = []
    for phase, d in df.groupby("phase", sort=False):
        d = d.sort_values(["participant_id", "session"]).copy()
        d["delay_s"] = d["delay_s"].astype(float)
        factor = "mode" if d["mode"].nunique() > 1 or d["delay_s"].nunique() <= 1 else "delay_s"
        rep = BalanceReport(str(phase), factor, d["participant_id"].nunique())
        rep.failures += _sequence_failures(d, factor)
        rep.failures += _id_failures(d)
        _balance_tables(d, factor, rep)
        reports.append(rep)
    return reports


def _numeric_columns(df):
    """``session`` and ``delay_s`` as numbers; a cell that is not one is an InputError."""
    import pandas as pd

    df = df.copy()
    for col in ("session", "delay_s"):
        values = pd.to_numeric(df[col], errors="coerce")
        bad = values.isna() | ~np.isfinite(values)
        if bad.any():
            first = int(np.flatnonzero(bad.to_numpy())[0])
            raise InputError(
                f"expected a number in every row, got {df[col].iloc[first]!r} in data row {first + 1}",
                field=col,
            )
        df[col] = values
    return df


def _sequence_failures(d, factor: str) -> list[str]:
    """Each participant: sessions 1..K, every condition once, every skill once (where the
    phase has as many skills as conditions)."""
    conds = sorted(d[factor].unique())
    skills = sorted(d["skill"].unique())
    k = len(conds)
    fail = []
    for pid, g in d.groupby("participant_id"):
        if list(g["session"]) != list(range(1, len(g) + 1)):
            fail.append(f"participant {pid}: sessions are {list(g['session'])}, expected 1..{len(g)}")
        if sorted(g[factor]) != conds:
            fail.append(f"participant {pid} does not see every {factor} exactly once: {list(g[factor])}")
        if len(skills) == k and sorted(g["skill"]) != skills:
            fail.append(f"participant {pid} does not see every skill exactly once: {list(g['skill'])}")
    if len(skills) not in (1, k):
        fail.append(
            f"{len(skills)} skills with {k} {factor} conditions: each participant cannot see every skill once"
        )
    return fail


def _id_failures(d) -> list[str]:
    """One stimulus id per condition and one condition per stimulus id."""
    fail = []
    key = d[["skill", "mode", "delay_s"]].astype(str).agg("/".join, axis=1)
    for sid, keys in key.groupby(d["stimulus_id"]):
        if keys.nunique() > 1:
            fail.append(f"stimulus {sid} stands for several conditions: {sorted(keys.unique())}")
    for k_, ids in d["stimulus_id"].groupby(key):
        if ids.nunique() > 1:
            fail.append(f"condition {k_} has several stimulus ids: {sorted(ids.unique())}")
    return fail


def _balance_tables(d, factor: str, rep: BalanceReport) -> None:
    """The crosstabs of condition, skill and position, the carry-over and (pilot) the delay
    orders into ``rep.tables``, each uniformity failure into ``rep.failures``."""
    import pandas as pd

    conds = sorted(d[factor].unique())
    label = "mode" if factor == "mode" else "delay"
    t, fail = rep.tables, rep.failures
    t[f"{label} x position"] = pd.crosstab(d[factor], d["session"])
    t["skill x position"] = pd.crosstab(d["skill"], d["session"])
    t[f"{label} x skill"] = pd.crosstab(d[factor], d["skill"])
    prev = d.groupby("participant_id")[factor].shift(1)
    nxt = d[factor][prev.notna()]
    if len(nxt):
        t[f"{label} carry-over (previous -> next)"] = pd.crosstab(
            prev[prev.notna()].rename("previous"), nxt.rename("next")
        )
    _uniform(t[f"{label} x position"], f"{label} x position", fail)
    _uniform(t["skill x position"], "skill x position", fail)
    _uniform(t[f"{label} x skill"], f"{label} x skill", fail)
    co = [v for name, v in t.items() if "carry-over" in name]
    if co:
        full = co[0].reindex(index=conds, columns=conds, fill_value=0)
        _uniform(full, f"{label} carry-over", fail, off_diagonal=True)
    if factor == "delay_s" and len(conds) <= 6:
        orders = d.groupby("participant_id")[factor].apply(lambda s: " > ".join(f"{v:g} s" for v in s))
        counts = orders.value_counts().rename_axis("order").rename("participants").to_frame()
        t["delay orders"] = counts
        if len(counts) != factorial(len(conds)) or counts["participants"].nunique() > 1:
            fail.append(
                f"delay orders are not all used equally often: {len(counts)} of "
                f"{factorial(len(conds))} orders used, counts {sorted(set(counts['participants']))}"
            )


# -- the study's assignments (pure: ids come from the plan; the per-participant files: rlfd_study.platforms) ---


def study_assignments(
    cfg: StudyConfig,
    ids: dict,
    *,
    allow_imbalance: bool = False,
    phases: tuple[str, ...] = PHASES,
    secret: str | None = None,
) -> tuple[list[dict], list[Problem]]:
    """Rows of ``assignments.csv`` for every phase of the study, and the imbalance
    problems accepted with ``allow_imbalance`` (refused otherwise, all phases at once).
    ``secret``: the blinding secret that deals the sequences and makes the participant
    ids (see :func:`assign`; ``counterbalance`` always passes it).

    ``ids``: :class:`~rlfd_study.study.assignments.Condition` -> stimulus_id (from
    :func:`rlfd_study.study.plan.stimulus_index`).
    """
    rows: list[dict] = []
    refused: list[Problem] = []
    accepted: list[Problem] = []
    for phase in phases:
        sec = getattr(cfg, phase)
        if sec is None:
            continue
        try:
            design = _design(cfg, phase)
        except InputError as exc:
            refused.extend(exc.problems)
            continue
        if not design.balanced(sec.participants):
            (accepted if allow_imbalance else refused).append(
                imbalance_problem(cfg, design, sec.participants)
            )
            if not allow_imbalance:
                continue
        seqs = assign(
            design,
            sec.participants,
            cfg.seed,
            allow_imbalance=allow_imbalance,
            mode=getattr(sec, "mode", None),
            delay_s=getattr(sec, "delay", None),
            secret=secret,
        )
        if len({seq[0].participant_id for seq in seqs}) != len(seqs):  # 64-bit tokens: never in practice
            raise InputError(f"two {phase} participants got one token: make a new blinding secret")
        for seq in seqs:
            for a in seq:
                a.stimulus_id = ids[a.condition]
                rows.append({c: getattr(a, c) for c in ASSIGNMENT_COLUMNS})
    if refused:
        raise InputError(problems=refused)
    return rows, accepted
