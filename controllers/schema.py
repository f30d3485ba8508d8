"""Strict conversion of parsed YAML (plain mappings) into frozen dataclasses.

One function, :func:`from_mapping`, serves every document: the controllers' parameter sets
(``controllers.config``) and the simulator's scenarios and sweep specs (through
``quadsim.config.schema``). It refuses unknown keys (with "did you mean"), missing
required keys, wrong types and out-of-range numbers, each as one :class:`SchemaError`
paragraph naming the file, the key path, the bad value and what was expected.

Ranges and units live next to the field they constrain::

    duration: float = field(default=20.0, metadata=meta("s", gt=0, le=3600))

Only the standard library is imported, so both packages can use it (``controllers`` never
imports ``quadsim``).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
import types
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Literal, TypeVar, get_args, get_origin

__all__ = [
    "Rules",
    "SchemaError",
    "check_name",
    "check_nesting",
    "check_path_text",
    "describe",
    "did_you_mean",
    "from_mapping",
    "located",
    "meta",
    "printable",
    "shown",
    "tagged",
]

T = TypeVar("T")

MAX_SHOWN = 200
"""Characters of a user-given name or key quoted in a message (the rest is elided)."""


def printable(text: str, limit: int | None = MAX_SHOWN) -> str:
    """``text`` on one line: control characters escaped (``\\n``), cut to ``limit``
    characters with ``...`` (a user's 100k-character key must not flood the terminal)."""
    if not text.isprintable():
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return text if limit is None or len(text) <= limit else text[: limit - 3] + "..."


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest choice, or ``""`` if none is close.

    Case is ignored (``rk4`` -> ``RK4``), and a name that starts exactly one choice
    (``rbf`` -> ``rbf-adrc``) suggests it.
    """
    options = [str(c) for c in choices]
    folded = {c.casefold(): c for c in options}
    text = str(name).casefold()
    if text in folded:
        return f" (did you mean '{folded[text]}'?)"
    starts = [c for c in options if text and c.casefold().startswith(text)]
    if len(starts) == 1:
        return f" (did you mean '{starts[0]}'?)"
    close = difflib.get_close_matches(text, list(folded), n=1, cutoff=0.6)
    return f" (did you mean '{folded[close[0]]}'?)" if close else ""


def located(message: str, source: str | None, key: str | None) -> str:
    """``"<source>, key '<key>': <message>"`` on one line (either part left out when
    None): the one form of every input error."""
    where = []
    if source:
        where.append(printable(str(source)))
    if key:
        where.append(f"key '{printable(key)}'")
    prefix = (", ".join(where) + ": ") if where else ""
    return prefix + printable(" ".join(message.splitlines()), limit=None)


class SchemaError(ValueError):
    """A document that does not fit its dataclass.

    Parameters
    ----------
    message:
        What is wrong and what is expected.
    source:
        The file (or ``"--set"``, ``"command line"``) the document came from.
    key:
        Dotted key path inside the source, e.g. ``"vehicle.thrust_to_weight"``.
    """

    def __init__(self, message: str, *, source: str | None = None, key: str | None = None):
        self.source = source
        self.key = key
        self.detail = message
        super().__init__(located(message, source, key))


@dataclass(frozen=True)
class Rules:
    """How strictly a document is read, beyond the dataclasses' own fields.

    ``all_required``: every field is a required key, defaults or not (a parameter set
    states every value). ``given``: values the caller supplies, by the key path of the
    dataclass they belong to (``{"ladrc.x": {"u_min": -5.0}}``); they are not keys of the
    document (a document that gives one is refused as an unknown key).
    """

    all_required: bool = False
    given: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)


_DEFAULT_RULES = Rules()


def meta(
    unit: str = "",
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    registry: Mapping[str, type] | None = None,
    max_items: int | None = None,
    name: bool = False,
    path: bool = False,
    infinite: bool = False,
) -> dict[str, Any]:
    """Field metadata checked on load.

    ``unit`` is quoted in messages; ``gt``/``ge``/``lt``/``le`` bound numbers; ``registry``
    makes the field a list of tagged entries (``type: name`` picks the dataclass);
    ``max_items`` bounds the length of a list; ``name`` makes a string a file-name-safe
    name (:data:`NAME_PATTERN`, it names an output folder); ``path`` a string that may be a
    file path (:func:`check_path_text`); ``infinite`` lets a number be ``.inf`` or ``-.inf``
    (an absent limit).
    """
    return {
        "unit": unit,
        "gt": gt,
        "ge": ge,
        "lt": lt,
        "le": le,
        "registry": registry,
        "max_items": max_items,
        "name": name,
        "path": path,
        "infinite": infinite,
    }


MAX_TEXT = 10_000
"""Characters of any string value (a description, a name); longer ones are refused."""

MAX_NAME = 100
"""Characters of a name that becomes a folder name (``runs/<scenario name>/``)."""

NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
"""A name that is one safe path component: no ``/``, no ``..`` escape, no leading dot."""

MAX_NESTING = 64
"""Deepest nesting of mappings and lists in a document (deeper ones are refused)."""

NAME_MAX_BYTES = 255
"""Longest path component most file systems allow (bytes)."""

PATH_MAX_BYTES = 4095
"""Longest path Linux accepts (bytes)."""


def check_path_text(text: str, *, source: str, key: str | None = None) -> None:
    """Refuse a path whose text no file system accepts (a component over
    :data:`NAME_MAX_BYTES` or the whole over :data:`PATH_MAX_BYTES`), before it reaches
    the operating system as an ``ENAMETOOLONG`` traceback."""
    raw = os.fsencode(text)
    longest = max((len(part) for part in raw.split(b"/")), default=0)
    if len(raw) > PATH_MAX_BYTES or longest > NAME_MAX_BYTES:
        raise SchemaError(
            f"the path {shown(text)} is too long ({len(raw)} bytes, longest name {longest} "
            f"bytes); paths are limited to {PATH_MAX_BYTES} bytes and each folder or file "
            f"name to {NAME_MAX_BYTES}",
            source=source,
            key=key,
        )


def check_nesting(document: Any, *, source: str) -> None:
    """Refuse a parsed document nested deeper than :data:`MAX_NESTING` (the YAML loader
    already does; this guards mappings handed in from Python)."""
    stack = [(document, 0)]
    while stack:
        node, depth = stack.pop()
        if not isinstance(node, Mapping | list | tuple):
            continue
        if depth >= MAX_NESTING:
            raise SchemaError(f"is nested deeper than {MAX_NESTING} levels", source=source)
        children = node.values() if isinstance(node, Mapping) else node
        stack.extend((child, depth + 1) for child in children)


def check_name(value: str, *, source: str, key: str) -> None:
    """Refuse a name that cannot be one folder name (:data:`NAME_PATTERN`,
    :data:`MAX_NAME`)."""
    if len(value) > MAX_NAME or not NAME_PATTERN.fullmatch(value):
        raise SchemaError(
            f"got {shown(value)}, expected a name of 1 to {MAX_NAME} letters, digits, '.', '_' "
            "or '-' starting with a letter or digit (it names the output folder, so no '/', "
            "'..' or spaces)",
            source=source,
            key=key,
        )


def from_mapping(
    cls: type[T], data: Any, *, source: str, path: str = "", rules: Rules = _DEFAULT_RULES
) -> T:
    """Build dataclass ``cls`` from ``data``, validating every key recursively.

    Parameters
    ----------
    cls:
        A (frozen) dataclass type; fields may be nested dataclasses, tuples, lists of
        dataclasses, enums, ``Literal`` strings, ``X | None``, bool/int/float/str.
    data:
        The parsed YAML value (``None`` is treated as an empty mapping).
    source:
        File name (or ``"--set"``) quoted in errors.
    path:
        Key path of ``data`` inside the document, for error messages.
    rules:
        Every key required, values supplied by the caller (:class:`Rules`).
    """
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise SchemaError(
            f"expected a mapping of {_type_name(cls)} fields, got {shown(data)}",
            source=source,
            key=path or None,
        )
    base = get_origin(cls) or cls
    supplied = rules.given.get(path, {})
    fields = {f.name: f for f in dataclasses.fields(base) if f.init and f.name not in supplied}
    hints = _resolved_hints(cls)
    for key in data:
        if key not in fields:
            allowed = ", ".join(sorted(fields))
            raise SchemaError(
                f"unknown key {shown(key)}{did_you_mean(str(key), fields)}; allowed keys are: "
                f"{allowed}",
                source=source,
                key=_join(path, str(key)),
            )
    values: dict[str, Any] = dict(supplied)
    for name, f in fields.items():
        key = _join(path, name)
        if name not in data:
            required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
            if required or rules.all_required:
                raise SchemaError(
                    f"is required ({_describe_field(f, hints[name])})", source=source, key=key
                )
            continue
        value = _convert_field(f, hints[name], data[name], source=source, path=key, rules=rules)
        _check_bounds(f, value, source=source, path=key)
        values[name] = value
    try:
        return base(**values)
    except SchemaError:  # a nested document's own error, already located
        raise
    except (ValueError, TypeError) as exc:  # cross-field checks in __post_init__
        raise SchemaError(str(exc), source=source, key=path or None) from None


def _resolved_hints(cls: Any) -> dict[str, Any]:
    """Field types of a dataclass, with type variables of a ``Generic[T]`` alias substituted."""
    base = get_origin(cls) or cls
    hints = typing.get_type_hints(base)
    params = getattr(base, "__parameters__", ())
    if params and get_args(cls):
        subst = dict(zip(params, get_args(cls), strict=True))
        hints = {k: subst.get(v, v) for k, v in hints.items()}
    return hints


def _is_dataclass_type(tp: Any) -> bool:
    return dataclasses.is_dataclass(get_origin(tp) or tp) and isinstance(get_origin(tp) or tp, type)


def _convert_field(
    f: dataclasses.Field[Any], tp: Any, value: Any, *, source: str, path: str, rules: Rules
) -> Any:
    md = f.metadata or {}
    if md.get("infinite") and isinstance(value, float) and math.isinf(value):
        return value
    max_items = md.get("max_items")
    if max_items is not None and isinstance(value, list | tuple) and len(value) > max_items:
        raise SchemaError(
            f"has {len(value)} entries, at most {max_items} are allowed", source=source, key=path
        )
    registry = md.get("registry")
    if registry is None:
        return _convert(tp, value, source=source, path=path, rules=rules)
    if value is None:
        return ()
    if not isinstance(value, list | tuple):
        raise SchemaError(
            f"got {shown(value)}, expected a list of entries each with a 'type' key "
            f"(one of: {', '.join(sorted(registry))})",
            source=source,
            key=path,
        )
    return tuple(
        tagged(registry, v, source=source, path=f"{path}[{i}]", rules=rules)
        for i, v in enumerate(value)
    )


def _convert(tp: Any, value: Any, *, source: str, path: str, rules: Rules) -> Any:
    origin = get_origin(tp)
    args = get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        errors = []
        for option in inner:
            try:
                return _convert(option, value, source=source, path=path, rules=rules)
            except SchemaError as exc:
                errors.append(exc)
        if len(inner) == 1:
            raise errors[0]
        raise SchemaError(
            f"got {shown(value)}, expected one of: {', '.join(_type_name(a) for a in inner)}",
            source=source,
            key=path,
        )
    if origin is Literal:
        if value in args:
            return value
        raise SchemaError(
            f"got {shown(value)}{did_you_mean(str(value), [str(a) for a in args])}; expected "
            f"one of: {', '.join(repr(a) for a in args)}",
            source=source,
            key=path,
        )
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise SchemaError(
                f"got {shown(value)}, expected {_type_name(tp)}", source=source, key=path
            )
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(
                _convert(args[0], v, source=source, path=f"{path}[{i}]", rules=rules)
                for i, v in enumerate(value)
            )
        if len(value) != len(args):
            raise SchemaError(
                f"got {len(value)} values {shown(value)}, expected exactly {len(args)}",
                source=source,
                key=path,
            )
        return tuple(
            _convert(a, v, source=source, path=f"{path}[{i}]", rules=rules)
            for i, (a, v) in enumerate(zip(args, value, strict=True))
        )
    if _is_dataclass_type(tp):
        return from_mapping(tp, value, source=source, path=path, rules=rules)
    if origin is dict:
        if not isinstance(value, Mapping):
            raise SchemaError(f"got {shown(value)}, expected a mapping", source=source, key=path)
        return dict(value)
    if isinstance(tp, type) and issubclass(tp, Enum):
        choices = [m.value for m in tp]
        if value in choices:
            return tp(value)
        raise SchemaError(
            f"got {shown(value)}{did_you_mean(str(value), [str(c) for c in choices])}; "
            f"expected one of: {', '.join(repr(c) for c in choices)}",
            source=source,
            key=path,
        )
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise SchemaError(f"got {shown(value)}, expected true or false", source=source, key=path)
    if tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise SchemaError(f"got {shown(value)}, expected an integer", source=source, key=path)
    if tp is float:
        if isinstance(value, int | float) and not isinstance(value, bool):
            number = float(value)
            if not math.isfinite(number):
                raise SchemaError(
                    f"got {shown(value)}, expected a finite number", source=source, key=path
                )
            return number
        raise SchemaError(f"got {shown(value)}, expected a number", source=source, key=path)
    if tp is str:
        if isinstance(value, str) and len(value) <= MAX_TEXT:
            return value
        if isinstance(value, str):
            raise SchemaError(
                f"is {len(value)} characters long, at most {MAX_TEXT} are allowed",
                source=source,
                key=path,
            )
        raise SchemaError(f"got {shown(value)}, expected a string", source=source, key=path)
    if tp is Any:
        return value
    raise TypeError(f"schema type {tp!r} at {path} is not supported")  # programming error


def _check_bounds(f: dataclasses.Field[Any], value: Any, *, source: str, path: str) -> None:
    md = f.metadata
    if md and isinstance(value, str):
        if md.get("name"):
            check_name(value, source=source, key=path)
        if md.get("path"):
            check_path_text(value, source=source, key=path)
    if not md or not isinstance(value, int | float) or isinstance(value, bool):
        return
    unit = f" {md['unit']}" if md.get("unit") else ""
    checks = (
        ("gt", lambda v, b: v > b, "greater than"),
        ("ge", lambda v, b: v >= b, "at least"),
        ("lt", lambda v, b: v < b, "less than"),
        ("le", lambda v, b: v <= b, "at most"),
    )
    for name, ok, words in checks:
        bound = md.get(name)
        if bound is not None and not ok(value, bound):
            raise SchemaError(
                f"got {shown(value)}, expected a value {words} {bound}{unit}"
                f"{_range_text(md, unit)}",
                source=source,
                key=path,
            )


def _range_text(md: Mapping[str, Any], unit: str) -> str:
    lo = md.get("gt") if md.get("gt") is not None else md.get("ge")
    hi = md.get("lt") if md.get("lt") is not None else md.get("le")
    if lo is not None and hi is not None:
        return f" (allowed range {lo} to {hi}{unit})"
    return ""


def describe(cls: type) -> dict[str, str]:
    """One line per field of ``cls``: type, unit and bounds (used by ``--help`` texts)."""
    hints = _resolved_hints(cls)
    base = get_origin(cls) or cls
    return {f.name: _describe_field(f, hints[f.name]) for f in dataclasses.fields(base) if f.init}


def _describe_field(f: dataclasses.Field[Any], tp: Any) -> str:
    text = _type_name(tp)
    unit = f.metadata.get("unit") if f.metadata else ""
    return f"{text} in {unit}" if unit else text


def _type_name(tp: Any) -> str:
    origin = get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in get_args(tp))
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list, each {_type_name(args[0])}"
        if args and len(set(args)) == 1:
            return f"a list of {len(args)}, each {_type_name(args[0])}"
        return f"a list of {len(args)}" if args else "a list"
    if _is_dataclass_type(tp):
        return f"a '{(get_origin(tp) or tp).__name__}' mapping"
    if isinstance(tp, type) and issubclass(tp, Enum):
        return "one of " + ", ".join(repr(m.value) for m in tp)
    names = {float: "a number", int: "an integer", bool: "true/false", str: "a string"}
    return names.get(tp, "null" if tp is type(None) else getattr(tp, "__name__", str(tp)))


def shown(value: Any) -> str:
    """``repr(value)`` cut to 60 characters, as messages quote a bad value."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def tagged(
    registry: Mapping[str, type[T]],
    data: Any,
    *,
    source: str,
    path: str,
    tag: str = "type",
    rules: Rules = _DEFAULT_RULES,
) -> T:
    """Build one of several dataclasses chosen by the value of key ``tag`` in ``data``."""
    if not isinstance(data, Mapping):
        raise SchemaError(
            f"expected a mapping with a '{tag}' key, got {shown(data)}", source=source, key=path
        )
    if tag not in data:
        raise SchemaError(
            f"needs a '{tag}' key, one of: {', '.join(sorted(registry))}", source=source, key=path
        )
    kind = data[tag]
    if not isinstance(kind, str) or kind not in registry:
        raise SchemaError(
            f"unknown {tag} {shown(kind)}{did_you_mean(str(kind), registry)}; expected one of: "
            f"{', '.join(sorted(registry))}",
            source=source,
            key=_join(path, tag),
        )
    body = {k: v for k, v in data.items() if k != tag}
    return from_mapping(registry[kind], body, source=source, path=path, rules=rules)
