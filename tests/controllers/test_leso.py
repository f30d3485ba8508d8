"""The linear extended state observer (Qiao et al. 2022, Eqs. 18-21; Herbst 2013): the
kernel's update (``controllers.kernel.blocks.leso_step``) with the gains the kernel is
packed with (``controllers.settings.observer_gains``)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from controllers.kernel.blocks import leso_step
from controllers.settings import EULER_STABILITY_LIMIT, AdrcGains, check_channel, observer_gains

PHI_1MS = np.array([[1.0, 1e-3, 0.5e-6], [0.0, 1.0, 1e-3], [0.0, 0.0, 1.0]])
C = np.array([[1.0, 0.0, 0.0]])

Step = Callable[[np.ndarray, float, float], np.ndarray]


def _observer(dt: float, b0: float, omega_o: float, form: str = "zoh") -> Step:
    """``step(z, y, u) -> z'``: one LESO sample as the kernel runs it."""
    l1, l2, l3 = observer_gains(dt, omega_o, form)
    half_t2 = 0.5 * dt * dt

    def step(z: np.ndarray, y: float, u: float) -> np.ndarray:
        out = leso_step(
            form == "zoh", z[0], z[1], z[2], y, u, dt, half_t2, b0 * dt, b0 * half_t2, l1, l2, l3
        )
        return np.array(out)

    return step


def _probed_matrix(step: Step) -> np.ndarray:
    """The homogeneous transition matrix of the implemented update (y = u = 0)."""
    return np.column_stack([step(np.eye(3)[i], 0.0, 0.0) for i in range(3)])


def test_zoh_gains_match_published_values() -> None:
    # Herbst 2013: T = 1 ms, omega_o = 50 -> z = 0.9512294, L = [0.1392920, 6.961701, 116.00418].
    gains = observer_gains(1e-3, 50.0, "zoh")
    np.testing.assert_allclose(gains, [0.1392920, 6.961701, 116.00418], rtol=1e-6)


def test_zoh_error_dynamics_have_triple_eigenvalue_at_exp_minus_omega_t() -> None:
    T, w = 1e-3, 50.0
    q = math.exp(-w * T)
    assert q == pytest.approx(0.9512294, abs=1e-7)
    L = np.array([[1 - q**3], [1.5 / T * (1 - q) ** 2 * (1 + q)], [(1 - q) ** 3 / T**2]])
    expected = (np.eye(3) - L @ C) @ PHI_1MS
    probed = _probed_matrix(_observer(T, 2.0, w))
    np.testing.assert_allclose(probed, expected, rtol=1e-12, atol=1e-15)
    # Characteristic polynomial (lambda - q)^3: robust where the defective eigenvalues are not.
    np.testing.assert_allclose(np.poly(probed), np.poly([q, q, q]), atol=1e-10)


def _plant_step(y: float, v: float, t: float, T: float, a: float, amp: float, w: float):
    """Exact solution of y'' = a + amp sin(w t) over [t, t + T] (a held constant)."""
    v_new = v + a * T + amp / w * (math.cos(w * t) - math.cos(w * (t + T)))
    y_new = (
        y
        + v * T
        + a * T * T / 2
        + amp * (T * math.cos(w * t) / w - (math.sin(w * (t + T)) - math.sin(w * t)) / w**2)
    )
    return y_new, v_new


def _observe_disturbance(c: float, amp: float, w: float, *, T: float, w_o: float, n: int):
    """Double integrator y'' = b0 u + d, d = c + amp sin(w t), u from a true-state feedback
    plus excitation; returns (t, true state (y, y', f), z) per sample."""
    b0 = 3.0
    step = _observer(T, b0, w_o)
    y = v = 0.0
    z = np.array([y, v, 0.0])
    u = 0.0
    ts, truth, zs = [], [], []
    for k in range(n):
        t = k * T
        if k > 0:
            z = step(z, y, u)
        ts.append(t)
        truth.append((y, v, c + amp * math.sin(w * t)))
        zs.append(z)
        u = (-(25.0 * y + 10.0 * v) + 0.5 * math.sin(7.0 * t)) / b0
        y, v = _plant_step(y, v, t, T, b0 * u + c, amp, w)
    return np.array(ts), np.array(truth), np.array(zs)


def test_zoh_estimates_constant_disturbance_exactly() -> None:
    # The ZOH observer's model is exact for a constant f and held u: the error obeys
    # e <- (I - LC) Phi e alone and decays like k^2 q^k; after 1 s (q^1000 ~ 2e-22) it is
    # at rounding level.
    t, x, z = _observe_disturbance(4.0, 0.0, 1.0, T=1e-3, w_o=50.0, n=1500)
    late = t > 1.0
    assert np.max(np.abs(z[late] - x[late])) < 1e-8
    assert np.max(np.abs(z[:50, 2] - x[:50, 2])) > 1.0, "premise: the estimate starts wrong"


def test_z3_tracks_sinusoidal_disturbance_within_derived_bound() -> None:
    # Continuous LESO with exact b0: Z3/F = w_o^3 / (s + w_o)^3, so the estimation error
    # F - Z3 = (1 - w_o^3 / (s + w_o)^3) F. For d = c + A sin(w t) the constant part is
    # removed exactly and the steady error amplitude is A |1 - (w_o / (w_o + j w))^3|
    # (about 3 A w / w_o for w << w_o, i.e. the lag error 3 |d'| / w_o). Solving the error
    # equations for the other states gives E1 = s F / (s + w_o)^3 and
    # E2 = s (s + 3 w_o) F / (s + w_o)^3. The ZOH discretisation at w_o T = 0.025,
    # w T = 0.0015 changes these by under 10 % (the z1 ratio tends to 1 like w_o T).
    c, amp, w, w_o, T = 2.0, 1.5, 3.0, 50.0, 5e-4
    t, x, z = _observe_disturbance(c, amp, w, T=T, w_o=w_o, n=12000)
    s = 1j * w
    bounds = amp * np.abs(
        [s / (s + w_o) ** 3, s * (s + 3 * w_o) / (s + w_o) ** 3, 1 - (w_o / (s + w_o)) ** 3]
    )
    assert bounds[2] == pytest.approx(3 * amp * w / w_o, rel=0.1)
    late = t > 2.0
    errors = np.max(np.abs(z[late] - x[late]), axis=0)
    assert np.all(0.9 * bounds <= errors)
    assert np.all(errors <= 1.1 * bounds)


def test_reset_to_first_measurement_avoids_peaking() -> None:
    # Plant at rest at y = 5 with no disturbance and u = 0: starting the observer at the
    # measurement keeps every estimate at its true value; starting at 0 makes z3 peak.
    step = _observer(1e-3, 1.0, 100.0)
    good, bad = np.array([5.0, 0.0, 0.0]), np.zeros(3)
    peak_good = peak_bad = 0.0
    for _ in range(500):
        good, bad = step(good, 5.0, 0.0), step(bad, 5.0, 0.0)
        peak_good = max(peak_good, abs(good[2]))
        peak_bad = max(peak_bad, abs(bad[2]))
    assert peak_good == 0.0
    assert peak_bad > 1e3


def test_euler_gains_and_error_matrix() -> None:
    T, w = 1e-3, 300.0
    gains = observer_gains(T, w, "euler")
    np.testing.assert_allclose(gains, [3 * w, 3 * w**2, w**3])
    # Homogeneous matrix I + T (A - beta C), triple eigenvalue 1 - w T.
    A = np.diag([1.0, 1.0], k=1)
    beta = np.reshape(gains, (3, 1))
    probed = _probed_matrix(_observer(T, 1.0, w, "euler"))
    np.testing.assert_allclose(probed, np.eye(3) + T * (A - beta @ C))
    np.testing.assert_allclose(np.poly(probed), np.poly([1 - w * T] * 3))


def _decayed_norm(step: Step) -> float:
    z = np.array([1.0, 0.0, 0.0])
    for _ in range(3000):
        z = step(z, 0.0, 0.0)
    return float(np.linalg.norm(z))


@pytest.mark.parametrize(("w_t", "stable"), [(1.9, True), (2.1, False)])
def test_euler_is_unstable_beyond_its_limit(w_t: float, stable: bool) -> None:
    T = 1e-3
    assert (w_t < EULER_STABILITY_LIMIT) is stable
    norm = _decayed_norm(_observer(T, 1.0, w_t / T, "euler"))
    assert norm < 1e-6 if stable else norm > 1e6
    gains = AdrcGains(kp=1.0, kd=2.0, b0=1.0, omega_o=w_t / T, r=1.0, h0=0.01, observer="euler")
    if stable:
        check_channel(gains, dt=T, name="x")
    else:
        with pytest.raises(ValueError, match="Euler observer unstable"):
            check_channel(gains, dt=T, name="x")


def test_zoh_stays_stable_where_euler_fails() -> None:
    assert _decayed_norm(_observer(1e-3, 1.0, 2100.0)) < 1e-6


@pytest.mark.parametrize(
    ("b0", "omega_o", "observer"), [(0.0, 50.0, "zoh"), (1.0, -1.0, "zoh"), (1.0, 50.0, "tustin")]
)
def test_rejects_invalid_settings(b0: float, omega_o: float, observer: str) -> None:
    with pytest.raises(ValueError):
        AdrcGains(kp=1.0, kd=2.0, b0=b0, omega_o=omega_o, r=1.0, h0=0.01, observer=observer)


def test_rejects_a_non_positive_sample_time() -> None:
    gains = AdrcGains(kp=1.0, kd=2.0, b0=1.0, omega_o=50.0, r=1.0, h0=0.01)
    with pytest.raises(ValueError, match="dt must be > 0"):
        check_channel(gains, dt=0.0, name="x")
