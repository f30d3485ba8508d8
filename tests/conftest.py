"""Suite-wide set-up: the compiled kernels are in their cache before the first test runs,
and a constant-thrust test controller.

The suite runs in parallel (pytest-xdist, ``docs/development.md``): every worker is a fresh
process that loads the numba kernels from their cache or compiles them. numba writes each
cache file atomically (a temporary file, then ``os.replace``; ``numba.core.caching``) and
compiles afresh when an index names a data file that is not there yet, so concurrent first
compiles cannot corrupt the cache. They would still compile the same kernels once per
worker, on a fresh clone about a minute each, while tests that start ``quadsim``
subprocesses (with their own timeouts) would compile them once more. So each group of
kernels (:data:`_WARM_UP`) is compiled under an exclusive lock beside the cache: the first
process to take it compiles, the others wait and then load from the cache. Two workers
start on different groups (the controller kernel, the batch physics kernels), which do not
depend on each other, so a fresh clone compiles them side by side.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Callable, Sequence

import numpy as np
import pytest

from controllers.kernel.jit import CACHE_DIR
from controllers.vehicle import VehicleParams


class ConstantThrust:
    """A controller holding each rotor at a fixed multiple of the hover thrust."""

    dt = 1e-3
    internal_names = ()

    def __init__(self, factors: Sequence[float]):
        self._forces = VehicleParams().hover_thrust * np.asarray(factors, dtype=float)

    def reset(self, measurement, reference) -> None:
        pass

    def update(self, t, measurement, reference) -> np.ndarray:
        return self._forces.copy()

    def internals(self) -> np.ndarray:
        return np.zeros(0)


@pytest.fixture(scope="session")
def constant_thrust() -> type[ConstantThrust]:
    """The :class:`ConstantThrust` class (``constant_thrust([1.02] * 4)``)."""
    return ConstantThrust


def _scenario():
    from quadsim.config.scenario import load_scenario

    return load_scenario("tilted_deck", overrides=["duration=0.01"])[0]


def _controller_kernel() -> None:
    from controllers.kernel.compiled import ensure_compiled

    ensure_compiled()


def _batch_physics() -> None:
    """The physics kernels of a batch, flown by Python controllers (no controller kernel)."""
    from quadsim.sim.run import run

    run([_scenario()] * 2, [ConstantThrust([1.0] * 4) for _ in range(2)])


def _compiled_loops() -> None:
    """A single world's compiled loop, and a batch recording compact (float32) telemetry."""
    import quadsim
    from quadsim.sim.run import run

    run([_scenario()])
    quadsim.run_many("tilted_deck", seeds=[0, 1], duration=0.01, progress=False)


_WARM_UP: tuple[tuple[str, Callable[[], None]], ...] = (
    ("controller", _controller_kernel),
    ("physics", _batch_physics),
    ("loops", _compiled_loops),  # calls both groups above: compiled after them
)
"""Groups of kernels a run calls, each compiled under its own lock."""


def _warm_up_order(worker: str) -> list[tuple[str, Callable[[], None]]]:
    """Odd-numbered xdist workers (``gw1``, ``gw3``, ...) start on the second group."""
    first, second, *rest = _WARM_UP
    odd = worker[2:].isdigit() and int(worker[2:]) % 2 == 1
    return [second, first, *rest] if odd else [first, second, *rest]


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """Every kernel group, loaded or compiled by one process at a time (module docstring)."""
    CACHE_DIR.parent.mkdir(parents=True, exist_ok=True)
    for name, warm in _warm_up_order(os.environ.get("PYTEST_XDIST_WORKER", "gw0")):
        with open(CACHE_DIR.parent / f"compile-{name}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                warm()
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
