"""Domain randomisation: scenario keys drawn per episode (scenario entry ``randomize:``).

The entry mirrors the scenario's own nesting down to numeric keys, each given a
distribution::

    randomize:
      vehicle:
        mass_scale: {uniform: [0.8, 1.2]}
        inertia_scale: {normal: {mean: 1.0, std: 0.05}}   # each of the three drawn
      sensors:
        position_std: {uniform: [0.0, 0.02]}
      disturbances:
        0: {speed: {uniform: [0.0, 4.0]}}                 # entry 0 of the list
      deck:
        roll_deg: {uniform: [-5.0, 5.0]}

so ``--set randomize.vehicle.mass_scale.uniform=[0.8,1.2]`` works as for any key. A key
must name a float (or a tuple of floats, each element drawn) of the scenario; a uniform
range must lie inside the key's allowed range, a normal draw is clipped into it.
:func:`draw` returns the scenario with one draw applied and the values drawn, in a fixed
order (sorted keys) from the generator it is given, so one seed gives one draw.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadsim.config.schema import from_mapping, meta
from quadsim.errors import ConfigError

__all__ = ["DistributionSpec", "NormalSpec", "draw", "flatten", "parse"]


@dataclass(frozen=True)
class NormalSpec:
    """``normal: {mean, std}``."""

    mean: float = 0.0
    std: float = field(default=1.0, metadata=meta("", ge=0.0))


@dataclass(frozen=True)
class DistributionSpec:
    """One key's distribution: exactly one of ``uniform: [low, high]`` and ``normal``."""

    uniform: tuple[float, float] | None = None
    normal: NormalSpec | None = None

    def __post_init__(self) -> None:
        if (self.uniform is None) == (self.normal is None):
            raise ValueError("give exactly one of 'uniform: [low, high]' and 'normal: {mean, std}'")
        if self.uniform is not None and not self.uniform[0] <= self.uniform[1]:
            raise ValueError(f"'uniform' needs low <= high, got {list(self.uniform)}")

    def sample(self, rng: np.random.Generator, size: int | None = None) -> Any:
        """One draw (``size`` None) or ``size`` draws from ``rng``."""
        if self.uniform is not None:
            return rng.uniform(self.uniform[0], self.uniform[1], size)
        return rng.normal(self.normal.mean, self.normal.std, size)


_LEAF = ("uniform", "normal")


def flatten(entry: dict[str, Any] | None, prefix: str = "") -> dict[str, dict[str, Any]]:
    """The nested ``randomize`` mapping as ``{dotted key path: distribution mapping}``."""
    out: dict[str, dict[str, Any]] = {}
    for key, value in (entry or {}).items():
        path = f"{prefix}{key}"
        if not isinstance(value, dict) or not value:
            raise ConfigError(
                f"expected a mapping (a distribution or more keys), got {value!r:.60}",
                key=f"randomize.{path}",
            )
        if set(value) & set(_LEAF):
            out[path] = value
        else:
            out.update(flatten(value, path + "."))
    return out


def _field(node: Any, part: str, path: str) -> tuple[Any, dataclasses.Field | None]:
    """The child ``part`` of ``node`` (a dataclass field or a tuple index) and its field."""
    if dataclasses.is_dataclass(node) and not isinstance(node, type) and part[:1] != "_":
        for f in dataclasses.fields(node):
            if f.name == part:
                return getattr(node, f.name), f
    elif isinstance(node, tuple) and part.isdigit() and int(part) < len(node):
        return node[int(part)], None
    raise ConfigError(f"'{path}' is not a key of this scenario", key=f"randomize.{path}")


def _bounds(f: dataclasses.Field | None) -> tuple[float, float, bool, bool]:
    """(low, high, low open, high open) of a field's allowed range."""
    m = {} if f is None else f.metadata
    lo, lo_open = (m["gt"], True) if m.get("gt") is not None else (m.get("ge"), False)
    hi, hi_open = (m["lt"], True) if m.get("lt") is not None else (m.get("le"), False)
    return (-math.inf if lo is None else lo), (math.inf if hi is None else hi), lo_open, hi_open


def _is_float(value: Any) -> bool:
    return isinstance(value, float) or (isinstance(value, int) and not isinstance(value, bool))


def parse(scenario: Any, entry: dict[str, Any] | None) -> dict[str, tuple[DistributionSpec, Any]]:
    """Check ``entry`` against ``scenario``: ``{key path: (distribution, bounds)}``, sorted.

    Raises ConfigError for a key that is not a float (or tuple of floats) of the
    scenario, a malformed distribution, or a uniform range outside the key's range.
    """
    parsed = {}
    for path, value in sorted(flatten(entry).items()):
        dist = from_mapping(DistributionSpec, value, source=f"randomize.{path}")
        node, f = scenario, None
        for part in path.split("."):
            parent_field = f
            node, f = _field(node, part, path)
            if f is None:
                f = parent_field  # a tuple element has its tuple's range
        elements = node if isinstance(node, tuple) else (node,)
        if not elements or not all(_is_float(v) for v in elements):
            raise ConfigError(
                f"'{path}' is {node!r:.60}, not a number: only numeric keys are drawn",
                key=f"randomize.{path}",
            )
        bounds = _bounds(f)
        if dist.uniform is not None:
            lo, hi, lo_open, hi_open = bounds
            a, b = dist.uniform
            if a < lo or (lo_open and a <= lo) or b > hi or (hi_open and b >= hi):
                raise ConfigError(
                    f"uniform {list(dist.uniform)} leaves the allowed range of '{path}' "
                    f"({'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'})",
                    key=f"randomize.{path}",
                )
        parsed[path] = (dist, bounds)
    return parsed


def _clip(x: float, bounds: tuple[float, float, bool, bool]) -> float:
    lo, hi, lo_open, hi_open = bounds
    lo = math.nextafter(lo, math.inf) if lo_open else lo
    hi = math.nextafter(hi, -math.inf) if hi_open else hi
    return float(min(max(x, lo), hi))


def _replace(node: Any, parts: list[str], value: Any) -> Any:
    """``node`` with the key ``parts`` set to ``value`` (dataclasses and tuples rebuilt)."""
    if not parts:
        return value
    head, rest = parts[0], parts[1:]
    if isinstance(node, tuple):
        i = int(head)
        return (*node[:i], _replace(node[i], rest, value), *node[i + 1 :])
    return dataclasses.replace(node, **{head: _replace(getattr(node, head), rest, value)})


def draw(scenario: Any, entry: dict[str, Any] | None, rng: np.random.Generator) -> tuple[Any, dict]:
    """``scenario`` with every key of ``entry`` drawn from ``rng`` (sorted key order; a tuple
    key one draw per element), and ``{key path: value drawn}`` (a tuple's elements as
    ``path.0``, ``path.1``, ...)."""
    drawn: dict[str, Any] = {}
    for path, (dist, bounds) in parse(scenario, entry).items():
        parts = path.split(".")
        current = scenario
        for part in parts:
            current = current[int(part)] if isinstance(current, tuple) else getattr(current, part)
        if isinstance(current, tuple):
            value: Any = tuple(_clip(x, bounds) for x in dist.sample(rng, len(current)))
        else:
            value = _clip(dist.sample(rng), bounds)
        try:
            scenario = _replace(scenario, parts, value)
        except ValueError as exc:
            raise ConfigError(f"the draw {value!r} of '{path}': {exc}", key="randomize") from None
        if isinstance(value, tuple):
            drawn.update({f"{path}.{i}": x for i, x in enumerate(value)})
        else:
            drawn[path] = value
    return scenario, drawn
