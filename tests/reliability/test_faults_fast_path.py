"""Faults on the single run's compiled path.

Two independent checks:

* **Kernels against the definitions.** :mod:`quadsim.physics.fault_kernels` on packed rows
  gives, period after period, what the scalar definitions
  (:func:`quadsim.physics.faults.apply_sensor_faults` and
  :func:`quadsim.physics.faults.apply_actuator_faults`) give on the same inputs, to 1e-12.
* **Compiled path against Python path.** A faulted run takes the compiled path
  (:attr:`quadsim.sim.loop.Loop.compiled_path`, and the plant's ``run_periods`` is called),
  and its telemetry, status and lift-off equal, bit for bit, the same run stepped period
  by period from Python (the same cascade behind a plain ``StepController``, which the
  compiled path does not take).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from controllers.interface import Measurement
from quadsim.config.scenario import Scenario, load_scenario
from quadsim.config.schema import load_yaml
from quadsim.physics.faults import (
    FaultBank,
    FaultState,
    RotorLoss,
    RotorStuck,
    SensorBias,
    SensorDropout,
    apply_actuator_faults,
    apply_sensor_faults,
)
from quadsim.resources import scenarios_dir
from quadsim.sim.controller_factory import build_scenario_step_controller
from quadsim.sim.loop import Loop
from quadsim.sim.plant import Plant
from quadsim.sim.result import RunResult

FAULTS = (
    RotorStuck(rotor=2, start=0.03),
    RotorLoss(rotor=1, start=0.01, end=0.08, fraction=0.4),
    RotorLoss(rotor=2, start=0.0, fraction=0.5),
    SensorDropout(start=0.02, end=0.05, channels=("velocity", "rates")),
    SensorBias(start=0.0, attitude_deg=(0.5, -0.5, 179.0), position=(0.1, 0.0, -0.2)),
    SensorBias(start=0.04, end=0.06, position=(0.0, 0.3, 0.0)),
    SensorDropout(start=0.07, end=None, channels=("position",)),
)


def _row(m: Measurement) -> np.ndarray:
    return np.concatenate([m.position, m.velocity, m.euler, m.euler_rates, m.body_rates])


@pytest.mark.parametrize("limits", [(0.0, 9.8), (-np.inf, np.inf)])
def test_kernels_equal_the_scalar_definitions_period_after_period(limits) -> None:
    rng = np.random.default_rng(3)
    worlds = [FAULTS, (), FAULTS[3:5]]  # a world without faults passes through
    bank = FaultBank(worlds, [limits] * 3, np.array([3, 0, 2, 1]))
    states = [FaultState(thrust_limits=limits) for _ in worlds]
    actuator_force = np.zeros((3, 4))
    for k in range(100):
        t = 0.001 * k
        measured = rng.normal(size=(3, 15))
        measured[:, 6:9] = rng.uniform(-3.0, 3.0, size=(3, 3))
        command = rng.uniform(-2.0, 14.0, size=(3, 4))
        actuator_force[:] = rng.uniform(0.0, 9.8, size=(3, 4))
        want_meas, want_forces = measured.copy(), command.copy()
        for i, faults in enumerate(worlds):
            if not faults:
                continue
            m = Measurement(*(measured[i, a:b].copy() for a, b in _SLICES))
            want_meas[i] = _row(apply_sensor_faults(faults, t, m, states[i]))
            produced = actuator_force[i, [3, 0, 2, 1]]
            want_forces[i] = apply_actuator_faults(
                faults, t, command[i], states[i], produced=produced
            )
        bank.sense(t, measured)
        forces = bank.actuate(t, command, actuator_force)
        np.testing.assert_allclose(measured, want_meas, rtol=0.0, atol=1e-12, err_msg=f"{k}")
        np.testing.assert_allclose(forces, want_forces, rtol=0.0, atol=1e-12, err_msg=f"{k}")


_SLICES = ((0, 3), (3, 6), (6, 9), (9, 12), (12, 15))

HOVER = load_yaml(scenarios_dir() / "hover.yaml")


def _hover(faults: list[dict[str, Any]], **vehicle: Any) -> Scenario:
    doc = copy.deepcopy(HOVER)
    doc["duration"] = 0.6
    doc["faults"] = faults
    doc["vehicle"].update(vehicle)
    doc["reference"]["x"] = [{"type": "step", "time": 0.1, "value": 0.3}]
    return load_scenario(doc)[0]


class _Stepped:
    """The scenario's compiled cascade behind a plain ``StepController`` (not the cascade
    itself), so the loop steps every period from Python."""

    def __init__(self, inner: Any):
        self.inner = inner
        self.dt, self.n_worlds = inner.dt, inner.n_worlds
        self.internal_names = inner.internal_names
        self.internals_view = inner.internals_view

    def reset(self, measurement: Any, reference: Any) -> None:
        self.inner.reset(measurement, reference)

    def step(self, t: float, meas: np.ndarray, ref: np.ndarray) -> np.ndarray:
        return self.inner.step(t, meas, ref)

    def internals(self) -> np.ndarray:
        return self.inner.internals()


def _fly(scenario: Scenario, compiled: bool, monkeypatch: pytest.MonkeyPatch) -> RunResult:
    controller = build_scenario_step_controller([scenario])
    loop = Loop([scenario], controller if compiled else _Stepped(controller))
    assert loop.compiled_path is compiled
    calls = []
    original = Plant.run_periods

    def counted(self: Plant, *args: Any, **kwargs: Any) -> tuple[int, int]:
        calls.append(args[0])
        return original(self, *args, **kwargs)

    with monkeypatch.context() as m:
        m.setattr(Plant, "run_periods", counted)
        result = loop.run()[0]
    assert bool(calls) is compiled  # the compiled path really ran (or really did not)
    return result


CASES = {
    "loss-ideal": _hover([{"type": "rotor_loss", "rotor": 1, "start": 0.2, "fraction": 0.25}]),
    "stuck-lagged": _hover(
        [{"type": "rotor_stuck", "rotor": 2, "start": 0.15, "end": 0.4}],
        actuators="realistic",
        motor_time_constant=0.02,
    ),
    "stuck-from-zero-then-loss": _hover(
        [
            {"type": "rotor_stuck", "rotor": 3, "start": 0.0, "end": 0.05},
            {"type": "rotor_loss", "rotor": 3, "start": 0.02, "fraction": 0.3},
        ],
        actuators="realistic",
    ),
    "total-failure": _hover(
        [{"type": "rotor_loss", "rotor": 1, "start": 0.05}], actuators="realistic"
    ),
    "dropout-bias": _hover(
        [
            {
                "type": "sensor_bias",
                "start": 0.1,
                "position": [0.05, 0, 0],
                "attitude_deg": [1, 0, 2],
            },
            {"type": "sensor_dropout", "start": 0.0, "end": 0.2, "channels": ["attitude"]},
            {
                "type": "sensor_dropout",
                "start": 0.3,
                "end": 0.35,
                "channels": ["position", "rates"],
            },
        ]
    ),
    "deck-noise-every-fault": load_scenario(
        "tilted_deck",
        overrides=[
            "duration=1.3",
            "sensors.position_std=0.002",
            "faults=[{type: rotor_loss, rotor: 4, start: 0.7, fraction: 0.2},"
            " {type: rotor_stuck, rotor: 1, start: 1.0, end: 1.1},"
            " {type: sensor_bias, start: 0.2, attitude_deg: [0, 1, 0]},"
            " {type: sensor_dropout, start: 0.4, end: 0.45, channels: [velocity]}]",
        ],
    )[0],
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_faulted_run_is_the_same_on_the_compiled_and_the_python_path(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = CASES[name]
    fast = _fly(scenario, True, monkeypatch)
    slow = _fly(scenario, False, monkeypatch)
    assert (fast.status, fast.reason, fast.end_time) == (slow.status, slow.reason, slow.end_time)
    assert (fast.liftoff_time, fast.recontacts) == (slow.liftoff_time, slow.recontacts)
    a, b = fast.telemetry.trimmed(), slow.telemetry.trimmed()
    assert a.keys() == b.keys() and fast.telemetry.rows == slow.telemetry.rows
    for column in a:
        np.testing.assert_array_equal(a[column], b[column], err_msg=column)
    # premise: the faults act (forces that are not the commands, a measurement that is
    # not the truth)
    actuator = any(isinstance(f, RotorLoss | RotorStuck) for f in scenario.faults)
    sensor = any(isinstance(f, SensorBias | SensorDropout) for f in scenario.faults)
    assert actuator or sensor
    if actuator:
        assert np.max(np.abs(a["rotor_force"] - a["rotor_command"])) > 0.1
    if sensor:
        assert np.max(np.abs(a["measured_euler"] - a["euler"])) > 1e-3
