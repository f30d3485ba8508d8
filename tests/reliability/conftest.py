"""Hypothesis profiles of the fuzzers, and a pristine run folder the damage tests copy.

``ci`` (the default) is derandomised with a fixed example budget and no example database,
so a run is repeatable and a stored example can never make the suite fail forever.
``QUADSIM_FUZZ=nightly`` selects a randomised profile with 20x the examples, for a longer
hunt (its failures print the ``@reproduce_failure`` blob to pin them down).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

_COMMON = {
    "deadline": None,
    "database": None,
    "suppress_health_check": [
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.function_scoped_fixture,
    ],
}
settings.register_profile("ci", derandomize=True, max_examples=30, **_COMMON)
settings.register_profile(
    "nightly", derandomize=False, max_examples=600, print_blob=True, **_COMMON
)
settings.load_profile(os.environ.get("QUADSIM_FUZZ", "ci"))


@pytest.fixture(scope="session")
def pristine_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete run folder of a short hover (tests copy it before damaging it)."""
    from quadsim.cli.main import main

    out = tmp_path_factory.mktemp("pristine") / "run"
    assert main(["scenario", "hover", "--duration", "0.05", "--quiet", "--out", str(out)]) == 0
    return out


@pytest.fixture(autouse=True)
def _signal_handlers() -> Iterator[None]:
    """Each test's signal handlers put back afterwards (a command that saw a signal leaves
    them ignored, as a process about to exit should)."""
    import signal

    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    yield
    for s, handler in saved.items():
        signal.signal(s, handler)
