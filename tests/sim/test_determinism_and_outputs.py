"""A run is a function of its scenario and seed; every packaged scenario steps cleanly."""

from __future__ import annotations

import importlib.metadata
import json
from pathlib import Path

import numpy as np
import pytest

from quadsim.cli.main import main
from quadsim.config.scenario import load_scenario
from quadsim.physics.from_scenario import scenario_world
from quadsim.resources import scenarios_dir
from quadsim.sim.controller_factory import build_scenario_controller
from quadsim.sim.run import run_one
from quadsim.sim.telemetry import COLUMNS, Telemetry

NOISY = [
    "duration=1.5",
    "sensors={position_std: 0.001, attitude_std_deg: 0.05}",
    "disturbances=[{type: white_noise, std: [1, 1, 1, 0.1, 0.1, 0.1], bandwidth_hz: 20}]",
]


def _telemetry(seed: int) -> Telemetry:
    scenario, _ = load_scenario("tilted_deck", overrides=[*NOISY, f"seed={seed}"])
    return run_one(scenario, build_scenario_controller(scenario)).telemetry


def test_same_seed_same_telemetry_different_seed_different_noise() -> None:
    a, b, c = _telemetry(3), _telemetry(3), _telemetry(4)
    for name in (*COLUMNS, "internals"):
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert not np.array_equal(a["measured_position"], c["measured_position"])
    assert not np.array_equal(a["disturbance_force"], c["disturbance_force"])
    # premise: the noise is really there
    assert np.std(a["measured_position"] - a["position"]) > 5e-4


@pytest.mark.parametrize("path", sorted(scenarios_dir().glob("*.yaml")), ids=lambda p: p.stem)
def test_every_scenario_steps_one_second_of_random_commands_without_warnings(path: Path) -> None:
    """As MuJoCo Menagerie's model test: compile, step 1 s under seeded noise, no warning."""
    scenario, _ = load_scenario(str(path))
    world = scenario_world(scenario)
    rng = np.random.default_rng(0)
    hover = 2.0 * 9.8 / 4.0
    steps = round(1.0 / scenario.physics.timestep)
    for _ in range(steps):
        world.set_rotor_forces(hover * (1.0 + 0.2 * rng.standard_normal(4)).clip(0.0))
        world.step(1)
    assert world.warnings() == {}
    assert np.all(np.isfinite(world.data.qpos))


def test_cli_run_writes_telemetry_and_metadata(tmp_path: Path, capsys) -> None:
    code = main(["scenario", "tilted_deck", "--duration", "2", "--out", str(tmp_path), "--quiet"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "status     ok" in out and str(tmp_path) in out
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["summary"]["status"] == "ok" and meta["seed"] == 0
    assert meta["versions"]["mujoco"] == importlib.metadata.version("mujoco")
    assert meta["document"]["name"] == "tilted_deck"
    tel = Telemetry.load(tmp_path / "telemetry.npz")
    assert tel.rows == 2000 and tel["time"][-1] == pytest.approx(1.999)
    assert "z.z3" in tel.internal_names
    assert not list(tmp_path.glob("*.partial")), "no half-written files left behind"
