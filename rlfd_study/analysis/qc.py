"""Quality control of MTurk responses: which assignments to exclude, and why.

Pure pandas on a :class:`~rlfd_study.analysis.results.Results`. An assignment (one
worker's whole HIT) is excluded for every rule it breaks; each broken rule is one row
of the exclusions table (``AssignmentId, WorkerId, participant_id, line, reason,
detail``), so a response that is both rejected and straight-lined appears twice.

Rules (``reason``):

``no_identity``
    the ``WorkerId`` or the ``AssignmentId`` is empty: such a response cannot be told
    apart from another one, escapes the duplicate-worker rule and cannot be listed, so it
    is never analysed (an empty AssignmentId is keyed by its line:
    :func:`rlfd_study.analysis.results.missing_id`).
``rejected``
    ``AssignmentStatus`` is ``Rejected`` (``qc.rejected_assignments``).
``screening``
    an answer to a screening question of ``survey.screening`` is not its ``eligible``
    answer (or missing); the detail is the criterion (``qc.screening``).
``excluded_worker``
    the worker is on a list given to ``analyze --exclude-workers`` (an earlier batch's
    results, such as the pilot's, or a text file of WorkerIds), compared ignoring case
    (MTurk's ids are upper case; a list typed in lower case still matches); the detail
    names the file.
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
``duplicate_participant``
    the participant id (one counterbalanced sequence, one HIT) was answered by more than
    one worker: of its assignments that pass every rule above, the first by ``SubmitTime``
    is kept and the others excluded, so the design stays balanced; an assignment already
    excluded for another reason is not counted, so a reposted HIT can replace it
    (``qc.duplicate_participants``).
"""

from __future__ import annotations

from typing import cast

import pandas as pd

from rlfd_study.analysis.results import Results
from rlfd_study.study.config import CUE_LETTER, QCConfig, SurveyConfig

REASONS = (
    "no_identity",
    "rejected",
    "screening",
    "excluded_worker",
    "duplicate_worker",
    "straight_lining",
    "short_reason",
    "manipulation_check",
    "incomplete",
    "duplicate_participant",
)
COLUMNS = ["AssignmentId", "WorkerId", "participant_id", "line", "reason", "detail"]


def straight_lining_applies(results: Results) -> bool:
    """Straight-lining is judged only where a session asks two or more Likert items."""
    return len(results.likert_items) >= 2


def min_chars(item, qc: QCConfig, survey: SurveyConfig) -> int:
    """Minimum reason length for a text item (see the module docstring for the order)."""
    return qc.min_reason_chars if qc.min_reason_chars is not None else survey.min_chars(item)


def _rejected(results: Results) -> list[tuple[str, str]]:
    status = results.responses["AssignmentStatus"].str.lower()
    hit = results.responses[status == "rejected"]
    return [(aid, "AssignmentStatus is Rejected") for aid in hit["AssignmentId"]]


def _screening(results: Results, survey: SurveyConfig) -> list[tuple[str, str]]:
    items = survey.screening_items(results.phase)
    out = []
    for row in results.responses.itertuples(index=False):
        failed = []
        for item in items:
            answer = str(getattr(row, f"screen_{item.id}", "") or "")
            if answer != item.eligible:
                failed.append(f"screen_{item.id} = {answer or 'unanswered'}: {item.criterion}")
        if failed:
            out.append((cast(str, row.AssignmentId), "; ".join(failed)))
    return out


def _no_identity(results: Results) -> list[tuple[str, str]]:
    r = results.responses
    return [
        (
            aid,
            f"the response has no {missing.replace(', ', ' and no ')}: it cannot be told apart from another",
        )
        for aid, missing in zip(r["AssignmentId"], r["missing_identity"])
        if missing
    ]


def worker_key(worker: str) -> str:
    """The form in which WorkerIds are compared: MTurk's are upper case, a typed list may not be."""
    return worker.strip().upper()


def _listed_workers(results: Results, listed: dict[str, str]) -> list[tuple[str, str]]:
    r = results.responses
    listed = {worker_key(w): where for w, where in listed.items()}
    return [
        (aid, f"worker {worker} is listed in {listed[worker_key(worker)]}")
        for aid, worker in zip(r["AssignmentId"], r["WorkerId"])
        if worker and worker_key(worker) in listed
    ]


def listed_matches(results: Results, listed: dict[str, str]) -> tuple[int, int]:
    """How many of the listed workers answered this batch (ignoring case), and of them how
    many only when case is ignored."""
    answered = {w for w in results.responses["WorkerId"] if w}
    keys = {worker_key(w) for w in answered}
    matched = [w for w in listed if worker_key(w) in keys]
    return len(matched), sum(w not in answered for w in matched)


def _duplicate_participants(results: Results, excluded: set[str]) -> list[tuple[str, str]]:
    r = results.responses[~results.responses["AssignmentId"].isin(excluded)]
    order = r.sort_values(["SubmitTime", "AcceptTime", "line"], kind="stable", na_position="last")
    out = []
    for pid, group in order.groupby("participant_id", sort=False):
        if len(group) < 2:
            continue
        first = group.iloc[0]
        for aid, worker in zip(group["AssignmentId"].iloc[1:], group["WorkerId"].iloc[1:]):
            out.append(
                (
                    aid,
                    f"participant {pid} was already answered by worker {first['WorkerId']} "
                    f"({first['AssignmentId']}, line {first['line']}, submitted first), which is kept; "
                    f"worker {worker}'s answers would count this sequence twice",
                )
            )
    return out


def _duplicates(results: Results) -> list[tuple[str, str]]:
    order = results.responses.sort_values(
        ["SubmitTime", "AcceptTime", "line"], kind="stable", na_position="last"
    )
    out = []
    for worker, group in order.groupby("WorkerId", sort=False):
        if len(group) < 2 or not worker:
            continue
        first = group.iloc[0]
        for aid in group["AssignmentId"].iloc[1:]:
            out.append(
                (
                    aid,
                    f"worker {worker} already submitted {first['AssignmentId']} "
                    f"(line {first['line']}), which is kept",
                )
            )
    return out


def _straight(results: Results) -> list[tuple[str, str]]:
    if not straight_lining_applies(results):
        return []
    likert = {i.id for i in results.likert_items}
    r = results.ratings[results.ratings["item"].isin(likert)].dropna(subset=["rating"])
    stats = r.groupby("AssignmentId")["rating"].agg(["nunique", "count", "first"])
    hit = stats[(stats["nunique"] == 1) & (stats["count"] >= 2)]
    return [
        (aid, f"all {int(row['count'])} Likert answers are {int(row['first'])}")
        for aid, row in hit.iterrows()
    ]


def _short(results: Results, qc: QCConfig, survey: SurveyConfig) -> list[tuple[str, str]]:
    limits = {i.id: min_chars(i, qc, survey) for i in results.items if i.kind == "text"}
    if not limits or results.texts.empty:
        return []
    t = results.texts
    length = t["text"].str.strip().str.len()
    bad = t[length < t["item"].map(limits)]
    return _per_assignment(
        bad,
        lambda row: (
            f"s{row.session}_{row.item} has {len(row.text.strip())} characters (at least {limits[row.item]})"
        ),
    )


def _manipulation(results: Results, qc: QCConfig) -> list[tuple[str, str]]:
    checks = {i.id: CUE_LETTER[i.check] for i in results.likert_items if i.check}
    if not checks:
        return []
    r = results.ratings[results.ratings["item"].isin(list(checks))]
    cued = [letter in str(mode) for letter, mode in zip(r["item"].map(checks), r["mode"])]
    bad = r[pd.Series(cued, index=r.index) & (r["rating"] <= qc.manipulation_threshold)]
    return _per_assignment(
        bad,
        lambda row: (
            f"s{row.session}_{row.item} = {row.rating:g} in {row.mode}-mode "
            f"(cued: must be above {qc.manipulation_threshold:g})"
        ),
    )


def _incomplete(results: Results) -> list[tuple[str, str]]:
    likert = {i.id for i in results.likert_items}
    r = results.ratings[results.ratings["item"].isin(likert) & results.ratings["rating"].isna()]
    return _per_assignment(r, lambda row: f"s{row.session}_{row.item}", prefix="unanswered: ", sep=", ")


def _per_assignment(
    bad: pd.DataFrame, describe, *, prefix: str = "", sep: str = "; "
) -> list[tuple[str, str]]:
    """(AssignmentId, reason) per assignment with offending rows, its rows described and joined, file order."""
    return [
        (cast(str, aid), prefix + sep.join(describe(row) for row in group.itertuples()))
        for aid, group in bad.groupby("AssignmentId", sort=False)
    ]


def exclusions(
    results: Results, qc: QCConfig, survey: SurveyConfig, excluded_workers: dict[str, str] | None = None
) -> pd.DataFrame:
    """Every rule each assignment breaks, one row per (assignment, reason), file order.

    ``excluded_workers``: WorkerId -> where it is listed (``--exclude-workers`` files)."""
    found: dict[str, list[tuple[str, str]]] = {"no_identity": _no_identity(results)}
    if qc.rejected_assignments:
        found["rejected"] = _rejected(results)
    if qc.screening:
        found["screening"] = _screening(results, survey)
    if excluded_workers:
        found["excluded_worker"] = _listed_workers(results, excluded_workers)
    if qc.duplicate_workers:
        found["duplicate_worker"] = _duplicates(results)
    if qc.straight_lining:
        found["straight_lining"] = _straight(results)
    found["short_reason"] = _short(results, qc, survey)
    if qc.manipulation_checks:
        found["manipulation_check"] = _manipulation(results, qc)
    found["incomplete"] = _incomplete(results)
    if qc.duplicate_participants:
        already = {aid for pairs in found.values() for aid, _ in pairs}
        found["duplicate_participant"] = _duplicate_participants(results, already)
    meta = results.responses.set_index("AssignmentId")
    rows = []
    for reason in REASONS:
        for aid, detail in found.get(reason, []):
            m = meta.loc[aid]
            rows.append(
                {
                    "AssignmentId": aid,
                    "WorkerId": m["WorkerId"],
                    "participant_id": m["participant_id"],
                    "line": int(m["line"]),
                    "reason": reason,
                    "detail": detail,
                }
            )
    out = pd.DataFrame(rows, columns=COLUMNS)
    out["line"] = out["line"].astype(int)
    order = {r: i for i, r in enumerate(REASONS)}
    return out.sort_values(
        ["line", "reason"], key=lambda s: s.map(order) if s.name == "reason" else s, kind="stable"
    ).reset_index(drop=True)


def kept_assignments(results: Results, excluded: pd.DataFrame) -> list[str]:
    """AssignmentIds that pass every rule, in file order."""
    bad = set(excluded["AssignmentId"])
    return [a for a in results.responses["AssignmentId"] if a not in bad]
