"""The vectorised cascade against N scalar cascades from the registry, sample by sample.

The independent expectation is the scalar implementation (``controllers.cascade`` and the
channel modules), driven open loop through ``PerWorldControllers`` with the same
measurements and references as the batched controller. Tolerance: rtol = atol = 1e-9. The
batched code evaluates every element with the scalar code's operations in the same order,
but numpy's sin/cos/atan/tanh/hypot and small matrix products (BLAS, FMA, another summation
order) may differ from ``math`` and the scalar ``np.dot`` in the last bit; those round-off
differences (~1e-16 relative) pass through stable observers and must stay far below 1e-9.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.batch_interface import BatchMeasurement, BatchReference, PerWorldControllers
from controllers.batched_cascade import BatchedMixer, build_batched_controller
from controllers.batched_channels import wrap_angles
from controllers.cascade import wrap_angle
from controllers.config import load_parameter_set
from controllers.mixer import Mixer
from controllers.registry import build_controller
from controllers.vehicle import VehicleParams, allocation_matrix

DT = 0.001  # s
SAMPLES = 2000
N = 5
THRUST_MIN = np.array([0.0, 0.0, 0.0, -np.inf, 0.0])  # N per rotor; world 3 ideal actuator
THRUST_MAX = np.array([9.8, 9.8, 9.8, np.inf, 12.0])
ON_GROUND = np.array([False, False, True, False, True])
TOL = {"rtol": 1e-9, "atol": 1e-9}


def _signals() -> tuple[list[BatchMeasurement], list[BatchReference]]:
    """Per-world open-loop measurements and references, (SAMPLES,) lists of batches.

    World 0: reference steps and ramps, yaw reference and measured yaw crossing +-pi.
    World 1: large steps from a tilted start (mixer saturates).
    World 2: on a deck, IDLE until the altitude reference rises at 0.4 s, SPOOLED while
    the measured altitude climbs from 0.6 s, FLYING after 0.05 m, with horizontal drift.
    World 3: ideal actuator, sinusoids. World 4: on a deck with the reference already
    above it (spools at once), noisy measurements, yaw near -pi.
    """
    t = np.arange(SAMPLES) * DT
    rng = np.random.default_rng(7)
    pos = np.zeros((SAMPLES, N, 3))
    vel = np.zeros((SAMPLES, N, 3))
    eul = np.zeros((SAMPLES, N, 3))
    ref = np.zeros((SAMPLES, N, 3))
    ref_vel = np.zeros((SAMPLES, N, 3))
    ref_acc = np.zeros((SAMPLES, N, 3))
    ref_yaw = np.zeros((SAMPLES, N))
    ref_yaw_rate = np.zeros((SAMPLES, N))
    # World 0
    pos[:, 0] = np.stack([0.3 * t, -0.2 * t, 1.0 + 0.1 * np.sin(3 * t)], axis=1)
    ref[:, 0] = np.where(t[:, None] < 0.2, [0.0, 0.0, 1.0], [1.0, -0.5, 1.5])
    ref[:, 0, 0] += 0.5 * t
    ref_vel[:, 0, 0] = 0.5
    eul[:, 0] = np.stack([0.05 * np.sin(5 * t), -0.04 * np.cos(4 * t), 2.9 + 0.4 * t], axis=1)
    ref_yaw[:, 0] = 3.0 + 0.5 * t
    ref_yaw_rate[:, 0] = 0.5
    # World 1
    pos[:, 1] = [2.0, -1.0, 0.5]
    ref[:, 1] = np.where(t[:, None] < 0.5, [2.0, -1.0, 0.5], [-3.0, 4.0, 6.0])
    eul[:, 1] = np.stack([0.3 - 0.2 * t, -0.25 + 0.1 * t, -1.0 + 0.0 * t], axis=1)
    ref_yaw[:, 1] = np.where(t < 1.0, -1.0, 2.0)
    # World 2: deck take-off with drift
    climb = np.clip(t - 0.6, 0.0, None)
    pos[:, 2] = np.stack([0.02 * climb, 0.01 * climb, 0.3 * climb], axis=1)
    vel[:, 2] = np.stack([0.02 * (t > 0.6), 0.01 * (t > 0.6), 0.3 * (t > 0.6)], axis=1)
    ref[:, 2, 2] = np.clip(t - 0.4, 0.0, None)
    ref_vel[:, 2, 2] = 1.0 * (t > 0.4)
    eul[:, 2] = [0.1, -0.15, 0.5]
    ref_yaw[:, 2] = 0.5
    # World 3
    pos[:, 3] = np.stack([np.sin(t), np.cos(2 * t), 2.0 + 0.2 * t], axis=1)
    ref[:, 3] = np.stack([np.sin(1.1 * t), np.cos(1.9 * t), 2.1 + 0.2 * t], axis=1)
    ref_vel[:, 3] = np.stack([1.1 * np.cos(1.1 * t), -1.9 * np.sin(1.9 * t), 0.2 + 0 * t], 1)
    ref_acc[:, 3] = np.stack([-1.21 * np.sin(1.1 * t), -3.61 * np.cos(1.9 * t), 0 * t], 1)
    eul[:, 3] = np.stack([0.1 * np.sin(7 * t), 0.1 * np.cos(6 * t), 0.3 * np.sin(2 * t)], 1)
    ref_yaw[:, 3] = 0.2
    # World 4: immediate spool-up, noisy
    pos[:, 4] = np.stack([0 * t, 0 * t, 0.5 * t], axis=1) + 0.002 * rng.standard_normal(
        (SAMPLES, 3)
    )
    vel[:, 4, 2] = 0.5
    ref[:, 4] = [0.0, 0.0, 1.0]
    eul[:, 4] = np.stack([0 * t, 0 * t, -math.pi + 0.3 * np.sin(4 * t)], 1)
    eul[:, 4] += 0.003 * rng.standard_normal((SAMPLES, 3))
    ref_yaw[:, 4] = math.pi - 0.1
    eul[..., 2] = wrap_angles(eul[..., 2])
    rates = np.gradient(eul, DT, axis=0)
    rates[..., 2] = np.gradient(np.unwrap(eul[..., 2], axis=0), DT, axis=0)
    ref_yaw = wrap_angles(ref_yaw)
    measurements = [
        BatchMeasurement(pos[k], vel[k], eul[k], rates[k], rates[k]) for k in range(SAMPLES)
    ]
    references = [
        BatchReference(
            ref[k],
            ref_yaw[k],
            velocity=ref_vel[k],
            yaw_rate=ref_yaw_rate[k],
            acceleration=ref_acc[k],
        )
        for k in range(SAMPLES)
    ]
    return measurements, references


@pytest.fixture(scope="module")
def signals() -> tuple[list[BatchMeasurement], list[BatchReference]]:
    return _signals()


def _pair(name: str, set_name: str):
    ps = load_parameter_set(set_name)
    params = VehicleParams()
    scalar = PerWorldControllers(
        [
            build_controller(
                name,
                params=params,
                parameter_set=ps,
                dt=DT,
                thrust_min=float(THRUST_MIN[i]),
                thrust_max=float(THRUST_MAX[i]),
                rng=np.random.default_rng(100 + i),
                on_ground=bool(ON_GROUND[i]),
            )
            for i in range(N)
        ]
    )
    batched = build_batched_controller(
        name,
        n_worlds=N,
        params=params,
        parameter_set=ps,
        dt=DT,
        thrust_min=THRUST_MIN,
        thrust_max=THRUST_MAX,
        rngs=[np.random.default_rng(100 + i) for i in range(N)],
        on_ground=ON_GROUND,
    )
    return scalar, batched


@pytest.mark.parametrize("set_name", ["tuned", "paper-ideal"])
@pytest.mark.parametrize("name", ["ladrc", "ap-adrc", "rbf-adrc"])
def test_batched_equals_scalar(name: str, set_name: str, signals) -> None:
    measurements, references = signals
    scalar, batched = _pair(name, set_name)
    assert batched.internal_names == scalar.internal_names
    assert batched.n_worlds == N and batched.dt == DT
    scalar.reset(measurements[0], references[0])
    batched.reset(measurements[0], references[0])
    phase = scalar.internal_names.index("phase")
    phases, saturated = set(), np.zeros(N, dtype=bool)
    for k in range(SAMPLES):
        t = k * DT
        expected = scalar.update(t, measurements[k], references[k])
        got = batched.update(t, measurements[k], references[k])
        np.testing.assert_allclose(got, expected, **TOL, err_msg=f"forces at sample {k}")
        want = scalar.internals()
        np.testing.assert_allclose(batched.internals(), want, **TOL, err_msg=f"sample {k}")
        phases.update(zip(range(N), want[:, phase].tolist(), strict=True))
        saturated |= (np.isclose(expected, THRUST_MIN[:, None])).any(axis=1) | np.isclose(
            expected, THRUST_MAX[:, None]
        ).any(axis=1)
    # Premises: the deck worlds went through every phase, some world saturated the mixer.
    assert {(2, 0.0), (2, 1.0), (2, 2.0), (4, 1.0), (4, 2.0)} <= phases
    assert saturated[:3].any()


def test_wrap_angles_is_the_scalar_wrap_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    two_pi = 2.0 * math.pi
    angles = np.concatenate(
        [
            rng.uniform(-50.0, 50.0, 2000),
            [0.0, -0.0, math.pi, -math.pi, two_pi, -two_pi, 3 * math.pi, -3 * math.pi],
            np.nextafter(math.pi, [0.0, 10.0]),
            np.nextafter(-math.pi, [0.0, -10.0]),
        ]
    )
    expected = np.array([wrap_angle(a) for a in angles.tolist()])
    np.testing.assert_array_equal(wrap_angles(angles), expected)


def test_unsupported_configurations_are_refused() -> None:
    ps = load_parameter_set("tuned")
    kwargs = dict(n_worlds=2, params=VehicleParams(), parameter_set=ps, dt=DT)
    with pytest.raises(ValueError, match=r"'pid' has no vectorised form.*PerWorldControllers"):
        build_batched_controller("pid", thrust_min=0.0, thrust_max=9.8, **kwargs)
    with pytest.raises(ValueError, match="unknown controller"):
        build_batched_controller("ladcr", thrust_min=0.0, thrust_max=9.8, **kwargs)
    with pytest.raises(ValueError, match="world 1: thrust_min"):
        build_batched_controller("ladrc", thrust_min=[0.0, 5.0], thrust_max=[9.8, 4.0], **kwargs)


@pytest.mark.parametrize("layout", ["x", "+"])
def test_batched_mixer_equals_scalar_mixer(layout: str) -> None:
    params = VehicleParams(layout=layout)
    rng = np.random.default_rng(11)
    m = 4000
    lo = rng.choice([0.0, 0.5, -np.inf], m)
    hi = rng.choice([9.8, 6.0, np.inf], m)
    hover = rng.uniform(0.0, 45.0, m)
    torques = (
        rng.standard_normal((m, 3)) * [2.0, 2.0, 0.3] * rng.choice([0.0, 0.1, 1.0, 5.0], m)[:, None]
    )
    torques[rng.random(m) < 0.1, 2] = 0.0  # yaw torque exactly zero
    torques[rng.random(m) < 0.1, 0] = 0.0
    wrench = np.column_stack([hover, torques])
    mixer = BatchedMixer(allocation_matrix(params), lo, hi)
    got = mixer.mix(wrench.copy())
    expected = np.stack(
        [Mixer(params, thrust_min=lo[i], thrust_max=hi[i]).mix(wrench[i]) for i in range(m)]
    )
    saturated = ~((expected > lo[:, None]) & (expected < hi[:, None])).all(axis=1)
    assert saturated.sum() > m // 4  # premise: many rows take the priority path
    np.testing.assert_allclose(got, expected, **TOL)
