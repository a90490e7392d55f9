"""One guarded YAML reader for the files users write (study configs; usable by every
YAML input of the package).

* libyaml's ``CSafeLoader`` when PyYAML was built with it (about 10x faster), else the
  pure-Python ``SafeLoader``; the file is composed once and the data constructed from that
  node tree, which also gives every key's line;
* :func:`load_with_lines` gives the data and a :class:`LineMap` (the line of any key or
  list item, and the keys given twice): the study config, the clip catalog and the
  joint correspondence report their problems as file:line: field through it;
* a cap on nesting depth and on the size of the document with every alias expanded (a
  "billion laughs" alias bomb, or one key aliased thousands of times, is refused in
  milliseconds instead of hanging), and recursive aliases are refused;
* bytes that are not UTF-8 are reported with their byte offset and line;
* plain scalars are read as YAML 1.2's core schema does, not YAML 1.1's: ``true``/``false`` are
  booleans but ``yes``/``no``/``on``/``off`` are text, ``1:30`` (base 60), ``0x10``, ``0o17``,
  ``1_000`` and dates are text, and ``1e-3`` is a number. A number-valued setting given one of
  the text forms is then refused, and :func:`number_form_hint` says why.
"""

from __future__ import annotations

import functools
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rlfd_study.errors import InputError

if TYPE_CHECKING:
    import yaml
    from pydantic_core import ErrorDetails

#: deeper nesting than any config needs (the study YAML nests 5 levels)
MAX_DEPTH = 64
#: values that aliases may add to the document when expanded (beyond its distinct nodes)
MAX_ALIAS_VALUES = 1_000_000
#: a longer run of digits is kept as text (no setting takes such a number, and Python refuses to
#: convert more than 4,300 digits); a number-valued setting then says how many digits it got
MAX_INT_DIGITS = 30

# YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution), decimal integers only
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_INT = re.compile(r"^[-+]?[0-9]+$")
_FLOAT = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")
# the YAML 1.1 forms that are text here, each with what to write instead
_DECIMAL = "write a plain decimal number"
_YAML11_FORMS = (
    (
        re.compile(r"^[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?$"),
        "base-60 numbers (h:mm:ss)",
        _DECIMAL,
    ),
    (re.compile(r"^[-+]?0x[0-9a-fA-F_]+$"), "hexadecimal numbers", _DECIMAL),
    (re.compile(r"^[-+]?0o?[0-7_]+$"), "octal numbers", _DECIMAL),
    (re.compile(r"^[-+]?0b[01_]+$"), "binary numbers", _DECIMAL),
    (re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?$"), "_ in numbers", "leave out the _"),
    (
        re.compile(r"^(?:yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF|y|Y|n|N)$"),
        "yes/no/on/off as booleans",
        "write true or false",
    ),
)


def loader_class():
    """The loader: libyaml's when PyYAML was built with it, resolving plain scalars by YAML 1.2."""
    import yaml

    return _yaml12_loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader))


@functools.cache
def _yaml12_loader(base: type) -> type:
    import yaml

    class Yaml12Loader(base):  # type: ignore[misc, valid-type]
        """``base`` with YAML 1.2 core-schema resolution of plain scalars."""

    Yaml12Loader.yaml_implicit_resolvers = {}
    for tag, pattern, first in (
        ("bool", _BOOL, "tTfF"),
        ("int", _INT, "-+0123456789"),
        ("float", _FLOAT, "-+0123456789."),
        ("null", _NULL, ["~", "n", "N", ""]),
        ("merge", re.compile(r"^(?:<<)$"), "<"),
    ):
        Yaml12Loader.add_implicit_resolver(f"tag:yaml.org,2002:{tag}", pattern, list(first))
    Yaml12Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
    Yaml12Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)
    Yaml12Loader.add_constructor("tag:yaml.org,2002:timestamp", yaml.SafeLoader.construct_yaml_str)
    return Yaml12Loader


def _construct_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> int | str:
    text = loader.construct_scalar(node)
    if not _INT.match(text):  # an explicit !!int tag on another form
        return text
    return int(text) if len(text.lstrip("+-")) <= MAX_INT_DIGITS else text


def _construct_float(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> float | str:
    text = loader.construct_scalar(node)
    if not _FLOAT.match(text):
        return text
    low = text.lower()
    if low.endswith(".inf"):
        return float("-inf") if low.startswith("-") else float("inf")
    return float("nan") if low == ".nan" else float(text)


def number_form_hint(value: object) -> str | None:
    """Why ``value`` (text where a number or a yes/no was expected) is text: a YAML 1.1 form
    this reader keeps as text, or a number of far too many digits; None for other text."""
    if not isinstance(value, str):
        return None
    if _INT.match(value) and len(value.lstrip("+-")) > MAX_INT_DIGITS:
        return f"a number of {len(value.lstrip('+-')):,} digits is far outside any setting's range"
    for pattern, form, instead in _YAML11_FORMS:
        if pattern.match(value):
            return f"{value!r} is text: this reader follows YAML 1.2, which has no {form}; {instead}"
    return None


def read_text(path: str | os.PathLike[str], what: str = "file") -> str:
    """The file as UTF-8 text; InputError with the byte offset and line of a bad byte."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except IsADirectoryError:
        raise InputError(f"this is a directory, not a {what}", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read the {what}: {exc.strerror or exc}", file=path) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(
            f"not UTF-8 text: byte {exc.start} (0x{raw[exc.start]:02x}) cannot be decoded; save the "
            f"file as UTF-8",
            file=path,
            line=line,
        ) from None
    return text.removeprefix("\ufeff")


def check_tree(
    root,
    path: str | os.PathLike[str] | None = None,
    *,
    max_depth: int = MAX_DEPTH,
    max_alias_values: int = MAX_ALIAS_VALUES,
) -> None:
    """Refuse a node tree nested deeper than ``max_depth``, one whose aliases expand it by
    more than ``max_alias_values`` values, or one with a recursive alias. Each distinct node is visited once
    (an aliased node's expanded size is remembered), so the check itself cannot blow up."""
    import yaml

    scalar = yaml.ScalarNode
    size: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[tuple[Any, int, bool]] = [(root, 1, False)]
    while stack:
        node, depth, done = stack.pop()
        key = id(node)
        if done:
            on_stack.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(1 if k.__class__ is scalar else size[id(k)] for k in kids)
            if size[key] > len(size) + max_alias_values:  # len(size) bounds the distinct nodes below
                raise InputError(
                    f"the aliases (*name) expand the document by more than {max_alias_values:,} values: "
                    "an alias bomb, or far more repetition than a config needs; write the values out",
                    file=path,
                    line=node.start_mark.line + 1,
                )
            continue
        if key in size:
            continue
        if key in on_stack:
            raise InputError(
                "a recursive alias (a value that contains itself) is not allowed",
                file=path,
                line=node.start_mark.line + 1,
            )
        if depth > max_depth:
            raise InputError(
                f"nested more than {max_depth} levels deep; a study file needs far fewer",
                file=path,
                line=node.start_mark.line + 1,
            )
        on_stack.add(key)
        stack.append((node, depth, True))
        for kid in _children(node):
            if kid.__class__ is not scalar and id(kid) not in size:  # scalars count 1, nothing to walk
                stack.append((kid, depth + 1, False))


def _children(node) -> list:
    import yaml

    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def load_yaml(
    path: str | os.PathLike[str], what: str = "YAML file", text: str | None = None
) -> tuple[Any, Any]:
    """``(data, root node)`` of a YAML file (root is None for an empty file); every problem
    is an InputError with the file and line."""
    import yaml

    text = read_text(path, what) if text is None else text
    loader = loader_class()(text)
    try:
        try:
            root = loader.get_single_node()
            if root is None:
                return None, None
            check_tree(root, path)
            data = loader.construct_document(root)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
            problem = getattr(exc, "problem", None) or str(exc)
            if "nesting depth" in problem:  # PyYAML >= 6.0.4 stops deep documents in the parser itself
                problem = f"nested more than {MAX_DEPTH} levels deep; a study file needs far fewer"
            else:
                problem = f"not valid YAML: {problem}"
            raise InputError(
                problem,
                file=path,
                line=None if mark is None else mark.line + 1,
            ) from None
        except RecursionError:
            raise InputError(
                f"nested too deeply to read (more than {MAX_DEPTH} levels is refused)", file=path
            ) from None
    finally:
        loader.dispose()
    return data, root


def load_with_lines(path: str | os.PathLike[str], what: str = "YAML file") -> tuple[Any, LineMap]:
    """``(data, lines)`` of a YAML file: the data (None for an empty file) and the
    :class:`LineMap` of its keys; every problem is an InputError with the file and line."""
    data, root = load_yaml(path, what)
    return data, LineMap(root)


def pydantic_message(err: ErrorDetails) -> str:
    """A pydantic error's message without the "Value error, " / "Assertion failed, " that
    pydantic puts before a validator's own words."""
    msg = err["msg"]
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix) :]
    return msg


def dotted(loc: tuple) -> str:
    """A location as a field name: ``("skills", "wave", "frames")`` -> ``skills.wave.frames``,
    list indices as ``[0]``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


class LineMap:
    """1-based YAML line of every key and list item, from the composed node tree's marks.

    A location is a tuple of keys and list indices (pydantic's ``loc``); parts that name no
    node (pydantic's union tags such as ``CustomCamera``) are skipped, and a location that
    does not exist in the file (a missing field) maps to its nearest existing parent.
    """

    def __init__(self, root) -> None:
        self.root = root
        self.duplicates: list[tuple[tuple, int]] = []
        self._seen: set[int] = set()
        if root is not None:
            self._find_duplicates(root, ())
        del self._seen

    def _find_duplicates(self, node, loc: tuple) -> None:
        import yaml

        if id(node) in self._seen:  # an aliased node: walked once, where it was defined
            return
        self._seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            seen: set[str] = set()
            for key, value in node.value:
                name = str(key.value)
                if name in seen:
                    self.duplicates.append((loc + (name,), key.start_mark.line + 1))
                seen.add(name)
                self._find_duplicates(value, loc + (name,))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                self._find_duplicates(item, loc + (i,))

    def line(self, loc: tuple) -> int | None:
        import yaml

        def child(node, part):
            if isinstance(node, yaml.MappingNode):
                match = [(k, v) for k, v in node.value if str(k.value) == str(part)]
                if match:
                    key, value = match[-1]  # YAML keeps the last of duplicate keys
                    return value, key.start_mark.line + 1
            elif (
                isinstance(node, yaml.SequenceNode) and isinstance(part, int) and 0 <= part < len(node.value)
            ):
                return node.value[part], node.value[part].start_mark.line + 1
            return None

        node = self.root
        if node is None:
            return None
        line = node.start_mark.line + 1
        parts = list(loc)
        i = 0
        while i < len(parts):
            found = child(node, parts[i])
            if found is None:
                # a pydantic union tag (e.g. 'CustomCamera') names no node: skip it only
                # when the part after it exists here; otherwise the location is not in the file
                tag = isinstance(parts[i], str) and (not parts[i].isidentifier() or parts[i][:1].isupper())
                if tag and i + 1 < len(parts) and child(node, parts[i + 1]) is not None:
                    i += 1
                    continue
                break
            node, line = found
            i += 1
        return line
