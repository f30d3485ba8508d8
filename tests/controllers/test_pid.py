"""PID channel: zero steady-state error, anti-windup, derivative filter (analytic checks),
as the kernel runs it (``controllers.kernel.channels.channel_update``).

At sample k, e = r - y: ``u = clip(kp e + I + kd D, u_min, u_max)``, D the low-passed
backward difference of -y, I integrated by forward Euler unless the applied output was
limited and the error would wind it further."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.settings import PidGains
from tests.one_channel import OneChannel

DT = 0.001


def _pid(*, dt: float = DT, **gains: float) -> OneChannel:
    """A PID channel of one compiled world with these :class:`PidGains`."""
    return OneChannel(PidGains(**gains), dt)


def double_integrator(
    pid: OneChannel, reference: float, disturbance: float, seconds: float
) -> tuple[np.ndarray, np.ndarray]:
    """y'' = u + d, exact zero-order-hold discretisation; returns (y, integral) per sample."""
    y = v = 0.0
    pid.reset(y, reference)
    ys, integrals = [], []
    for _ in range(round(seconds / DT)):
        u = pid.update(reference, y)
        a = u + disturbance
        y += v * DT + 0.5 * a * DT * DT
        v += a * DT
        ys.append(y)
        integrals.append(pid["integral"])
    return np.array(ys), np.array(integrals)


def test_no_steady_state_error_under_constant_disturbance() -> None:
    w = 4.0  # rad/s: s^3 + kd s^2 + kp s + ki = (s + w)^3
    pid = _pid(dt=DT, kp=3 * w * w, ki=w**3, kd=3 * w, derivative_tau=0.0)
    d = -2.5
    y, integral = double_integrator(pid, 1.0, d, 10.0)
    assert y[-1] == pytest.approx(1.0, abs=1e-4)
    # At equilibrium the integral alone cancels the disturbance (final value theorem).
    assert integral[-1] == pytest.approx(-d, rel=1e-3)
    # Premise: the disturbance really pushed the output off before the integral caught up.
    y_pd, _ = double_integrator(
        _pid(dt=DT, kp=3 * w * w, ki=0.0, kd=3 * w, derivative_tau=0.0), 1.0, d, 10.0
    )
    assert y_pd[-1] == pytest.approx(1.0 + d / (3 * w * w), rel=1e-3)


class NaivePid:
    """Second implementation without anti-windup (the integral always integrates)."""

    def __init__(self, kp: float, ki: float, kd: float, limit: float) -> None:
        self.kp, self.ki, self.kd, self.limit = kp, ki, kd, limit
        self.i = 0.0
        self.y_prev = 0.0

    def update(self, reference: float, y: float) -> float:
        e = reference - y
        u = self.kp * e + self.i - self.kd * (y - self.y_prev) / DT
        self.y_prev = y
        self.i += self.ki * e * DT
        return min(max(u, -self.limit), self.limit)


def overshoot(controller: OneChannel | NaivePid, reference: float) -> tuple[float, list]:
    y = v = 0.0
    integrals = []
    for _ in range(round(15.0 / DT)):
        u = controller.update(reference, y)
        y += v * DT + 0.5 * u * DT * DT
        v += u * DT
        integrals.append(controller["integral"] if isinstance(controller, OneChannel) else 0)
        if y > reference and v < 0.0:
            return y - reference, integrals
    return math.nan, integrals


def test_conditional_integration_bounds_windup() -> None:
    w, limit, step = 2.0, 1.0, 5.0
    gains = {"kp": 3 * w * w, "ki": w**3, "kd": 3 * w}
    limits = {"derivative_tau": 0.0, "u_min": -limit, "u_max": limit}
    pid = _pid(dt=DT, **limits, **gains)
    pid.reset(0.0, step)
    ours, integrals = overshoot(pid, step)
    naive, _ = overshoot(NaivePid(limit=limit, **gains), step)
    pd = _pid(dt=DT, **limits, **(gains | {"ki": 0.0}))
    pd.reset(0.0, step)
    floor, _ = overshoot(pd, step)  # what saturation alone costs, with no integral at all
    # Premise: without anti-windup the saturated climb winds the integral up.
    assert naive > 3.0 * floor
    # With it, the integral adds almost nothing to what the saturated PD overshoots anyway.
    assert ours < floor + 0.05 * (naive - floor)
    # While saturated with a positive error the integral does not move from zero.
    assert integrals[0] == 0.0 and integrals[100] == 0.0


def test_downstream_saturation_reported_by_apply_stops_integration() -> None:
    pid = _pid(dt=DT, kp=1.0, ki=10.0, kd=0.0, derivative_tau=0.0)
    pid.reset(0.0, 1.0)
    for _ in range(100):
        u = pid.update(1.0, 0.0)
        pid.apply(0.5 * u)  # an actuator further down delivers only half
    assert pid["integral"] == 0.0
    for _ in range(100):
        pid.update(1.0, 0.0)  # no apply: the channel's own (unclipped) output was applied
    assert pid["integral"] == pytest.approx(10.0 * 1.0 * 99 * DT)


def test_derivative_filter_attenuates_noise_as_predicted() -> None:
    sigma, tau, n = 0.01, 0.01, 200_000
    rng = np.random.default_rng(5)
    noise = rng.normal(0.0, sigma, n)

    def derivative_variance(tau: float) -> float:
        pid = _pid(dt=DT, kp=0.0, ki=0.0, kd=1.0, derivative_tau=tau)
        pid.reset(noise[0], 0.0)
        out = np.array([pid.update(0.0, y) for y in noise[1:]])
        return float(out[100:].var())

    a = math.exp(-DT / tau)
    raw = derivative_variance(0.0)
    filtered = derivative_variance(tau)
    assert raw == pytest.approx(2 * sigma**2 / DT**2, rel=0.02)  # difference of white noise
    assert filtered == pytest.approx(raw * (1 - a) ** 2 / (1 + a), rel=0.03)
    assert filtered < 0.01 * raw


def test_reference_rate_feeds_the_derivative_term() -> None:
    """The derivative term acts on the rate error: kd (r' - y'), y' from the difference."""
    pid = _pid(kp=0.0, ki=0.0, kd=2.0, derivative_tau=0.0)
    pid.reset(0.0, 0.0)
    assert pid.update(0.0, 0.0, rate=0.25) == pytest.approx(0.5)
    assert pid.update(0.0, 1e-3, rate=0.25) == pytest.approx(2.0 * (0.25 - 1.0))


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="dt"):
        _pid(dt=0.0, kp=1.0, ki=0.0, kd=0.0, derivative_tau=0.0)
    with pytest.raises(ValueError, match="u_min"):
        _pid(kp=1.0, ki=0.0, kd=0.0, derivative_tau=0.0, u_min=1.0, u_max=0.0)
