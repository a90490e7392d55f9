"""The package's layers only look down (docs/ARCHITECTURE.md, "Layers").

The import graph is read from the source with ``ast``: module-level imports, imports inside
functions, and string literals that name an ``rlfd_study.`` module (what ``importlib``
would import). Each module is mapped to its layer; an import may go only to the same or a
lower layer, and no two modules may import each other.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import rlfd_study

PACKAGE = Path(rlfd_study.__file__).parent

#: lowest first: a module may import only its own layer and those before it
LAYERS: tuple[tuple[str, ...], ...] = (
    ("base", "data"),  # the top-level modules (not cli.py) and rlfd_study/data
    ("mocap", "robot"),
    ("engagement",),
    ("render",),
    ("study", "qa"),
    ("survey", "analysis", "platforms"),
    ("cli",),  # each subpackage's cli.py, and rlfd_study/cli.py
)
LAYER_OF: dict[str, int] = {part: i for i, parts in enumerate(LAYERS) for part in parts}

#: pairs of modules that still import each other, each to be removed when it is fixed
KNOWN_CYCLES: set[frozenset[str]] = set()

_MODULE_STRING = re.compile(r"rlfd_study(\.\w+)+")


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Dotted module name -> source file, for every module of the package."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = (root.name, *path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def layer(module: str, path: Path) -> int:
    """The layer of a module: a cli.py anywhere is the top; a top-level module is a base helper."""
    if path.name == "cli.py":
        return LAYER_OF["cli"]
    parts = module.split(".")
    if len(parts) == 1 or (len(parts) == 2 and path.name != "__init__.py"):
        return LAYER_OF["base"]
    if parts[1] not in LAYER_OF:
        raise AssertionError(f"{module}: subpackage {parts[1]!r} has no layer; add it to LAYERS")
    return LAYER_OF[parts[1]]


def imports_of(module: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package modules ``module`` imports, at any depth of its source or by string."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    targets: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            targets.add(source)
            targets.update(f"{source}.{alias.name}" for alias in node.names)  # a submodule imported by name
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if _MODULE_STRING.fullmatch(node.value):
                targets.add(node.value)
    return {t for t in targets if t in known and t != module}


def import_graph(root: Path = PACKAGE) -> tuple[dict[str, Path], dict[str, set[str]]]:
    known = modules(root)
    return known, {m: imports_of(m, p, known) for m, p in known.items()}


def upward_imports(known: dict[str, Path], graph: dict[str, set[str]]) -> list[str]:
    """Every import from a lower layer to a higher one, as ``a (layer) -> b (layer)``."""
    found = []
    for a, targets in sorted(graph.items()):
        for b in sorted(targets):
            la, lb = layer(a, known[a]), layer(b, known[b])
            if lb > la:
                found.append(f"{a} (layer {la + 1}) -> {b} (layer {lb + 1})")
    return found


def mutual_imports(graph: dict[str, set[str]]) -> list[str]:
    """Every pair of modules that import each other (outside :data:`KNOWN_CYCLES`)."""
    return [
        f"{a} <-> {b}"
        for a, targets in sorted(graph.items())
        for b in sorted(targets)
        if a < b and a in graph.get(b, set()) and frozenset({a, b}) not in KNOWN_CYCLES
    ]


def test_imports_go_only_to_the_same_or_a_lower_layer():
    known, graph = import_graph()
    upward = upward_imports(known, graph)
    assert not upward, "imports that reach up a layer:\n" + "\n".join(upward)


def test_no_two_modules_import_each_other():
    _, graph = import_graph()
    mutual = mutual_imports(graph)
    assert not mutual, "modules that import each other:\n" + "\n".join(mutual)


def test_the_graph_sees_every_kind_of_import(tmp_path):
    """The checker itself: a function-level import, a relative import and an importlib string
    all count, and each finding names the offending pair."""
    root = tmp_path / "rlfd_study"
    for folder in ("engagement", "study"):
        (root / folder).mkdir(parents=True)
        (root / folder / "__init__.py").write_text("")
    (root / "__init__.py").write_text("")
    (root / "choices.py").write_text("")
    (root / "engagement" / "modes.py").write_text("def f():\n    from rlfd_study.study import config\n")
    (root / "engagement" / "gaze.py").write_text("NAME = 'rlfd_study.study.skills'\n")
    (root / "study" / "config.py").write_text("from .. import choices\nfrom . import skills\n")
    (root / "study" / "skills.py").write_text("from rlfd_study.study.config import X\n")
    known, graph = import_graph(root)
    assert graph["rlfd_study.study.config"] == {
        "rlfd_study",
        "rlfd_study.choices",
        "rlfd_study.study",
        "rlfd_study.study.skills",
    }
    assert upward_imports(known, graph) == [
        "rlfd_study.engagement.gaze (layer 3) -> rlfd_study.study.skills (layer 5)",
        "rlfd_study.engagement.modes (layer 3) -> rlfd_study.study (layer 5)",
        "rlfd_study.engagement.modes (layer 3) -> rlfd_study.study.config (layer 5)",
    ]
    assert mutual_imports(graph) == ["rlfd_study.study.config <-> rlfd_study.study.skills"]
