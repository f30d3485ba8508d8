"""AP-ADRC gain adaptation (Qiao et al. 2022, Eqs. 24-28, replaced): the kernel's step
``controllers.kernel.channels.adapt_gains`` on a channel packed from its settings."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from controllers.kernel.channels import adapt_gains
from controllers.settings import AdaptiveGainConfig, AdrcGains
from tests.one_channel import ROLL, OneChannel

DT = 1e-3


def _config(**changes: float) -> AdaptiveGainConfig:
    base = AdaptiveGainConfig(
        gamma_p=2.0, gamma_d=1.0, sigma_p=0.5, sigma_d=0.5,
        kp_min=1.0, kp_max=1e6, kd_min=0.0, kd_max=1e6, e_scale=0.05,
    )  # fmt: skip
    return dataclasses.replace(base, **changes)


class Gains:
    """(Kp, Kd) of a channel with design gains ``kp0``, ``kd0``, stepped by the kernel."""

    def __init__(self, config: AdaptiveGainConfig, *, kp0: float, kd0: float, dt: float) -> None:
        design = AdrcGains(kp=kp0, kd=kd0, b0=1.0, omega_o=100.0, r=0.0, h0=0.0, td=False)
        self._pc = OneChannel(design, dt, adaptation=config).p.ch[ROLL]
        self.kp0, self.kd0 = kp0, kd0
        self.reset()

    def reset(self) -> None:
        self.kp, self.kd = self.kp0, self.kd0

    def update(self, e1: float, e2: float) -> tuple[float, float]:
        self.kp, self.kd = adapt_gains(self._pc, self.kp, self.kd, e1, e2)
        return self.kp, self.kd


def test_zero_error_keeps_design_gains() -> None:
    gains = Gains(_config(), kp0=25.0, kd0=10.0, dt=DT)
    for _ in range(1000):
        kp, kd = gains.update(0.0, 0.0)
    assert (kp, kd) == (25.0, 10.0)


def test_dead_zone_stops_adaptation() -> None:
    gains = Gains(_config(e_deadzone=0.1), kp0=25.0, kd0=10.0, dt=DT)
    for _ in range(1000):
        gains.update(0.099, 5.0 * 0.099)  # |e2| below sqrt(kp0) * deadzone too
    assert (gains.kp, gains.kd) == (25.0, 10.0)
    gains.update(0.2, 0.0)
    assert gains.kp > 25.0, "premise: outside the dead zone the gain moves"


def test_constant_error_converges_to_analytic_equilibrium() -> None:
    # Fixed point of Kp' = gamma Kp0 phi - sigma (Kp - Kp0): Kp* = Kp0 (1 + gamma phi / sigma),
    # phi = eps1^2 / (1 + eps1^2 + eps2^2); the Euler recursion has the same fixed point.
    c = _config()
    kp0, kd0 = 25.0, 10.0
    e1, e2 = 0.05, 0.2
    gains = Gains(c, kp0=kp0, kd0=kd0, dt=DT)
    for _ in range(40_000):  # 40 s = 20 leakage time constants
        gains.update(e1, e2)
    eps1, eps2 = e1 / c.e_scale, e2 / (math.sqrt(kp0) * c.e_scale)
    m_sq = 1 + eps1**2 + eps2**2
    assert gains.kp == pytest.approx(kp0 * (1 + c.gamma_p * eps1**2 / m_sq / c.sigma_p), rel=1e-6)
    assert gains.kd == pytest.approx(kd0 * (1 + c.gamma_d * eps2**2 / m_sq / c.sigma_d), rel=1e-6)


def test_gains_stay_in_lyapunov_bound_under_60_s_of_noise() -> None:
    # W = (K - K0)^2 / 2 decreases whenever |K - K0| >= gamma K0 / sigma (module docstring),
    # so with projection far away K0 <= K <= K0 (1 + gamma / sigma) for any error signal.
    rng = np.random.default_rng(7)
    c = _config()
    for kp0, kd0 in ((25.0, 10.0), (800.0, 75.0)):
        gains = Gains(c, kp0=kp0, kd0=kd0, dt=DT)
        errors = rng.normal(size=(60_000, 2)) * rng.choice([0.01, 10.0], (60_000, 1))
        history = np.array([gains.update(e1, e2) for e1, e2 in errors])
        assert np.all(history[:, 0] >= kp0)
        assert np.all(history[:, 0] <= kp0 * (1 + c.gamma_p / c.sigma_p))
        assert np.all(history[:, 1] >= kd0)
        assert np.all(history[:, 1] <= kd0 * (1 + c.gamma_d / c.sigma_d))
        assert history[:, 0].max() > 2 * kp0, "premise: the noise drives the adaptation"


def test_projection_bounds_are_hit_and_respected() -> None:
    c = _config(gamma_p=50.0, gamma_d=50.0, kp_max=40.0, kd_max=12.0)
    gains = Gains(c, kp0=25.0, kd0=10.0, dt=DT)
    history = np.array([gains.update(1.0, 10.0) for _ in range(5000)])
    assert history[:, 0].max() == 40.0
    assert history[:, 1].max() == 12.0


def test_adaptation_is_scale_invariant() -> None:
    # Gains scaled by k^2 (Kp) and k (Kd), rate error by k: identical relative trajectories,
    # so one (gamma, sigma) serves Kp0 = 25 and the paper's Kp0 ~ 900.
    rng = np.random.default_rng(3)
    c = _config()
    small = Gains(c, kp0=25.0, kd0=10.0, dt=DT)
    large = Gains(c, kp0=900.0, kd0=60.0, dt=DT)
    for e1, e2 in rng.normal(scale=[0.1, 0.5], size=(3000, 2)):
        kp_s, kd_s = small.update(e1, e2)
        kp_l, kd_l = large.update(e1, 6.0 * e2)
        assert kp_l / 900.0 == pytest.approx(kp_s / 25.0, rel=1e-12)
        assert kd_l / 60.0 == pytest.approx(kd_s / 10.0, rel=1e-12)
    assert kp_s > 25.0 * 1.01, "premise: the gains moved"


def test_leakage_returns_gains_to_design_values() -> None:
    c = _config()
    gains = Gains(c, kp0=25.0, kd0=10.0, dt=DT)
    for _ in range(2000):
        gains.update(1.0, 10.0)
    excess = gains.kp - 25.0
    for _ in range(1000):
        gains.update(0.0, 0.0)
    assert gains.kp - 25.0 == pytest.approx(excess * (1 - c.sigma_p * DT) ** 1000, rel=1e-9)


@pytest.mark.parametrize(
    "changes",
    [{"gamma_p": -1.0}, {"kp_min": 0.0}, {"kp_max": 0.5}, {"kd_max": math.inf}, {"e_scale": 0.0}],
)
def test_config_rejects_invalid_values(changes: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        _config(**changes)


def test_rejects_initial_gains_outside_bounds_and_fast_leakage() -> None:
    with pytest.raises(ValueError, match="kp0"):
        Gains(_config(kp_max=20.0), kp0=25.0, kd0=10.0, dt=DT)
    with pytest.raises(ValueError, match="sigma_p"):
        Gains(_config(sigma_p=2000.0), kp0=25.0, kd0=10.0, dt=DT)
