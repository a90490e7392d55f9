"""The settings reference of the study YAML, generated from the pydantic schema.

:func:`settings_markdown` walks :class:`~rlfd_study.study.config.StudyConfig` and every
model nested in it (through optional values, unions, lists and mappings) and returns one
Markdown page: each key as a dotted path (``engagement.gaze.min_fixation_s``; a mapping's
own keys as ``<name>``, a list's items as ``[]``) with its type, default, bounds and
description. It reads nothing but the models, so a field added to the schema appears
without more work. ``rlfd-study config --schema`` prints it and ``docs/SETTINGS.md`` is
its output, so a user of the wheel never needs the repository's configs to learn a setting.
"""

from __future__ import annotations

import inspect
import json
import types
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined, to_jsonable_python

#: annotated_types' bound attributes -> how the page writes them
_BOUNDS = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))

_HEADER = """\
# Study settings

Every key of a study YAML, generated from the schema (`rlfd_study/study/config.py`) by
`rlfd-study config --schema > docs/SETTINGS.md`: do not edit this page by hand.
`rlfd-study init DIR` writes the paper's study, commented, to start from.

Keys are dotted paths: `engagement.gaze.min_fixation_s` is `min_fixation_s:` inside
`gaze:` inside `engagement:`. `<name>` stands for a key you choose (a skill's name) and
`[]` for each item of a list. A key left out takes its default; a key the schema does not
know is an error. Relative paths in the file resolve against the folder of the YAML file.
"""


@dataclass(frozen=True)
class Setting:
    """One key of the YAML: where it is, what it holds, what it defaults to, its bounds."""

    key: str
    type: str
    default: str  # a YAML value as JSON (``0.3``, ``"cm"``, ``null``), else words (``required``)
    bounds: str
    description: str
    default_is_value: bool = True


@dataclass(frozen=True)
class Section:
    """The keys of one model, at the dotted path where the YAML holds it."""

    path: str
    model: type[BaseModel]
    doc: str
    settings: tuple[Setting, ...]


def settings_markdown(model: type[BaseModel] | None = None) -> str:
    """The Markdown settings reference of ``model`` (default: the study YAML's schema)."""
    if model is None:
        from rlfd_study.study.config import StudyConfig

        model = StudyConfig
    parts = [_HEADER]
    for section in sections(model):
        title = f"`{section.path}`" if section.path else "Top level"
        parts.append(f"## {title}\n")
        if section.doc:
            parts.append(section.doc + "\n")
        parts.append("\n".join(_entry(s) for s in section.settings) + "\n")
    return "\n".join(parts)


def sections(model: type[BaseModel], path: str = "", _within: tuple = ()) -> list[Section]:
    """``model``'s section, then the section of every model nested in it, depth first (a model
    that holds itself is listed once on each path)."""
    fields = [(name, f) for name, f in model.model_fields.items() if not f.exclude]
    settings = tuple(_setting(_join(path, name), f) for name, f in fields)
    out = [Section(path, model, _doc(model), settings)]
    for name, f in fields:
        for sub, suffix in _nested(f.annotation):
            if sub not in _within + (model,):
                out += sections(sub, _join(path, name) + suffix, _within + (model,))
    return out


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _nested(annotation: Any, suffix: str = "") -> list[tuple[type[BaseModel], str]]:
    """The models a field can hold, each with the path suffix that reaches it (``.<name>``, ``[]``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [(annotation, suffix)]
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Annotated:
        return _nested(args[0], suffix)
    if origin is dict:
        return _nested(args[1], suffix + ".<name>")
    if origin in (list, tuple, set, frozenset):
        return [m for a in args if a is not Ellipsis for m in _nested(a, suffix + "[]")]
    return [m for a in args for m in _nested(a, suffix)]  # a union (Optional included)


def _setting(key: str, field: FieldInfo) -> Setting:
    default, is_value = _default(field)
    return Setting(
        key=key,
        type=type_name(field.annotation),
        default=default,
        bounds=_bounds(field),
        description=" ".join((field.description or "").split()),
        default_is_value=is_value,
    )


def type_name(annotation: Any) -> str:
    """How the page writes a type: ``float | null``, ``'cm' | 'mm'``, ``list[str]``, ``[float, float]``,
    ``{<name>: mapping}``; a nested model is a ``mapping`` (its keys have their own section)."""
    if annotation is type(None):
        return "null"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "mapping"
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Annotated:
        return type_name(args[0])
    if origin is Literal:
        return " | ".join(repr(a) for a in args)
    if origin in (Union, types.UnionType):
        return " | ".join(type_name(a) for a in args)
    if origin is dict:
        return f"{{<name>: {type_name(args[1])}}}"
    if origin is tuple and Ellipsis not in args:
        return "[" + ", ".join(type_name(a) for a in args) + "]"
    if origin in (list, tuple, set, frozenset):
        return f"list[{type_name(args[0])}]"
    return getattr(annotation, "__name__", str(annotation))


def _default(field: FieldInfo) -> tuple[str, bool]:
    """The default as a YAML value (JSON text, True) or in words (False): a section or a list of them."""
    if field.default is PydanticUndefined and field.default_factory is None:
        return "required", False
    value = field.get_default(call_default_factory=True)
    if isinstance(value, BaseModel):
        return "its keys' defaults", False
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, BaseModel) for v in value):
        ids = [getattr(v, "id", None) for v in value]
        named = f" ({', '.join(map(str, ids))})" if all(isinstance(i, str) for i in ids) else ""
        return f"{len(value)} item{'s' if len(value) != 1 else ''}{named}", False
    return json.dumps(to_jsonable_python(value), ensure_ascii=False), True


def _bounds(field: FieldInfo) -> str:
    found = []
    for meta in field.metadata:
        found += [
            f"{sign} {_number(getattr(meta, a))}" for a, sign in _BOUNDS if getattr(meta, a, None) is not None
        ]
        pattern = getattr(meta, "pattern", None)
        if pattern is not None:
            found.append(f"matches {pattern}")
    return ", ".join(found)


def _number(value: float) -> str:
    """``86400``, ``0.3``, ``4294967295``: as short as it is exact."""
    return f"{value:g}" if float(f"{value:g}") == value else repr(value)


def _doc(model: type[BaseModel]) -> str:
    """The model's own docstring (not an inherited one), joined into one paragraph."""
    doc = model.__dict__.get("__doc__")
    return " ".join(inspect.cleandoc(doc).split()).replace("``", "`") if doc else ""


def _entry(s: Setting) -> str:
    if s.default == "required" and not s.default_is_value:
        default = "required"
    else:
        default = f"default `{s.default}`" if s.default_is_value else f"default: {s.default}"
    facts = [f"`{s.type}`", default] + ([f"`{s.bounds}`"] if s.bounds else [])
    text = f"- **`{s.key}`** ({', '.join(facts)})"
    return text + (f": {s.description}" if s.description else "")
