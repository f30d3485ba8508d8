"""Reading the simulator's YAML documents: safe parsing and the strict converter.

The converter itself is :mod:`controllers.schema` (the one for parameter sets, scenarios
and sweep specs alike): :func:`from_mapping` and :func:`tagged` here call it and raise its
errors as :class:`quadsim.errors.ConfigError` (exit status 2). This module adds what only
files need: bounded, alias-free YAML parsing (:func:`load_yaml`, :func:`parse_yaml`) and the
one-line descriptions of a folder of documents (:func:`describe_folder`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

import yaml

from controllers import schema as _schema
from controllers.schema import (
    MAX_NAME,
    MAX_NESTING,
    MAX_TEXT,
    NAME_MAX_BYTES,
    NAME_PATTERN,
    PATH_MAX_BYTES,
    Rules,
    SchemaError,
    describe,
    meta,
    shown,
)
from quadsim.errors import ConfigError

__all__ = [
    "MAX_NAME",
    "MAX_NESTING",
    "MAX_TEXT",
    "NAME_MAX_BYTES",
    "NAME_PATTERN",
    "PATH_MAX_BYTES",
    "Rules",
    "check_name",
    "check_nesting",
    "check_path_text",
    "describe",
    "describe_folder",
    "from_mapping",
    "load_yaml",
    "meta",
    "parse_yaml",
    "tagged",
]

P = ParamSpec("P")
R = TypeVar("R")

MAX_DOCUMENT_BYTES = 1_000_000
"""Scenario and parameter files larger than this are refused before parsing."""


def _config_errors(function: Callable[P, R]) -> Callable[P, R]:
    """``function`` of :mod:`controllers.schema` raising its SchemaError as ConfigError."""

    @functools.wraps(function)
    def call(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            return function(*args, **kwargs)
        except SchemaError as exc:
            raise ConfigError(exc.detail, source=exc.source, key=exc.key) from None

    return call


from_mapping = _config_errors(_schema.from_mapping)
tagged = _config_errors(_schema.tagged)
check_name = _config_errors(_schema.check_name)
check_nesting = _config_errors(_schema.check_nesting)
check_path_text = _config_errors(_schema.check_path_text)


def load_yaml(path: Path) -> Any:
    """Read a YAML file safely (no tags, no object construction), bounded in size."""
    source = str(path)
    check_path_text(source, source="command line")
    if not path.exists():
        raise ConfigError("file not found; check the path or run 'quadsim list'", source=source)
    if not path.is_file():
        raise ConfigError("is not a regular file", source=source)
    try:
        size = path.stat().st_size
        if size > MAX_DOCUMENT_BYTES:
            raise ConfigError(
                f"is {size} bytes; scenario and parameter files are limited to "
                f"{MAX_DOCUMENT_BYTES} bytes",
                source=source,
            )
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot be read ({exc})", source=source) from None
    return parse_yaml(text, source=source)


def describe_folder(folder: Path) -> dict[str, str]:
    """``{stem: one-line description}`` of the ``*.yaml`` documents in ``folder``, sorted."""
    out = {}
    for path in sorted(folder.glob("*.yaml")):
        doc = load_yaml(path)
        text = doc.get("description", "") if isinstance(doc, dict) else ""
        out[path.stem] = " ".join(str(text).split())
    return out


def parse_yaml(text: str, *, source: str) -> Any:
    """Parse YAML text with ``yaml.safe_load``; aliases are refused (no billion laughs)."""
    try:
        loader = _NoAliasLoader(text)
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"is not valid YAML{where}: {problem}", source=source) from None


class _NoAliasLoader(yaml.SafeLoader):
    """SafeLoader that refuses anchors/aliases (which no quadsim document needs), nesting
    deeper than :data:`MAX_NESTING` and a key given twice in one mapping."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:  # type: ignore[override]
        event = self.peek_event()
        if self.check_event(yaml.AliasEvent):
            raise yaml.composer.ComposerError(
                None, None, "YAML aliases (*name) are not allowed", event.start_mark
            )
        if self._depth >= MAX_NESTING:
            raise yaml.composer.ComposerError(
                None, None, f"nested deeper than {MAX_NESTING} levels", event.start_mark
            )
        self._depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:  # type: ignore[override]
        first: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            if not isinstance(key, Hashable):
                continue  # SafeLoader's own "unhashable key" error follows
            if key in first:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"duplicate key {shown(key)} (lines {first[key]} and {line}); give each "
                    "key once",
                    key_node.start_mark,
                )
            first[key] = line
        return super().construct_mapping(node, deep=deep)
