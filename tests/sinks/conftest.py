"""Shared test doubles of the sink tests."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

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


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    """The folder of a finished 0.3 s hover at 1.05 x the hover thrust (no deck)."""
    from quadsim.config.scenario import load_scenario
    from quadsim.sim.run import run_one
    from quadsim.sinks.outputs import write_run

    document = {"name": "render_test", "duration": 0.3, "controller": {"rate": 1000.0}}
    scenario, document = load_scenario(document)
    write_run(run_one(scenario, ConstantThrust([1.05] * 4)), document, tmp_path)
    return tmp_path
