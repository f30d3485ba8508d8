"""The one loop (N = 1, one MjData) gives the telemetry of the pre-Plant single run
(``tests/reference_loop.py``, kept as a slow scalar reference) for every packaged scenario
and every controller, and the same status, reason and row count when a run fails.

Tolerance: 1e-9 relative plus 1e-9 absolute on every column. All columns but
``deck_contact_force`` come out bit for bit; the contact force is the net constraint force
projected on the deck normal (``quadsim.physics.kernels.contact_forces``) instead of the sum
of ``mj_contactForce`` normals, which differ by ~2e-10 N (measured on ``tilted_deck`` and
``offshore_deck``); a hard crash through the deck (hundreds of N) is allowed 1e-8 relative.
The pivot take-off on ``slope_deck`` flown by pid is allowed 1e-5: its ground-effect rays
meet the sloped deck where the kernel's ray-box intersection and ``mj_ray`` differ by
~1e-12, and the pivot's switching rules (the airmode mixer's active vertex, the leash on
the attitude ramp) amplify that to 1e-6 on the rotor commands and 2e-6 on the contact
force (measured, relative; the
compiled and the Python path of the loop are bit-identical on it).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from quadsim.config.scenario import list_scenarios, load_scenario
from quadsim.disturbances import StepWrench
from quadsim.sim.controller_factory import build_scenario_controller
from quadsim.sim.result import RunStatus
from quadsim.sim.run import run
from tests.reference_loop import ReferenceSimulation

CONTROLLERS = ("ladrc", "ap-adrc", "rbf-adrc", "pid")
DECK = ("tilted_deck", "offshore_deck")
SWITCHING = {("slope_deck", "pid"): 1e4}
"""Runs whose switching rules amplify round-off, with their tolerance scale."""


def assert_same_run(got, want, rtol: float = 1e-9, atol: float = 1e-9) -> None:
    """Equal statuses, reasons, end and lift-off times, rows; columns to ``rtol``/``atol``."""
    assert (got.status, got.reason) == (want.status, want.reason)
    assert got.end_time == want.end_time
    assert got.liftoff_time == pytest.approx(want.liftoff_time, abs=1e-12)
    assert got.recontacts == want.recontacts
    assert got.telemetry.rows == want.telemetry.rows
    assert got.telemetry.internal_names == want.telemetry.internal_names
    a, b = got.telemetry.trimmed(), want.telemetry.trimmed()
    assert a.keys() == b.keys()
    for name in a:
        if a[name].dtype == bool:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)
        else:
            np.testing.assert_allclose(a[name], b[name], rtol=rtol, atol=atol, err_msg=name)


def _reference(scenario):
    return ReferenceSimulation(scenario, build_scenario_controller(scenario)).run()


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("name", sorted(list_scenarios()))
def test_every_scenario_and_controller_equals_the_reference(name: str, controller: str) -> None:
    duration = 1.0 if name in DECK else 0.5
    scenario = load_scenario(
        name, overrides=[f"duration={duration}", f"controller.name={controller}"]
    )[0]
    want = _reference(scenario)
    assert want.telemetry.rows == scenario.n_control_steps  # premise: a full run
    scale = SWITCHING.get((name, controller), 1.0)
    assert_same_run(run([scenario])[0], want, rtol=scale * 1e-9, atol=scale * 1e-9)


@pytest.mark.parametrize(
    ("name", "force", "cause"),
    [
        ("hover_disturbance", (2000.0, 0.0, 0.0), "max_speed"),
        ("hover_disturbance", (1e12, 0.0, 0.0), "mjWARN_BADQACC"),
        ("tilted_deck", (40.0, 0.0, -60.0), "struck the floor"),
    ],
    ids=["envelope", "mujoco-warning", "floor-strike"],
)
def test_failures_end_as_in_the_reference(name: str, force, cause: str) -> None:
    # the lift-off normal to the deck, airborne by 1.3 s (tilted_deck's pivot is still on it)
    normal = "controller.overrides.takeoff.mode=normal"
    base = load_scenario(name, overrides=["duration=2.2", "seed=1", normal])[0]
    scenario = dataclasses.replace(base, disturbances=(StepWrench(start=1.3, force=force),))
    want = _reference(scenario)
    assert want.status is not RunStatus.OK and cause in want.reason  # premise
    scale = 10.0 if cause == "struck the floor" else 1.0
    assert_same_run(run([scenario])[0], want, rtol=scale * 1e-9, atol=scale * 1e-9)


AIR = (
    "disturbances=[{type: dryden, start: 0.2, altitude: 10.0, airspeed: 8.0, "
    "intensity: moderate}, {type: wind, start: 0.3, onset: 0.4, velocity: [3.0, -2.0, 0.5]}, "
    "{type: step, start: 0.6, acceleration: [0.5, 0, 0, 2.0, -3.0, 1.0]}, "
    "{type: white_noise, start: 0.4, std: [0, 0, 0, 1, 1, 1], bandwidth_hz: 20}]"
)
"""Turbulence and a steady wind as air velocities, body-frame channel accelerations."""


@pytest.mark.parametrize("controller", ["rbf-adrc", "pid"])
def test_aerodynamics_and_body_frame_disturbances_equal_the_reference(controller: str) -> None:
    """The aerodynamic force (``vehicle.aerodynamics``) and body-frame channel
    disturbances, from the deck (ground effect on) at yaw 30 deg, against the reference
    loop's scalar forms."""
    overrides = [
        "duration=1.5", f"controller.name={controller}", "vehicle.aerodynamics.enabled=true",
        "initial.euler_deg=[0.0, 0.0, 30.0]", AIR,
    ]  # fmt: skip
    scenario = load_scenario("tilted_deck", overrides=overrides)[0]
    want = _reference(scenario)
    assert want.telemetry.rows == scenario.n_control_steps  # premise: a full run
    force = want.telemetry.trimmed()["disturbance_force"]
    assert np.abs(force[-500:, :2]).max() > 1.0  # premise: the wind pushes (N)
    assert_same_run(run([scenario])[0], want)
