"""The one finiteness check every settings dataclass runs first in ``__post_init__``."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

__all__ = ["INFINITE_ALLOWED", "check_finite"]

INFINITE_ALLOWED = frozenset({"u_min", "u_max"})
"""Fields documented to take +-inf (an output limit that is off); NaN is refused in them."""


def _bad(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, int | float):
        return not math.isfinite(value)
    if isinstance(value, tuple | list):
        return any(_bad(v) for v in value)
    return False


def check_finite(settings: Any, unused: tuple[str, ...] = ()) -> None:
    """``ValueError`` naming the first number field of the dataclass ``settings`` (a tuple's
    items included) that is NaN or infinite; :data:`INFINITE_ALLOWED` may be +-inf, the
    fields ``unused`` (by the settings as given, e.g. a switched-off filter's) anything."""
    for field in dataclasses.fields(settings):
        if field.name in unused:
            continue
        value = getattr(settings, field.name)
        if field.name in INFINITE_ALLOWED:
            if isinstance(value, float) and math.isnan(value):
                raise ValueError(f"{type(settings).__name__}: {field.name} is NaN")
            continue
        if _bad(value):
            raise ValueError(
                f"{type(settings).__name__}: {field.name} must be finite, got {value!r}"
            )
