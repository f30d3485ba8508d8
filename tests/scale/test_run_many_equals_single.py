"""World i of a batch (``quadsim.sim.run.run`` on N scenarios: one ``mujoco.batch.Batch``)
gives the telemetry of its single run (one ``MjData``) to 1e-9: several seeds, a deck
scenario with sensor noise, faults flown by pid, mixed controllers, and a failing world
that stops alone. Both backends run the same loop and kernels; only the stepping differs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import quadsim
from quadsim.config.scenario import load_scenario
from quadsim.disturbances import StepWrench
from quadsim.sim.result import RunStatus
from quadsim.sim.run import run
from quadsim.sim.telemetry import TelemetryOptions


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


def _load(name: str, *overrides: str):
    return load_scenario(name, overrides=list(overrides))[0]


@pytest.mark.parametrize(
    "scenarios",
    [
        pytest.param(
            [
                _load("tilted_deck", "duration=1.2", "seed=0"),
                _load("tilted_deck", "duration=1.2", "seed=1", "sensors.position_std=0.002"),
                _load("tilted_deck", "duration=0.9", "seed=2", "vehicle.mass_scale=1.1"),
            ],
            id="deck-noise-mass_error-shorter",
        ),
        pytest.param(
            [
                _load("rotor_fault", "duration=0.6", "seed=0", "controller.name=pid"),
                _load(
                    "rotor_fault",
                    "duration=0.6",
                    "seed=1",
                    "controller.name=pid",
                    "sensors.position_std=0.002",
                ),
            ],
            id="faults-pid",
        ),
        pytest.param(
            [
                _load(
                    "hover_disturbance",
                    "duration=0.5",
                    f"seed={i}",
                    "controller.name=ap-adrc",
                    f"sensors.attitude_std_deg={0.1 * i}",
                )
                for i in range(3)
            ],
            id="ap-adrc-noise",
        ),
    ],
)
def test_every_world_equals_its_single_run(scenarios) -> None:
    batch = run(scenarios, nthread=2)
    for scenario, got in zip(scenarios, batch, strict=True):
        assert_same_run(got, run([scenario])[0])
    p0, p1 = batch[0].telemetry["position"], batch[1].telemetry["position"]
    assert not np.array_equal(p0, p1)  # premise: the worlds differ


def test_a_failing_world_stops_alone() -> None:
    healthy = _load("hover_disturbance", "duration=1.6", "seed=0")
    blown = dataclasses.replace(
        _load("hover_disturbance", "duration=1.6", "seed=1"),
        disturbances=(StepWrench(start=1.0, force=(2000.0, 0.0, 0.0)),),
    )
    batch = run([healthy, blown, healthy], nthread=2)
    want = run([blown])[0]
    assert want.status is RunStatus.DIVERGED and "max_speed" in want.reason  # premise
    assert_same_run(batch[1], want)
    assert batch[0].status is batch[2].status is RunStatus.OK
    assert_same_run(batch[0], run([healthy])[0])


def test_run_many_compact_and_decimated_telemetry() -> None:
    full = quadsim.run_many("hover", seeds=[0, 1], duration=0.2, telemetry="full")
    compact = quadsim.run_many("hover", seeds=[0, 1], duration=0.2)
    tenth = quadsim.run_many(
        "hover", seeds=[0], duration=0.2, telemetry=TelemetryOptions(every=10, internals=False)
    )[0]
    f, c = full[0].telemetry, compact[0].telemetry
    assert c["position"].dtype == np.float32 and c["time"].dtype == np.float64
    assert c["internals"].shape == (200, 0) and f["internals"].shape[1] > 0
    np.testing.assert_allclose(c["position"], f["position"], rtol=1e-6)
    assert tenth.telemetry.rows == 20
    np.testing.assert_array_equal(tenth.telemetry["position"], f["position"][::10])
    assert_same_run(full[1], quadsim.run("hover", seed=1, duration=0.2))


def test_worlds_that_cannot_share_a_batch_say_why() -> None:
    hover = _load("hover", "duration=0.1")
    finer = _load("hover", "duration=0.1", "physics.timestep=0.0005")
    with pytest.raises(ValueError, match="control period and physics step"):
        run([hover, finer])
    slower = _load("hover", "duration=0.1", "controller.rate=500")
    with pytest.raises(ValueError, match="control period and physics step"):
        run([hover, slower])


def test_mixed_controller_kinds_share_a_batch() -> None:
    """The compiled kernel runs per-world controller kinds: pid next to rbf-adrc, each
    world equal to its single run (the batch records the union of the internals' names,
    NaN where a world lacks one; each world's own columns equal its single run's)."""
    scenarios = [
        _load("hover", "duration=0.3"),
        _load("hover", "duration=0.3", "controller.name=pid", "seed=1"),
    ]
    no_internals = TelemetryOptions(internals=False)
    for got, scenario in zip(run(scenarios, telemetry=no_internals), scenarios, strict=True):
        assert_same_run(got, run([scenario], telemetry=no_internals)[0])
    for got, scenario in zip(run(scenarios), scenarios, strict=True):
        want = run([scenario])[0].telemetry
        names = got.telemetry.internal_names
        columns = [names.index(name) for name in want.internal_names]
        np.testing.assert_allclose(
            got.telemetry["internals"][:, columns], want["internals"], rtol=1e-9, atol=1e-9
        )
