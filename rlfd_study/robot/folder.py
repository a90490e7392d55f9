"""A robot from a folder of files and no code: its MJCF (or a URDF, converted), ``robot.yaml`` and ``correspondence.yaml``.

NAO (``rlfd_study/data/robots/nao/``) is built this way, and so is a lab's own robot named
by a path in the study YAML (``robot: robots/my_robot``). Its forward kinematics is read
from the MJCF's frames (:class:`~.chain_kinematics.ChainKinematics`); a folder whose
robot.yaml names ``urdf:`` instead of ``mjcf:`` gets the MJCF MuJoCo converts from it
(:mod:`.urdf`: cached, never written into the folder). :func:`folder_problems`
checks the pieces against each other before anything is built and names every missing or
inconsistent one (folder, file, line, joint); :func:`build` raises them as one InputError.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rlfd_study.errors import InputError, Problem
from rlfd_study.robot.chain_kinematics import ChainKinematics
from rlfd_study.robot.description import read_description
from rlfd_study.robot.model import Robot

DESCRIPTION = "robot.yaml"


def build(folder: Path) -> Robot:
    """The robot of ``folder`` (every problem of :func:`folder_problems` in one InputError)."""
    folder = Path(folder)
    problems = folder_problems(folder)
    if problems:
        raise InputError(problems=problems)
    d = read_description(folder / DESCRIPTION)
    c = d.chains
    names = d.joint_names
    arms = d.arms
    kinematics = ChainKinematics.from_mjcf(
        d.mjcf,
        names,
        d.rest_pose,
        d.fk_bodies,
        d.gaze_site,
        {s: [names[i] for i in chain] for s, chain in arms.items()},
        [names[i] for i in c["head"]],
    )
    return d.robot(kinematics)


class _Problems:
    """The problems found so far, each at a file of the folder (and a key's line there)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.items: list[Problem] = []

    def add(self, file: Path, message: str, line: int | None = None, field: str | None = None) -> None:
        self.items.append(Problem(f"robot folder {self.folder}: {message}", str(file), line, field))


def folder_problems(folder: Path) -> list[Problem]:
    """Every missing or inconsistent piece of a robot folder: the files, the joints of the
    joint table and of the correspondence that the MJCF lacks, a joint without a limit (in
    ``robot.yaml`` or in the MJCF), the head chain and gaze site gaze needs; then what
    :func:`~.description.read_description` refuses."""
    from rlfd_study.yamlload import load_with_lines

    folder = Path(folder)
    out = _Problems(folder)
    desc = folder / DESCRIPTION
    if not folder.is_dir():
        out.add(
            folder, "not a folder (give the folder that holds robot.yaml, its MJCF and correspondence.yaml)"
        )
        return out.items
    if not desc.is_file():
        out.add(desc, "robot.yaml not found (the joint table, head chain and staging hint)")
        return out.items
    try:
        data, lines = load_with_lines(desc, "robot description")
    except InputError as exc:
        return exc.problems
    if not isinstance(data, dict):
        out.add(desc, "expected a mapping (see rlfd_study/data/robots/nao/robot.yaml)")
        return out.items
    model, what = _model(out, folder, data, desc, lines)
    table = data.get("joints")
    if not isinstance(table, dict) or not table:
        out.add(desc, "no joint table (joints: name: [lower, upper, velocity])", lines.line(()), "joints")
        table = {}
    for name, row in table.items():
        loc = ("joints", name)
        if not isinstance(row, list) or len(row) != 3 or any(v is None for v in row):
            out.add(
                desc,
                f"joint {name!r}: a limit is missing (expected [lower, upper, velocity])",
                lines.line(loc),
                ".".join(map(str, loc)),
            )
        if model is not None:
            _check_mjcf_joint(out, model, what, name, desc, lines.line(loc))
    raw_chains = data.get("chains")
    chains: dict = raw_chains if isinstance(raw_chains, dict) else {}
    head = chains.get("head")
    if not isinstance(head, list) or len(head) != 2:
        out.add(
            desc,
            "no head chain for gaze (chains: head: [yaw joint, pitch joint])",
            lines.line(("chains",)),
            "chains.head",
        )
    else:
        for name in head:
            if name not in table:
                out.add(
                    desc,
                    f"head joint {name!r} is not in the joint table",
                    lines.line(("chains", "head")),
                    "chains.head",
                )
    gaze = data.get("gaze_site")
    if gaze is None:
        out.add(desc, "no gaze_site (the MJCF site whose x-axis is the gaze direction)", None, "gaze_site")
    elif model is not None and _id(model, "site", str(gaze)) < 0:
        thing = "link" if what.startswith("the URDF") else "site"
        out.add(desc, f"{what} has no {thing} {gaze!r} (gaze_site)", lines.line(("gaze_site",)), "gaze_site")
    _check_correspondence(out, folder, data, model, what, table)
    if out.items:
        return out.items
    try:
        read_description(desc)
    except InputError as exc:
        return exc.problems
    return []


def _model(out: _Problems, folder: Path, data: dict, desc: Path, lines: Any) -> tuple[Any, str]:
    """The compiled MJCF the description names, or the one converted from its URDF (None, and
    a problem, when it does not load), and how messages name the model ("the MJCF", "the URDF x")."""
    given = [k for k in ("mjcf", "urdf") if data.get(k)]
    if len(given) != 1:
        out.add(
            desc,
            "give the robot's model as mjcf: (an MJCF file) or urdf: (a URDF the loader converts), exactly one",
            lines.line((given[-1],)) if given else None,
            "mjcf",
        )
        return None, "the MJCF"
    key, name = given[0], str(data[given[0]])
    path = folder / name
    what = "the MJCF" if key == "mjcf" else f"the URDF {name!r}"
    if not path.is_file():
        out.add(path, f"{what} is not in the folder", lines.line((key,)), key)
        return None, what
    from rlfd_study.robot.mjcf import load_model

    if key == "urdf":
        from rlfd_study.robot.urdf import cached_mjcf, urdf_problems

        found = urdf_problems(path)
        for message, line in found:
            out.add(path, message, line)
        if found:
            return None, what
        try:
            path = cached_mjcf(path, [str(data.get("gaze_site"))])
        except InputError as exc:
            for p in exc.problems:
                out.add(Path(p.file) if p.file else path, p.message, p.line)
            return None, what
    try:
        return load_model(path), what
    except Exception as exc:  # MuJoCo's compile error, reported as input
        out.add(path, f"the MJCF does not compile: {exc}")
        return None, what


def _id(model, kind: str, name: str) -> int:
    import mujoco

    obj = {"joint": mujoco.mjtObj.mjOBJ_JOINT, "site": mujoco.mjtObj.mjOBJ_SITE}[kind]
    return int(mujoco.mj_name2id(model, obj, name))


def _check_mjcf_joint(out: _Problems, model, what: str, name: str, desc: Path, line: int | None) -> None:
    jid = _id(model, "joint", str(name))
    if jid < 0:
        out.add(desc, f"joint {name!r} of the joint table is not in {what}", line, f"joints.{name}")
    elif not model.jnt_limited[jid]:
        out.add(desc, f"joint {name!r} has no range (limit) in {what}", line, f"joints.{name}")


def _check_correspondence(out: _Problems, folder: Path, data: dict, model, what: str, table: dict) -> None:
    """Every joint the correspondence drives must be in the MJCF (or URDF) and the joint table."""
    from rlfd_study.yamlload import load_with_lines

    name = data.get("correspondence")
    if not name:
        out.add(
            folder / DESCRIPTION, "no correspondence (the human -> robot joint file)", None, "correspondence"
        )
        return
    path = folder / str(name)
    if not path.is_file():
        out.add(path, f"the correspondence file {name!r} is not in the folder", None, "correspondence")
        return
    try:
        corr, lines = load_with_lines(path, "correspondence")
    except InputError as exc:
        out.items.extend(exc.problems)
        return
    entries = corr.get("entries") if isinstance(corr, dict) else None
    if not isinstance(entries, list):
        out.add(path, "expected entries: a list of human -> robot joint chains", None, "entries")
        return
    for i, entry in enumerate(entries):
        joints = entry.get("joints") if isinstance(entry, dict) else None
        for joint in joints if isinstance(joints, list) else []:
            line = lines.line(("entries", i, "joints"))
            if model is not None and _id(model, "joint", str(joint)) < 0:
                out.add(path, f"joint {joint!r} is not in {what}", line, f"entries.{i}.joints")
            elif joint not in table:
                out.add(
                    path, f"joint {joint!r} is not in robot.yaml's joint table", line, f"entries.{i}.joints"
                )
