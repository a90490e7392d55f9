"""Quality control of MTurk responses: which assignments to exclude, and why.

Pure pandas on a :class:`~rlfd_study.analysis.results.Results`. An assignment (one
worker's whole HIT) is excluded for every rule it breaks; each broken rule is one row
of the exclusions table (``AssignmentId, WorkerId, participant_id, line, reason,
detail``), so a response that is both rejected and straight-lined appears twice.

Rules (``reason``):

``rejected``
    ``AssignmentStatus`` is ``Rejected`` (``qc.rejected_assignments``).
``duplicate_worker``
    the worker submitted an earlier assignment of this batch: per ``WorkerId`` the first
    by ``SubmitTime`` (then ``AcceptTime``, then file order) is kept
    (``qc.duplicate_workers``).
``straight_lining``
    the same answer to every Likert item of the HIT, all sessions together
    (``qc.straight_lining``). Only where a session asks at least two Likert items: with a
    single question per video (the pilot) equal ratings are an honest answer.
``short_reason``
    a text item (the reasons) empty or shorter than the minimum, counted after
    stripping white space: ``qc.min_reason_chars``, else the item's ``min_chars``, else
    ``survey.min_reason_chars``.
``manipulation_check``
    only with ``qc.manipulation_checks``: in a session whose mode shows the cue a check
    item asks about (attention: modes containing ``A``, i.e. A and AI; imitation: modes
    containing ``I``, i.e. I and AI), the check must be rated above
    ``qc.manipulation_threshold``; a rating at or below it in any such session excludes
    the response. Uncued sessions are not checked (a low rating there is expected).
``incomplete``
    a Likert item left unanswered (the ANOVA needs every session).
"""
from __future__ import annotations

import pandas as pd

from rlfd_study.analysis.results import Results
from rlfd_study.study.config import QCConfig, SurveyConfig

REASONS = ("rejected", "duplicate_worker", "straight_lining", "short_reason",
           "manipulation_check", "incomplete")
COLUMNS = ["AssignmentId", "WorkerId", "participant_id", "line", "reason", "detail"]
#: which letter of a mode name shows the cue a check item asks about
CUE_LETTER = {"attention": "A", "imitation": "I"}


def straight_lining_applies(results: Results) -> bool:
    """Straight-lining is judged only where a session asks two or more Likert items."""
    return len(results.likert_items) >= 2


def min_chars(item, qc: QCConfig, survey: SurveyConfig) -> int:
    """Minimum reason length for a text item (see the module docstring for the order)."""
    if qc.min_reason_chars is not None:
        return qc.min_reason_chars
    if item.min_chars is not None:
        return item.min_chars
    return survey.min_reason_chars


def _rejected(results: Results) -> list[tuple[str, str]]:
    status = results.responses["AssignmentStatus"].str.lower()
    hit = results.responses[status == "rejected"]
    return [(aid, "AssignmentStatus is Rejected") for aid in hit["AssignmentId"]]


def _duplicates(results: Results) -> list[tuple[str, str]]:
    order = results.responses.sort_values(["SubmitTime", "AcceptTime", "line"], kind="stable",
                                          na_position="last")
    out = []
    for worker, group in order.groupby("WorkerId", sort=False):
        if len(group) < 2 or not worker:
            continue
        first = group.iloc[0]
        for aid in group["AssignmentId"].iloc[1:]:
            out.append((aid, f"worker {worker} already submitted {first['AssignmentId']} "
                             f"(line {first['line']}), which is kept"))
    return out


def _straight(results: Results) -> list[tuple[str, str]]:
    if not straight_lining_applies(results):
        return []
    likert = {i.id for i in results.likert_items}
    r = results.ratings[results.ratings["item"].isin(likert)].dropna(subset=["rating"])
    stats = r.groupby("AssignmentId")["rating"].agg(["nunique", "count", "first"])
    hit = stats[(stats["nunique"] == 1) & (stats["count"] >= 2)]
    return [(aid, f"all {int(row['count'])} Likert answers are {int(row['first'])}")
            for aid, row in hit.iterrows()]


def _short(results: Results, qc: QCConfig, survey: SurveyConfig) -> list[tuple[str, str]]:
    limits = {i.id: min_chars(i, qc, survey) for i in results.items if i.kind == "text"}
    if not limits or results.texts.empty:
        return []
    t = results.texts
    length = t["text"].str.strip().str.len()
    bad = t[length < t["item"].map(limits)]
    return _per_assignment(bad, lambda row: f"s{row.session}_{row.item} has {len(row.text.strip())} characters "
                                            f"(at least {limits[row.item]})")


def _manipulation(results: Results, qc: QCConfig) -> list[tuple[str, str]]:
    checks = {i.id: CUE_LETTER[i.check] for i in results.likert_items if i.check}
    if not checks:
        return []
    r = results.ratings[results.ratings["item"].isin(list(checks))]
    cued = [letter in str(mode) for letter, mode in zip(r["item"].map(checks), r["mode"])]
    bad = r[pd.Series(cued, index=r.index) & (r["rating"] <= qc.manipulation_threshold)]
    return _per_assignment(bad, lambda row: f"s{row.session}_{row.item} = {row.rating:g} in {row.mode}-mode "
                                            f"(cued: must be above {qc.manipulation_threshold:g})")


def _incomplete(results: Results) -> list[tuple[str, str]]:
    likert = {i.id for i in results.likert_items}
    r = results.ratings[results.ratings["item"].isin(likert) & results.ratings["rating"].isna()]
    return _per_assignment(r, lambda row: f"s{row.session}_{row.item}", prefix="unanswered: ", sep=", ")


def _per_assignment(bad: pd.DataFrame, describe, *, prefix: str = "", sep: str = "; ") -> list[tuple[str, str]]:
    """(AssignmentId, reason) per assignment with offending rows, its rows described and joined, file order."""
    return [(aid, prefix + sep.join(describe(row) for row in group.itertuples()))
            for aid, group in bad.groupby("AssignmentId", sort=False)]


def exclusions(results: Results, qc: QCConfig, survey: SurveyConfig) -> pd.DataFrame:
    """Every rule each assignment breaks, one row per (assignment, reason), file order."""
    found: dict[str, list[tuple[str, str]]] = {}
    if qc.rejected_assignments:
        found["rejected"] = _rejected(results)
    if qc.duplicate_workers:
        found["duplicate_worker"] = _duplicates(results)
    if qc.straight_lining:
        found["straight_lining"] = _straight(results)
    found["short_reason"] = _short(results, qc, survey)
    if qc.manipulation_checks:
        found["manipulation_check"] = _manipulation(results, qc)
    found["incomplete"] = _incomplete(results)
    meta = results.responses.set_index("AssignmentId")
    rows = []
    for reason in REASONS:
        for aid, detail in found.get(reason, []):
            m = meta.loc[aid]
            rows.append({"AssignmentId": aid, "WorkerId": m["WorkerId"], "participant_id": m["participant_id"],
                         "line": int(m["line"]), "reason": reason, "detail": detail})
    out = pd.DataFrame(rows, columns=COLUMNS)
    out["line"] = out["line"].astype(int)
    order = {r: i for i, r in enumerate(REASONS)}
    return out.sort_values(["line", "reason"], key=lambda s: s.map(order) if s.name == "reason" else s,
                           kind="stable").reset_index(drop=True)


def kept_assignments(results: Results, excluded: pd.DataFrame) -> list[str]:
    """AssignmentIds that pass every rule, in file order."""
    bad = set(excluded["AssignmentId"])
    return [a for a in results.responses["AssignmentId"] if a not in bad]
