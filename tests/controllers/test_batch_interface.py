"""The batched contract: PerWorldControllers row i is scalar controller i, step by step."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.batch_interface import BatchMeasurement, BatchReference, PerWorldControllers
from controllers.config import load_parameter_set
from controllers.interface import Measurement, Reference
from controllers.registry import build_controller
from controllers.vehicle import VehicleParams

DT = 1e-3


def _controller(seed: int):
    return build_controller(
        "rbf-adrc",
        params=VehicleParams(),
        parameter_set=load_parameter_set("tuned"),
        dt=DT,
        thrust_min=0.0,
        thrust_max=12.0,
        rng=np.random.default_rng(seed),
    )


def test_rows_equal_independent_scalar_controllers() -> None:
    rng = np.random.default_rng(0)
    n = 3
    batch = PerWorldControllers([_controller(s) for s in range(n)])
    alone = [_controller(s) for s in range(n)]  # a second, independent set
    position = rng.normal(0.0, 0.1, (n, 3))
    ref_position = np.array([[0.0, 0.0, 1.0]]).repeat(n, axis=0) + rng.normal(0, 0.2, (n, 3))

    def measurement(k: int) -> BatchMeasurement:
        wobble = 0.01 * np.sin(0.01 * k + np.arange(n))[:, None]
        return BatchMeasurement(
            position=position + wobble,
            velocity=np.zeros((n, 3)) + wobble,
            euler=np.zeros((n, 3)) + 0.1 * wobble,
            euler_rates=np.zeros((n, 3)),
            body_rates=np.zeros((n, 3)),
        )

    reference = BatchReference(position=ref_position, yaw=np.array([0.0, 0.5, -3.0]))
    batch.reset(measurement(0), reference)
    for i, c in enumerate(alone):
        c.reset(measurement(0).world(i), reference.world(i))
    for k in range(200):
        m = measurement(k)
        forces = batch.update(k * DT, m, reference)
        assert forces.shape == (n, 4)
        for i, c in enumerate(alone):
            np.testing.assert_array_equal(
                forces[i], c.update(k * DT, m.world(i), reference.world(i))
            )
        np.testing.assert_array_equal(batch.internals(), np.stack([c.internals() for c in alone]))


def test_reference_defaults_broadcast_to_every_world() -> None:
    r = BatchReference(position=np.ones((2, 3)), yaw=np.array([0.1, 0.2]))
    one = r.world(1)
    assert isinstance(one, Reference) and one.yaw == 0.2
    np.testing.assert_array_equal(one.velocity, np.zeros(3))
    assert one.yaw_rate == 0.0
    m = BatchMeasurement(*(np.full((2, 3), float(j)) for j in range(5)))
    assert isinstance(m.world(0), Measurement)
    np.testing.assert_array_equal(m.world(1).body_rates, np.full(3, 4.0))


def test_mismatched_controllers_are_rejected() -> None:
    other = build_controller(
        "rbf-adrc",
        params=VehicleParams(),
        parameter_set=load_parameter_set("tuned"),
        dt=2 * DT,
        thrust_min=0.0,
        thrust_max=12.0,
    )
    with pytest.raises(ValueError, match="share dt"):
        PerWorldControllers([_controller(0), other])
    with pytest.raises(ValueError, match="at least one"):
        PerWorldControllers([])
