"""Han's fhan and the tracking differentiator (Han 2009, Eq. 11; Qiao et al. 2022, Eq. 13),
the kernel's own functions (``controllers.kernel.blocks``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.kernel.blocks import fhan, td_step
from controllers.settings import AdrcGains


def _track(reference: np.ndarray, dt: float, r: float, h0: float, v1: float = 0.0, v2: float = 0.0):
    """(v1, v2) after each sample of the TD towards ``reference`` from (v1, v2)."""
    out = np.empty((reference.size, 2))
    for k, v in enumerate(reference):
        v1, v2 = td_step(v1, v2, float(v), dt, r, h0)
        out[k] = v1, v2
    return out[:, 0], out[:, 1]


def test_unit_step_reaches_target_in_minimum_time_without_overshoot() -> None:
    dt = r_h0 = 0.01
    r = 100.0
    v1, _ = _track(np.ones(100), dt, r, r_h0)
    t = dt * np.arange(1, v1.size + 1)  # v1[k] is the state after k + 1 updates
    reach = t[np.argmax(v1 >= 0.999)]
    assert v1.max() >= 0.999, "premise: the step must be reached"
    # Rest-to-rest over a distance 1 with |acceleration| <= r takes at least 2 sqrt(1/r)
    # (bang-bang); the discrete TD may be at most two samples faster than that.
    t_min = 2.0 * math.sqrt(1.0 / r)
    assert t_min - 2 * dt <= reach <= 0.21
    assert v1.max() <= 1.0 + 1e-12
    assert np.all(np.diff(v1) >= -1e-12), "monotone approach"
    np.testing.assert_allclose(v1[-20:], 1.0, atol=1e-12)


def test_step_with_h0_equal_dt_takes_the_bang_bang_time() -> None:
    """With h0 = dt a unit step is reached in 2 sqrt(1/r) s (to 5 %), |dv2/dt| <= r."""
    dt, r = 1e-3, 4.0
    v1, v2 = _track(np.ones(3000), dt, r, dt)
    assert np.max(np.abs(np.diff(v2))) <= r * dt * (1 + 1e-9)
    reached = np.flatnonzero(np.abs(v1 - 1.0) < 1e-3)[0] * dt
    assert reached == pytest.approx(2.0 * math.sqrt(1.0 / r), rel=0.05)
    assert v1.max() < 1.0 + 1e-6


def test_fhan_is_bounded_by_r_and_zero_at_origin() -> None:
    rng = np.random.default_rng(0)
    r, h0 = 50.0, 0.02
    magnitude = rng.choice([1e-4, 1e-2, 1.0], (2000, 1))
    samples = rng.normal(scale=[1.0, 5.0], size=(2000, 2)) * magnitude
    values = np.array([fhan(x1, x2, r, h0) for x1, x2 in samples])
    assert np.all(np.abs(values) <= r * (1.0 + 1e-12))
    assert np.any(np.abs(values) >= r * (1.0 - 1e-12)), "premise: saturated region visited"
    assert fhan(0.0, 0.0, r, h0) == 0.0


def test_v2_matches_numerical_derivative_of_v1() -> None:
    # v1[k+1] - v1[k] = dt v2[k] and |v2[k+1] - v2[k]| = dt |fhan| <= dt r, so the central
    # difference of v1 differs from v2 by at most r dt / 2.
    dt, r, h0 = 0.001, 20.0, 0.005
    t = dt * np.arange(6000)
    reference = np.sign(np.sin(0.7 * t)) + 0.3 * np.sin(3.0 * t)
    v1, v2 = _track(reference, dt, r, h0)
    central = (v1[2:] - v1[:-2]) / (2 * dt)
    assert np.max(np.abs(central - v2[1:-1])) <= r * dt / 2 + 1e-9
    assert np.max(np.abs(v2)) > 1.0, "premise: the reference moves"


def test_tracks_smooth_reference_and_its_derivative() -> None:
    # A slow sine (peak acceleration 1 << r) is followed with a lag of a few samples, so
    # v1 ~ sin t and v2 ~ cos t.
    dt, r = 0.001, 100.0
    t = dt * np.arange(1, 5001)
    v1, v2 = _track(np.sin(t), dt, r, dt)
    late = t > 1.0
    assert np.max(np.abs(v1[late] - np.sin(t[late]))) < 0.01
    assert np.max(np.abs(v2[late] - np.cos(t[late]))) < 0.05


def test_starts_from_the_given_state() -> None:
    v1, v2 = _track(np.array([2.0]), 0.01, 10.0, 0.01, v1=2.0, v2=-1.0)
    assert v1[0] == pytest.approx(2.0 - 0.01)
    assert v2[0] > -1.0  # decelerating towards the reference


@pytest.mark.parametrize(("r", "h0"), [(0.0, 0.01), (-1.0, 0.01), (1.0, math.nan), (1.0, 0.0)])
def test_td_settings_are_refused_when_not_positive(r: float, h0: float) -> None:
    with pytest.raises(ValueError, match="tracking differentiator"):
        AdrcGains(kp=1.0, kd=2.0, b0=1.0, omega_o=10.0, r=r, h0=h0, td=True)
    AdrcGains(kp=1.0, kd=2.0, b0=1.0, omega_o=10.0, r=r, h0=h0, td=False)  # unused when off
