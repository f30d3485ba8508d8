"""Suite-wide set-up: the compiled kernels are in their cache before the first test runs.

The suite runs in parallel (pytest-xdist, ``docs/development.md``): every worker is a fresh
process that loads the numba kernels from their cache or compiles them. numba writes each
cache file atomically (a temporary file, then ``os.replace``; ``numba.core.caching``) and
compiles afresh when an index names a data file that is not there yet, so concurrent first
compiles cannot corrupt the cache. They would still compile the same kernels once per
worker, on a fresh clone about a minute each, while tests that start ``quadsim``
subprocesses (with their own timeouts) compile a third time. So the first worker to take
an exclusive lock beside the cache compiles the kernels, and the others wait on the lock
and then load them from the cache.
"""

from __future__ import annotations

import fcntl

import pytest

from controllers.kernel.jit import CACHE_DIR


def _warm_kernels() -> None:
    """Compile (or load) what every run calls: the controller kernel, the single world's
    compiled loop and the physics kernels of a batch."""
    from controllers.kernel.compiled import ensure_compiled
    from quadsim.config.scenario import load_scenario
    from quadsim.sim.run import run

    ensure_compiled()
    one = load_scenario("tilted_deck", overrides=["duration=0.01"])[0]
    run([one])
    run([one, one])


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """The kernels, loaded or compiled by one process at a time (module docstring)."""
    CACHE_DIR.parent.mkdir(parents=True, exist_ok=True)
    with open(CACHE_DIR.parent / "compile.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            _warm_kernels()
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
