"""Counterbalancing: the paper's 30 (pilot) and 48 (main), refusals, and checks that fail
on designs built to break exactly one property."""

from __future__ import annotations

import itertools
import re
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rlfd_study.errors import InputError
from rlfd_study.study.counterbalance import (
    ASSIGNMENT_COLUMNS,
    all_orders,
    assign,
    check_assignments,
    make_design,
    williams_square,
)

MODES = ["N", "A", "I", "AI"]
SKILLS = ["boxing", "rowing", "swimming", "frisbee"]


def _frame(seqs) -> pd.DataFrame:
    rows = []
    for seq in seqs:
        for a in seq:
            rows.append({**a.__dict__, "stimulus_id": f"{a.phase}-{a.skill}-{a.mode}-{a.delay_s:g}"})
    return pd.DataFrame(rows, columns=ASSIGNMENT_COLUMNS)


def _main(n=48, seed=0, **kw):
    d = make_design("main", "mode", MODES, SKILLS, "williams")
    return d, assign(d, n, seed, delay_s=1.0, **kw)


def _pilot(n=30, seed=0, **kw):
    d = make_design("pilot", "delay_s", [0.5, 1.0, 2.0], ["boxing"], "all")
    return d, assign(d, n, seed, mode="I", **kw)


def _balanced(seqs):
    """The sessions as assignments.csv rows and their one balance report, which must hold."""
    df = _frame(seqs)
    (rep,) = check_assignments(df)
    assert rep.ok, rep.failures
    return df, rep


@pytest.mark.parametrize("k", range(2, 8))
def test_williams_square_balances_position_and_carry_over(k):
    rows = williams_square(k)
    assert len(rows) == (k if k % 2 == 0 else 2 * k)
    for pos in range(k):
        assert Counter(r[pos] for r in rows) == {c: len(rows) // k for c in range(k)}
    follows = Counter((r[i], r[i + 1]) for r in rows for i in range(k - 1))
    assert set(follows) == {(a, b) for a in range(k) for b in range(k) if a != b}
    assert len(set(follows.values())) == 1


def test_pilot_30_uses_every_delay_order_5_times():
    d, seqs = _pilot(30)
    assert d.block == 6
    df, rep = _balanced(seqs)
    assert rep.factor == "delay_s"
    orders = Counter(tuple(a.delay_s for a in s) for s in seqs)
    assert sorted(orders) == sorted(itertools.permutations([0.5, 1.0, 2.0])) and set(orders.values()) == {5}
    assert (rep.tables["delay x position"].to_numpy() == 10).all()
    assert set(df["mode"]) == {"I"} and set(df["skill"]) == {"boxing"}


def test_main_48_balances_every_property():
    d, seqs = _main(48)
    assert d.block == 8
    df, rep = _balanced(seqs)
    t = rep.tables
    assert (t["mode x position"].to_numpy() == 12).all()
    assert (t["skill x position"].to_numpy() == 12).all()
    assert (t["mode x skill"].to_numpy() == 12).all()
    co = t["mode carry-over (previous -> next)"].reindex(index=MODES, columns=MODES).to_numpy()
    assert (co[~np.eye(4, dtype=bool)] == 12).all() and (np.diag(co) == 0).all()
    for s in seqs:  # each participant: every mode once, every skill once
        assert sorted(a.mode for a in s) == sorted(MODES) and sorted(a.skill for a in s) == sorted(SKILLS)
    # every sequence of the block is used equally often (48 = 6 x 8)
    assert set(Counter(tuple((a.mode, a.skill) for a in s) for s in seqs).values()) == {6}


def test_block_of_8_is_minimal_no_4x4_williams_square_has_an_orthogonal_mate():
    """With 4 participants every property forces the modes to form a row-complete Latin
    square and the skills an orthogonal mate of it; brute force shows there is none."""
    perms = list(itertools.permutations(range(4)))
    squares = []
    for rows in itertools.combinations(perms, 4):
        if all(len({r[c] for r in rows}) == 4 for c in range(4)):
            follows = Counter((r[i], r[i + 1]) for r in rows for i in range(3))
            if len(follows) == 12:
                squares.append(rows)
    assert squares  # Williams squares exist ...
    latin = [
        rows
        for rows in itertools.permutations(perms, 4)
        if all(len({r[c] for r in rows}) == 4 for c in range(4))
    ]
    for sq in squares:  # ... but none has an orthogonal mate
        assert not any(
            len({(a[c], b[c]) for a, b in zip(sq, mate) for c in range(4)}) == 16 for mate in latin
        )


def test_counts_that_cannot_be_balanced_are_refused():
    d = make_design("main", "mode", MODES, SKILLS, "williams")
    for n in (4, 30, 47):
        with pytest.raises(InputError, match="multiple of 4 and at least 8"):
            assign(d, n, 0)
    seqs = assign(d, 30, 0, delay_s=1.0, allow_imbalance=True)
    (rep,) = check_assignments(_frame(seqs))
    assert len(seqs) == 30 and not rep.ok  # accepted, and the check says what is off
    p = make_design("pilot", "delay_s", [0.5, 1.0, 2.0], ["boxing"], "all")
    with pytest.raises(InputError):
        assign(p, 31, 0)
    with pytest.raises(InputError, match="1 skill or 4 skills"):
        make_design("main", "mode", MODES, SKILLS[:2], "williams")


@pytest.mark.parametrize(
    "n, near",
    [(4, "e.g. 8;"), (10, "e.g. 8 or 12;"), (30, "e.g. 28 or 32;"), (47, "e.g. 44 or 48;"), (7, "e.g. 8;")],
)
def test_refusal_names_the_true_valid_counts(n, near):
    d = make_design("main", "mode", MODES, SKILLS, "williams")
    with pytest.raises(InputError) as info:
        assign(d, n, 0, delay_s=1.0)
    msg = str(info.value)
    assert f"{n} participants cannot be balanced" in msg
    assert "use a multiple of 4 and at least 8 (8, 12, 16, 20, 24, 28, 32, 36, ...)" in msg
    assert near in msg
    assert "multiple of 8" not in msg
    assert ("no 4 sequences balance 4 modes x 4 skills" in msg) == (n == 4)


def test_valid_counts_are_every_multiple_of_4_from_8():
    d = make_design("main", "mode", MODES, SKILLS, "williams")
    assert d.block == 8 and d.alt_block == 12
    assert d.valid_counts(100) == list(range(8, 101, 4))
    assert d.count_rule() == ("a multiple of 4 and at least 8", 8)
    assert d.blocks_for(48) == (6, 0) and d.blocks_for(12) == (0, 1)
    assert d.blocks_for(20) == (1, 1) and d.blocks_for(28) == (2, 1) and d.blocks_for(36) == (0, 3)
    assert d.blocks_for(4) is None and d.blocks_for(30) is None
    # other sizes keep their single block
    one = make_design("main", "mode", MODES, ["wave"], "williams")
    assert one.alt_block == 0 and one.valid_counts(12) == [4, 8, 12]
    pilot = make_design("pilot", "delay_s", [0.5, 1.0, 2.0], ["boxing"], "all")
    assert pilot.alt_block == 0 and pilot.valid_counts(30) == [6, 12, 18, 24, 30]


def test_block_of_12_balances_every_property_on_its_own():
    """The embedded 12-block, counted directly (not through check_assignments)."""
    from rlfd_study.study.counterbalance import _BLOCK_12

    assert len(_BLOCK_12) == 12 and len(set(_BLOCK_12)) == 12
    for modes, skills in _BLOCK_12:
        assert sorted(modes) == [0, 1, 2, 3] and sorted(skills) == [0, 1, 2, 3]
    for p in range(4):
        assert Counter(m[p] for m, _ in _BLOCK_12) == {c: 3 for c in range(4)}
        assert Counter(s[p] for _, s in _BLOCK_12) == {c: 3 for c in range(4)}
    assert Counter((m[p], s[p]) for m, s in _BLOCK_12 for p in range(4)) == {
        (a, b): 3 for a in range(4) for b in range(4)
    }
    assert Counter((m[i], m[i + 1]) for m, _ in _BLOCK_12 for i in range(3)) == {
        (a, b): 3 for a in range(4) for b in range(4) if a != b
    }


@pytest.mark.parametrize("n", [12, 20, 28, 36, 44])
def test_multiples_of_4_that_are_not_of_8_balance_every_property(n):
    d, seqs = _main(n, seed=5)
    assert len(seqs) == n
    (rep,) = check_assignments(_frame(seqs))
    assert rep.ok, rep.failures
    t = rep.tables
    q = n // 4
    for name in ("mode x position", "skill x position", "mode x skill"):
        assert (t[name].to_numpy() == q).all(), name
    co = t["mode carry-over (previous -> next)"].reindex(index=MODES, columns=MODES).to_numpy()
    assert (co[~np.eye(4, dtype=bool)] == q).all() and (np.diag(co) == 0).all()
    for s in seqs:
        assert sorted(a.mode for a in s) == sorted(MODES) and sorted(a.skill for a in s) == sorted(SKILLS)
    # seeded: same seed same design, another seed another dealing
    pd.testing.assert_frame_equal(_frame(seqs), _frame(_main(n, seed=5)[1]))
    assert not _frame(seqs).equals(_frame(_main(n, seed=6)[1]))


@pytest.mark.parametrize("n", [12, 20, 36, 48])
def test_design_for_a_count_assigns_exactly_as_the_design_and_describes_it(n):
    d = make_design("main", "mode", MODES, SKILLS, "williams")
    f = d.for_count(n)
    assert n % f.block == 0
    pd.testing.assert_frame_equal(_frame(assign(d, n, 3, delay_s=1.0)), _frame(assign(f, n, 3, delay_s=1.0)))
    expected = {
        12: (12, "integer programming"),
        20: (20, "1 block of 8 sequences"),
        36: (12, "integer programming"),
        48: (8, "Williams square"),
    }[n]
    assert f.block == expected[0] and expected[1] in f.how


def _study(tmp_path, main_n: int):
    from rlfd_study.study.config import load_study

    repo = Path(__file__).resolve().parents[1]
    text = (repo / "configs" / "study.yaml").read_text()
    assert "  participants: 48" in text
    path = tmp_path / "study.yaml"
    path.write_text(text.replace("  participants: 48", f"  participants: {main_n}"))
    return load_study(path)


def test_study_with_20_main_participants_validates_and_assigns(tmp_path):
    from rlfd_study.study.counterbalance import design_for_phase, study_assignments
    from rlfd_study.study.validation import design_problems

    cfg = _study(tmp_path, 20)
    assert design_problems(cfg) == []
    d = design_for_phase(cfg, "main")
    assert d.block == 20 and "12 sequences" in d.how

    class Ids(dict):  # a stimulus id per (phase, skill, mode, delay_s), as the plan gives
        def __missing__(self, key):
            return "-".join(map(str, key))

    rows, accepted = study_assignments(cfg, Ids())
    assert accepted == []
    reports = {r.phase: r for r in check_assignments(pd.DataFrame(rows, columns=ASSIGNMENT_COLUMNS))}
    assert reports["main"].participants == 20 and reports["main"].ok, reports["main"].failures
    assert reports["pilot"].ok


def test_study_with_30_main_participants_names_28_or_32(tmp_path):
    from rlfd_study.study.validation import design_problems

    (p,) = design_problems(_study(tmp_path, 30))
    assert p.field == "main.participants" and p.line is not None
    assert "multiple of 4 and at least 8" in p.message and "28 or 32" in p.message


def test_one_skill_main_block_is_the_williams_square():
    d = make_design("main", "mode", MODES, ["wave"], "williams")
    assert d.block == 4
    (rep,) = check_assignments(_frame(assign(d, 8, 3, delay_s=0.5)))
    assert rep.ok, rep.failures


def test_seeded_and_shuffled():
    a = _frame(_main(48, seed=1)[1])
    b = _frame(_main(48, seed=1)[1])
    c = _frame(_main(48, seed=2)[1])
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(c)
    first = a[a["participant_id"] == "main_001"]
    # the dealing is shuffled: participant order is not the block order
    seqs = [tuple(g["mode"]) for _, g in a.groupby("participant_id")]
    assert seqs[:8] != seqs[8:16]
    assert len(first) == 4


def test_check_catches_a_hand_broken_file():
    df = _frame(_main(48)[1])
    broken = df.copy()
    idx = broken.index[broken["participant_id"] == "main_001"]
    broken.loc[idx[[0, 1]], "session"] = broken.loc[idx[[1, 0]], "session"].to_numpy()  # swap two sessions
    (rep,) = check_assignments(broken)
    assert not rep.ok and any("position" in f or "sessions" in f for f in rep.failures)
    dup = df.copy()
    dup.loc[idx[1], "mode"] = dup.loc[idx[0], "mode"]
    (rep,) = check_assignments(dup)
    assert any("every mode exactly once" in f for f in rep.failures)


def test_check_flags_carry_over_alone_when_only_carry_over_is_off():
    """A cyclic Latin square balances positions and (with shifted skills) pairs, but
    each mode always follows the same mode: only the carry-over check may fail."""
    rows = []
    for p in range(16):
        shift, sk = p % 4, p // 4
        for s in range(4):
            m = (s + shift) % 4
            rows.append((f"p{p}", "main", s + 1, f"{m}-{(s + sk) % 4}", SKILLS[(s + sk) % 4], MODES[m], 1.0))
    df = pd.DataFrame(rows, columns=ASSIGNMENT_COLUMNS)
    df["stimulus_id"] = df["mode"] + "-" + df["skill"]
    (rep,) = check_assignments(df)
    assert rep.failures == [f for f in rep.failures if "carry-over" in f] and rep.failures


def test_pilot_check_needs_every_order():
    rows = []
    for p, order in enumerate(
        [(0.5, 1.0, 2.0), (1.0, 2.0, 0.5), (2.0, 0.5, 1.0)] * 2
    ):  # a cyclic Latin square
        for s, d in enumerate(order):
            rows.append((f"p{p}", "pilot", s + 1, f"id{d}", "boxing", "I", d))
    (rep,) = check_assignments(pd.DataFrame(rows, columns=ASSIGNMENT_COLUMNS))
    assert any("orders" in f for f in rep.failures)
    assert len(all_orders(3)) == 6


def _hits(cfg, secret):
    """What workers see of the main phase: per HIT (batch row, in order) its participant id
    and its videos' ids in session order; and the truth: video id -> mode."""
    from rlfd_study.study.counterbalance import study_assignments

    class Ids(dict):  # a stimulus id per condition (the same for every secret: the worst case)
        def __missing__(self, key):
            return "-".join(map(str, key))

    rows, _ = study_assignments(cfg, Ids(), secret=secret, phases=("main",))
    frame = pd.DataFrame(rows, columns=ASSIGNMENT_COLUMNS)
    hits = [
        (pid, list(g.sort_values("session")["stimulus_id"]))
        for pid, g in frame.groupby("participant_id", sort=False)
    ]
    return hits, dict(zip(frame["stimulus_id"], frame["mode"])), frame


def _attack(cfg, hits, secret=None):
    """A worker with the public YAML labels a HIT's videos: it recomputes the design (with
    the secret when it has it) and takes the sequence of the participant the HIT names, or
    (the id being opaque) of the HIT's place among the rows."""
    from rlfd_study.study.counterbalance import assign, design_for_phase

    design = design_for_phase(cfg, "main")
    seqs = assign(design, cfg.main.participants, cfg.seed, delay_s=cfg.main.delay, secret=secret)
    by_pid = {seq[0].participant_id: seq for seq in seqs}
    labels = {}
    for row, (pid, videos) in enumerate(hits):
        seq = by_pid.get(pid, seqs[row])
        for video, session in zip(videos, seq):
            labels[(row, video)] = session.mode
    return labels


def _right(labels, truth) -> float:
    return sum(mode == truth[video] for (_, video), mode in labels.items()) / len(labels)


def test_a_worker_with_the_public_yaml_labels_videos_only_at_chance_without_the_secret(tmp_path):
    """The unblinding attack: the sequences follow from the public YAML, so a HIT that said
    which sequence it carries (its index, its row) would label every video. With the secret
    the attack recovers everything (the test can tell); without it, for each of several
    secrets, it is right only at chance (4 modes: 1/4), and the balance still holds."""
    cfg = _study(tmp_path, 48)
    secrets = [f"{i:02x}" * 16 for i in (1, 2, 3, 4, 5, 6)]
    frames, rates = [], []
    for secret in secrets:
        hits, truth, frame = _hits(cfg, secret)
        assert _right(_attack(cfg, hits, secret), truth) == 1.0  # with the secret: every video
        rates.append(_right(_attack(cfg, hits), truth))  # without: the public deal by row
        assert all(re.fullmatch(r"main_[0-9a-f]{16}", pid) for pid, _ in hits)  # no index in the id
        (report,) = check_assignments(frame)
        assert report.ok, report.failures
        frames.append(frame.drop(columns=["participant_id"]).reset_index(drop=True))
    assert all(rate < 0.5 for rate in rates), rates
    assert abs(sum(rates) / len(rates) - 0.25) < 0.1, rates
    assert not frames[0].equals(frames[1])  # assignments.csv without its ids depends on the secret
    # without blinding (no secret: the public dealing) the same attack labels everything
    hits, truth, _ = _hits(cfg, None)
    assert _right(_attack(cfg, hits), truth) == 1.0
