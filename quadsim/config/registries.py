"""The registries of tagged scenario entries, looked up without importing their packages.

A scenario's ``disturbances:`` and ``faults:`` lists hold entries whose ``type:`` picks a
dataclass from a registry owned by the package that simulates them
(``quadsim.disturbances.DISTURBANCES``, ``quadsim.physics.faults.FAULTS``). The schema
layer must not import those packages (the fault kernels load numba), so it holds each
registry as a :class:`EntryRegistry`: a read-only mapping that imports the owning module
the first time an entry of that kind is looked up. A scenario without faults therefore
never loads the fault kernels, and ``import quadsim.config`` loads neither.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from types import ModuleType

__all__ = ["DISTURBANCES", "FAULTS", "EntryRegistry"]


class EntryRegistry(Mapping[str, type]):
    """The mapping ``module.attribute`` (type name -> entry class), imported on first use.

    Entries registered later in the owning mapping (``quadsim.register_disturbance``)
    are seen here too, since every lookup reads the owner's dict.
    """

    def __init__(self, module: str, attribute: str):
        self._module = module
        self._attribute = attribute

    def module(self) -> ModuleType:
        """The owning module (imported now if it is not yet)."""
        return importlib.import_module(self._module)

    def _entries(self) -> Mapping[str, type]:
        return getattr(self.module(), self._attribute)

    def __getitem__(self, name: str) -> type:
        return self._entries()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries())

    def __len__(self) -> int:
        return len(self._entries())

    def __repr__(self) -> str:
        return f"EntryRegistry({self._module}.{self._attribute})"


DISTURBANCES = EntryRegistry("quadsim.disturbances", "DISTURBANCES")
"""Disturbance types by ``type:`` name (owned by :mod:`quadsim.disturbances`)."""

FAULTS = EntryRegistry("quadsim.physics.faults", "FAULTS")
"""Fault types by ``type:`` name (owned by :mod:`quadsim.physics.faults`)."""
