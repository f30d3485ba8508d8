"""The LADRC PD law with disturbance cancellation (Qiao et al. 2022, Eqs. 22-23): the
kernel's ``controllers.kernel.blocks.ladrc_law``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.kernel.blocks import ladrc_law
from controllers.settings import AdrcGains
from controllers.tuning import bandwidth_gains

INF = math.inf


def _law(v1, v2, z1, z2, z3, kp, kd, b0, u_extra=0.0, accel=0.0, u_min=-INF, u_max=INF):
    return ladrc_law(v1, v2, z1, z2, z3, kp, kd, b0, u_extra, accel, u_min, u_max)


def test_law_matches_hand_computation() -> None:
    # u0 = 25 (1.0 - 0.4) + 10 (0.5 - 0.1) = 19; u = (19 - 3) / 2 + 0.25 = 8.25
    assert _law(1.0, 0.5, 0.4, 0.1, 3.0, 25.0, 10.0, 2.0, u_extra=0.25) == pytest.approx(8.25)
    # the reference's acceleration adds to u0: (19 + 2 - 3) / 2 = 9
    assert _law(1.0, 0.5, 0.4, 0.1, 3.0, 25.0, 10.0, 2.0, accel=2.0) == pytest.approx(9.0)


def test_output_is_clipped() -> None:
    assert _law(1.0, 0.0, 0.0, 0.0, 0.0, 100.0, 0.0, 1.0, u_min=-1.0, u_max=2.0) == 2.0
    assert _law(-1.0, 0.0, 0.0, 0.0, 0.0, 100.0, 0.0, 1.0, u_min=-1.0, u_max=2.0) == -1.0
    u = _law(0.0, 0.0, 0.0, 0.0, -0.5, 1.0, 1.0, 1.0, u_min=-1.0, u_max=2.0)
    assert u == pytest.approx(0.5)


def test_negative_b0_flips_the_control() -> None:
    assert _law(1.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0, -2.0) == pytest.approx(-2.0)


def test_perfect_observer_closed_loop_is_critically_damped() -> None:
    # With z = (y, y', f) exact, y'' = f + b0 u becomes y'' = Kp (r - y) - Kd y', i.e.
    # wc^2 / (s + wc)^2 with bandwidth tuning: step response 1 - (1 + wc t) e^(-wc t),
    # whatever the (here constant) disturbance f. Sampling at wc T = 0.005 costs < 1 %.
    wc, b0, f, T = 5.0, 0.5, -3.0, 1e-3
    g = bandwidth_gains(wc, 10 * wc, b0)
    assert (g.kp, g.kd, g.td) == (wc**2, 2 * wc, False)
    y = v = 0.0
    t = T * np.arange(3000)
    ys = np.empty_like(t)
    for k in range(t.size):
        ys[k] = y
        u = _law(1.0, 0.0, y, v, f, g.kp, g.kd, b0)
        a = f + b0 * u
        y, v = y + v * T + a * T * T / 2, v + a * T  # exact for the held acceleration
    ideal = 1.0 - (1.0 + wc * t) * np.exp(-wc * t)
    assert np.max(np.abs(ys - ideal)) < 0.01
    assert ys[-1] == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize(
    ("b0", "limits"), [(0.0, (-1.0, 1.0)), (INF, (-1.0, 1.0)), (1.0, (1.0, 1.0))]
)
def test_rejects_invalid_settings(b0: float, limits: tuple[float, float]) -> None:
    with pytest.raises(ValueError):
        AdrcGains(
            kp=1.0, kd=2.0, b0=b0, omega_o=10.0, r=1.0, h0=0.01, u_min=limits[0], u_max=limits[1]
        )


def test_bandwidth_gains_need_both_td_parameters() -> None:
    with pytest.raises(ValueError, match="both r and h0"):
        bandwidth_gains(5.0, 30.0, 1.0, r=10.0)
    g = bandwidth_gains(5.0, 30.0, 1.0, r=10.0, h0=0.01, u_max=3.0)
    assert (g.td, g.r, g.h0, g.u_max) == (True, 10.0, 0.01, 3.0)
