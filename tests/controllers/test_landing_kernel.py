"""The compiled kernel against the scalar reference through the landing phases.

Open loop, as ``test_compiled_cascade``: synthetic measurements and deck-tracked references
drive one compiled batch (one world per controller) and one scalar
``QuadrotorCascade`` per world through ``FLYING -> APPROACH -> DESCENT -> TOUCHDOWN ->
LANDED`` (``controllers.landing``); forces and internals must agree at every sample to
rtol = atol = 1e-9.
"""

from __future__ import annotations

import numpy as np

from controllers.config import load_parameter_set
from controllers.interface import Measurement, Reference
from controllers.kernel import build_compiled_controller
from controllers.landing import LandingPhase
from controllers.reference import build_reference_controller
from controllers.settings import LandingConfig
from controllers.vehicle import VehicleParams

DT = 0.001  # s
SAMPLES = 2700
CONTACT = 2.1  # s: the measured height above the resting height reaches 0
NAMES = ["ladrc", "ap-adrc", "rbf-adrc", "pid"]
OFFSET = (0.5, -0.3, 1.0)  # m, the reference relative to the deck centre
LANDING = LandingConfig(
    start=0.2,
    approach_height=0.2,
    approach_time=0.5,
    hold_time=0.2,
    descent_ramp=0.2,
    wait_max=0.3,
    settle_time=0.3,
)
TOL = {"rtol": 1e-9, "atol": 1e-9}


def _signals() -> tuple[np.ndarray, np.ndarray]:
    """Packed measurements (samples, 15) and references (samples, 12): a deck heaving
    0.3 m at 1.3 rad/s tracked by the reference (with noise), a vehicle whose measured
    height above the resting height falls from 1 m to 0 at :data:`CONTACT` and then rests.
    The descent begins by ``start + approach_time + hold_time + wait_max`` = 1.2 s and its
    reference reaches the deck about 0.8 s later, so the contact at 2.1 s starts TOUCHDOWN
    and LANDED follows ``settle_time`` later, 0.3 s before the last sample."""
    t = np.arange(SAMPLES) * DT
    rng = np.random.default_rng(3)
    w, a = 1.3, 0.3
    deck, deck_rate, deck_accel = (
        a * np.sin(w * t),
        a * w * np.cos(w * t),
        -a * w * w * np.sin(w * t),
    )
    ref = np.zeros((SAMPLES, 12))
    ref[:, 0:3] = OFFSET
    ref[:, 2] += deck + rng.normal(0.0, 0.005, SAMPLES)
    ref[:, 6] = deck_rate + rng.normal(0.0, 0.01, SAMPLES)
    ref[:, 10] = deck_accel + rng.normal(0.0, 0.05, SAMPLES)
    above = np.clip(1.0 - t / CONTACT, 0.0, None) * OFFSET[2]
    meas = np.zeros((SAMPLES, 15))
    meas[:, 0] = OFFSET[0] * above
    meas[:, 1] = OFFSET[1] * above
    meas[:, 2] = deck + LANDING.rest_height + above
    meas[:, 5] = deck_rate - np.where(t < CONTACT, OFFSET[2] / CONTACT, 0.0)
    meas[:, 6:9] = rng.normal(0.0, 0.01, (SAMPLES, 3))
    meas[:, 0:6] += rng.normal(0.0, 0.002, (SAMPLES, 6))
    return meas, ref


def _objects(m: np.ndarray, r: np.ndarray) -> tuple[Measurement, Reference]:
    measurement = Measurement(*(m[3 * j : 3 * j + 3].copy() for j in range(5)))
    reference = Reference(
        r[0:3].copy(), float(r[3]), velocity=r[4:7].copy(), yaw_rate=float(r[7]),
        acceleration=r[8:11].copy(), yaw_accel=float(r[11]),
    )  # fmt: skip
    return measurement, reference


def test_landing_phases_equal_their_reference() -> None:
    meas, ref = _signals()
    n = len(NAMES)
    params, tuned = VehicleParams(), load_parameter_set("tuned")
    common = {"params": params, "parameter_set": tuned, "dt": DT, "thrust_max": 9.8}
    batch = build_compiled_controller(
        NAMES, n_worlds=n, thrust_min=0.0, landing=LANDING, landing_offset=OFFSET,
        rngs=[np.random.default_rng(i) for i in range(n)], **common,
    )  # fmt: skip
    batch_meas, batch_ref = np.repeat(meas[:, None], n, 1), np.repeat(ref[:, None], n, 1)
    batch.reset_packed(np.ascontiguousarray(batch_meas[0]), np.ascontiguousarray(batch_ref[0]))
    got = np.empty((SAMPLES, n, 4 + len(batch.internal_names)))
    for k in range(SAMPLES):
        forces = batch.step(
            k * DT, np.ascontiguousarray(batch_meas[k]), np.ascontiguousarray(batch_ref[k])
        )
        got[k, :, :4], got[k, :, 4:] = forces, batch.internals_view
    for i, name in enumerate(NAMES):
        scalar = build_reference_controller(
            name, thrust_min=0.0, rng=np.random.default_rng(i), landing=LANDING,
            landing_offset=OFFSET, **common,
        )  # fmt: skip
        columns = [4 + batch.internal_names.index(c) for c in scalar.internal_names]
        scalar.reset(*_objects(meas[0], ref[0]))
        want = np.empty((SAMPLES, 4 + len(scalar.internal_names)))
        for k in range(SAMPLES):
            want[k, :4] = scalar.update(k * DT, *_objects(meas[k], ref[k]))
            want[k, 4:] = scalar.internals()
        mine = got[:, i, [0, 1, 2, 3, *columns]]
        bad = ~np.isclose(mine, want, **TOL)
        assert not bad.any(), f"{name} differs first at sample {np.flatnonzero(bad.any(1))[0]}"
        phase = want[:, 4 + scalar.internal_names.index("phase")]
        assert set(phase) == {2.0, *(float(p) for p in LandingPhase)}, name
        # premises: the settle pinned it (rotors at idle once LANDED)
        assert np.allclose(want[phase == LandingPhase.LANDED, :4], 0.0)
