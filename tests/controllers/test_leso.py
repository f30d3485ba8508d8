"""The linear extended state observer (Qiao et al. 2022, Eqs. 18-21; Herbst 2013)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.leso import LinearESO
from controllers.settings import EULER_STABILITY_LIMIT

PHI_1MS = np.array([[1.0, 1e-3, 0.5e-6], [0.0, 1.0, 1e-3], [0.0, 0.0, 1.0]])
C = np.array([[1.0, 0.0, 0.0]])


def _probed_matrix(observer: LinearESO) -> np.ndarray:
    """The homogeneous transition matrix of the implemented update (y = u = 0)."""
    columns = []
    for i in range(3):
        observer.reset(*np.eye(3)[i])
        columns.append(observer.update(0.0, 0.0).copy())
    return np.column_stack(columns)


def test_zoh_gains_match_published_values() -> None:
    # Herbst 2013 (docs/paper.md): T = 1 ms, omega_o = 50 -> z = 0.9512294,
    # L = [0.1392920, 6.961701, 116.00418].
    observer = LinearESO(1e-3, 1.0, 50.0)
    np.testing.assert_allclose(observer.gains, [0.1392920, 6.961701, 116.00418], rtol=1e-6)
    assert observer.stable


def test_zoh_error_dynamics_have_triple_eigenvalue_at_exp_minus_omega_t() -> None:
    T, w = 1e-3, 50.0
    observer = LinearESO(T, 2.0, w)
    q = math.exp(-w * T)
    assert q == pytest.approx(0.9512294, abs=1e-7)
    L = np.array([[1 - q**3], [1.5 / T * (1 - q) ** 2 * (1 + q)], [(1 - q) ** 3 / T**2]])
    expected = (np.eye(3) - L @ C) @ PHI_1MS
    probed = _probed_matrix(observer)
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
    observer = LinearESO(T, b0, w_o)
    y = v = 0.0
    observer.reset(y, v)
    u = 0.0
    ts, truth, zs = [], [], []
    for k in range(n):
        t = k * T
        if k > 0:
            observer.update(y, u)
        ts.append(t)
        truth.append((y, v, c + amp * math.sin(w * t)))
        zs.append(observer.z.copy())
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
    T, w_o = 1e-3, 100.0
    good, bad = LinearESO(T, 1.0, w_o), LinearESO(T, 1.0, w_o)
    good.reset(5.0)
    bad.reset(0.0)
    peak_good = peak_bad = 0.0
    for _ in range(500):
        peak_good = max(peak_good, abs(good.update(5.0, 0.0)[2]))
        peak_bad = max(peak_bad, abs(bad.update(5.0, 0.0)[2]))
    assert peak_good == 0.0
    assert peak_bad > 1e3


def test_euler_gains_and_error_matrix() -> None:
    T, w = 1e-3, 300.0
    observer = LinearESO(T, 1.0, w, form="euler")
    np.testing.assert_allclose(observer.gains, [3 * w, 3 * w**2, w**3])
    # Homogeneous matrix I + T (A - beta C), triple eigenvalue 1 - w T.
    A = np.diag([1.0, 1.0], k=1)
    beta = observer.gains.reshape(3, 1)
    np.testing.assert_allclose(_probed_matrix(observer), np.eye(3) + T * (A - beta @ C))
    np.testing.assert_allclose(np.poly(_probed_matrix(observer)), np.poly([1 - w * T] * 3))


@pytest.mark.parametrize(("w_t", "stable"), [(1.9, True), (2.1, False)])
def test_euler_is_unstable_beyond_its_limit(w_t: float, stable: bool) -> None:
    T = 1e-3
    observer = LinearESO(T, 1.0, w_t / T, form="euler")
    assert observer.stable is stable
    assert (w_t < EULER_STABILITY_LIMIT) is stable
    observer.reset(1.0, 0.0, 0.0)
    for _ in range(3000):
        z = observer.update(0.0, 0.0)
    norm = float(np.linalg.norm(z))
    if stable:
        assert norm < 1e-6
    else:
        assert norm > 1e6


def test_zoh_stays_stable_where_euler_fails() -> None:
    observer = LinearESO(1e-3, 1.0, 2100.0)
    observer.reset(1.0, 0.0, 0.0)
    for _ in range(3000):
        z = observer.update(0.0, 0.0)
    assert np.linalg.norm(z) < 1e-6


def test_state_view_is_read_only_and_updated_in_place() -> None:
    observer = LinearESO(1e-3, 1.0, 50.0)
    z = observer.z
    observer.reset(1.0, 2.0, 3.0)
    np.testing.assert_array_equal(z, [1.0, 2.0, 3.0])
    assert observer.update(1.0, 0.0) is z
    with pytest.raises(ValueError):
        z[0] = 0.0


@pytest.mark.parametrize(
    "args",
    [
        (0.0, 1.0, 50.0, "zoh"),
        (1e-3, 0.0, 50.0, "zoh"),
        (1e-3, 1.0, -1.0, "zoh"),
        (1e-3, 1.0, 50.0, "tustin"),
    ],
)
def test_rejects_invalid_parameters(args) -> None:
    with pytest.raises(ValueError):
        LinearESO(*args)
