"""The ADRC channel in closed loop: LADRC, AP-ADRC and RBF-ADRC (Qiao et al. 2022, s. 3),
as the kernel runs it (``controllers.kernel.channels.channel_update``).

The plant y'' = b u + d(t) is simulated here, independently of the controller, with
classic RK4 over the held control; the controller's b0 may differ from the true b.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from controllers.settings import AdaptiveGainConfig, AdrcGains, RbfConfig
from controllers.tuning import bandwidth_gains
from tests.one_channel import OneChannel

REPO = Path(__file__).resolve().parents[2]
INTERNALS = ("v1", "kp", "kd", "u_robust", "w_norm")
"""The channel state recorded by :func:`simulate`."""


@dataclass
class Run:
    """Sampled closed-loop signals, one row per controller sample."""

    t: np.ndarray
    y: np.ndarray
    reference: np.ndarray
    u: np.ndarray
    internals: dict[str, np.ndarray]


def simulate(
    channel: OneChannel,
    *,
    b: float,
    duration: float,
    reference: Callable[[float], float] = lambda t: 1.0,
    disturbance: Callable[[float], float] = lambda t: 0.0,
    noise: np.ndarray | None = None,
    actuator: tuple[float, float] | None = None,
    report_applied: bool = True,
    substeps: int = 2,
) -> Run:
    """Run ``channel`` on y'' = b u + d(t) from rest at y = 0.

    ``noise`` (per sample) is added to the measurement; ``actuator`` saturates u downstream
    of the channel, reported to it through ``apply`` when ``report_applied``.
    """
    dt = channel.dt
    n = round(duration / dt)
    y = v = 0.0
    h = dt / substeps
    rows = np.empty((n, 3))
    internals = {name: np.empty(n) for name in INTERNALS}
    channel.reset(0.0, reference(0.0))
    for k in range(n):
        t = k * dt
        r = reference(t)
        u = channel.update(r, y + (noise[k] if noise is not None else 0.0))
        if actuator is not None:
            u = min(max(u, actuator[0]), actuator[1])
            if report_applied:
                channel.apply(u)
        rows[k] = (y, r, u)
        for name, column in internals.items():
            column[k] = channel[name]
        for i in range(substeps):  # RK4 on (y, v); the acceleration depends on time only
            s = t + i * h
            a0, a1, a2 = (b * u + disturbance(s + c * h) for c in (0.0, 0.5, 1.0))
            y += h * v + h * h / 6 * (a0 + 2 * a1)
            v += h / 6 * (a0 + 4 * a1 + a2)
    return Run(dt * np.arange(n), rows[:, 0], rows[:, 1], rows[:, 2], internals)


def rmse(run: Run, after: float) -> float:
    late = run.t >= after
    return float(np.sqrt(np.mean((run.y[late] - run.reference[late]) ** 2)))


def settling_time(run: Run, band: float) -> float:
    """First time after which |y - reference| stays within ``band``."""
    outside = np.flatnonzero(np.abs(run.y - run.reference) > band)
    assert outside.size and outside[-1] < run.t.size - 1, "premise: the run settles"
    return float(run.t[outside[-1] + 1])


def test_importing_controllers_does_not_import_mujoco() -> None:
    code = "import controllers, controllers.kernel, sys; assert 'mujoco' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], cwd=REPO, check=True)


def test_first_sample_starts_from_the_measurement_and_apply_records_what_acted() -> None:
    gains = bandwidth_gains(5.0, 30.0, 2.0, r=50.0, h0=0.01)
    channel = OneChannel(gains, dt=0.01)
    channel.reset(0.5, 2.0)
    u = channel.update(2.0, 0.5)
    assert channel["z1"] == 0.5 and channel["kp"] == 25.0 and channel["kd"] == 10.0
    assert channel["u"] == channel["u_applied"] == u
    channel.apply(0.25)
    assert channel["u_applied"] == 0.25 and channel["u"] == u


def test_ladrc_step_matches_ideal_second_order_response() -> None:
    # TD off, omega_o = 40 omega_c, b = b0: the loop is omega_c^2 / (s + omega_c)^2, whose
    # unit-step response is 1 - (1 + omega_c t) exp(-omega_c t).
    wc = 5.0
    channel = OneChannel(bandwidth_gains(wc, 40 * wc, 2.0), dt=1e-3)
    run = simulate(channel, b=2.0, duration=3.0)
    ideal = 1.0 - (1.0 + wc * run.t) * np.exp(-wc * run.t)
    assert np.max(np.abs(run.y - ideal)) < 0.02
    assert run.y[-1] == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("ratio", [2.0, 0.5])
def test_ladrc_settles_with_mismatched_input_gain(ratio: float) -> None:
    # The observer absorbs (b - b0) u into the total disturbance; with omega_o = 6 omega_c
    # the loop still settles to the reference, and what is left decays: the deviation of y
    # and the swing of u shrink at least twofold from each 1 s window to the next.
    wc, b0 = 5.0, 1.0
    channel = OneChannel(bandwidth_gains(wc, 6 * wc, b0), dt=1e-3)
    run = simulate(channel, b=ratio * b0, duration=6.0, disturbance=lambda t: 1.0)
    assert settling_time(run, 0.02) < 2.5
    windows = [(run.t >= a) & (run.t < a + 1.0) for a in (3.0, 4.0, 5.0)]
    deviation = [np.max(np.abs(run.y[w] - 1.0)) for w in windows]
    swing = [np.ptp(run.u[w]) for w in windows]
    assert deviation[0] < 1e-3
    for earlier, later in ((deviation[0], deviation[1]), (deviation[1], deviation[2])):
        assert later < 0.5 * earlier
    for earlier, later in ((swing[0], swing[1]), (swing[1], swing[2])):
        assert later < 0.5 * earlier


def test_saturated_step_does_not_wind_up() -> None:
    # |u| <= 2 with b = b0 = 1: a rest-to-rest unit move needs at least 2 sqrt(1 / 2) s.
    # Because the observer is fed the saturated u, recovery is bounded by that minimum time
    # plus the unsaturated settling time, with little overshoot.
    wc = 5.0
    free = simulate(OneChannel(bandwidth_gains(wc, 10 * wc, 1.0), dt=1e-3), b=1.0, duration=6.0)
    limited_gains = bandwidth_gains(wc, 10 * wc, 1.0, u_min=-2.0, u_max=2.0)
    limited = simulate(OneChannel(limited_gains, dt=1e-3), b=1.0, duration=6.0)
    assert np.mean(np.abs(limited.u) == 2.0) > 0.1, "premise: the limit is active"
    t_free, t_limited = settling_time(free, 0.02), settling_time(limited, 0.02)
    assert t_limited <= 2 * math.sqrt(1 / 2) + t_free
    assert limited.y.max() < 1.05
    # A downstream actuator limit reported through apply() is the same thing, bit for bit.
    reported = simulate(
        OneChannel(bandwidth_gains(wc, 10 * wc, 1.0), dt=1e-3),
        b=1.0, duration=6.0, actuator=(-2.0, 2.0),
    )  # fmt: skip
    np.testing.assert_array_equal(reported.y, limited.y)
    # Not reporting it lets the observer believe the unsaturated u acted, so z3 winds up and
    # the same step overshoots by more than half its size.
    unreported = simulate(
        OneChannel(bandwidth_gains(wc, 10 * wc, 1.0), dt=1e-3),
        b=1.0, duration=6.0, actuator=(-2.0, 2.0), report_applied=False,
    )  # fmt: skip
    assert unreported.y.max() > 1.5


def test_tracking_differentiator_softens_a_distant_reference() -> None:
    base = bandwidth_gains(5.0, 30.0, 1.0, r=2.0, h0=0.01)
    smooth = simulate(OneChannel(base, dt=1e-3), b=1.0, duration=5.0)
    raw = simulate(OneChannel(replace(base, td=False), dt=1e-3), b=1.0, duration=5.0)
    assert np.max(np.abs(smooth.u)) < 0.2 * np.max(np.abs(raw.u))
    v1 = smooth.internals["v1"]
    assert v1[0] == 0.0, "TD starts at the measured output"
    assert v1.max() <= 1.0 + 1e-12
    assert v1[-1] == pytest.approx(1.0, abs=1e-12)


def test_euler_observer_refused_beyond_stability_limit() -> None:
    gains = bandwidth_gains(50.0, 250.0, 1.0, observer="euler")
    OneChannel(gains, dt=0.0079)
    with pytest.raises(ValueError, match=r"omega_o \* dt .* >= 2"):
        OneChannel(gains, dt=0.008)


def test_reset_makes_runs_repeatable() -> None:
    gains = bandwidth_gains(5.0, 30.0, 1.0, r=20.0, h0=0.01)
    channel = OneChannel(gains, dt=1e-3, adaptation=_adaptation(), network=_network())
    noise = np.random.default_rng(4).normal(scale=1e-3, size=2000)
    first = simulate(channel, b=1.5, duration=2.0, noise=noise)
    second = simulate(channel, b=1.5, duration=2.0, noise=noise)
    for name in INTERNALS:
        np.testing.assert_array_equal(first.internals[name], second.internals[name])
    np.testing.assert_array_equal(first.u, second.u)


def test_gains_validate_their_values() -> None:
    with pytest.raises(ValueError, match="b0"):
        AdrcGains(kp=1.0, kd=1.0, b0=0.0, omega_o=10.0, r=1.0, h0=0.01)
    with pytest.raises(ValueError, match="td=True"):
        AdrcGains(kp=1.0, kd=1.0, b0=1.0, omega_o=10.0, r=0.0, h0=0.01)
    with pytest.raises(ValueError, match="observer"):
        AdrcGains(kp=1.0, kd=1.0, b0=1.0, omega_o=10.0, r=1.0, h0=0.01, observer="rk4")
    AdrcGains(kp=1.0, kd=1.0, b0=1.0, omega_o=10.0, r=0.0, h0=0.0, td=False)


# --- AP-ADRC ----------------------------------------------------------------------------


def _adaptation(kp: float = 25.0, kd: float = 10.0) -> AdaptiveGainConfig:
    return AdaptiveGainConfig(
        gamma_p=2.0, gamma_d=2.0, sigma_p=1.0, sigma_d=1.0,
        kp_min=kp, kp_max=4 * kp, kd_min=kd, kd_max=4 * kd, e_scale=0.01,
    )  # fmt: skip


@pytest.mark.parametrize(("kp", "kd", "omega_o"), [(25.0, 10.0, 30.0), (800.0, 75.0, 50.0)])
def test_adaptive_gains_stay_bounded_under_disturbance_and_noise(
    kp: float, kd: float, omega_o: float
) -> None:
    # Small gains and the paper's Table 2 reading B (x channel: Kp 800, Kd 75, omega_o 50).
    rng = np.random.default_rng(8)
    n = 60_000
    push = rng.normal(scale=20.0, size=n)
    config = _adaptation(kp, kd)
    gains = AdrcGains(kp=kp, kd=kd, b0=1.0, omega_o=omega_o, r=200.0, h0=0.005)
    channel = OneChannel(gains, dt=1e-3, adaptation=config)
    run = simulate(
        channel, b=0.7, duration=60.0, reference=lambda t: 0.5,
        disturbance=lambda t: (5.0 if t >= 5.0 else 0.0) + push[min(int(t * 1e3), n - 1)],
        noise=rng.normal(scale=1e-3, size=n), substeps=1,
    )  # fmt: skip
    k_p, k_d = run.internals["kp"], run.internals["kd"]
    assert np.all((config.kp_min <= k_p) & (k_p <= config.kp_max))
    assert np.all((config.kd_min <= k_d) & (k_d <= config.kd_max))
    assert k_p.max() > 1.2 * kp, "premise: the disturbance drives the adaptation"
    assert np.max(np.abs(run.y[run.t > 1.0] - 0.5)) < 0.2


def test_adaptation_lowers_tracking_error_with_mismatched_input_gain() -> None:
    # Sine tracking on a plant whose true b is half the nominal b0, with a persistent
    # disturbance: the same scenario with fixed and with adapted gains.
    gains = AdrcGains(kp=25.0, kd=10.0, b0=1.0, omega_o=30.0, r=200.0, h0=0.005)
    scenario = {
        "b": 0.5, "duration": 20.0, "reference": lambda t: math.sin(2.0 * t),
        "disturbance": lambda t: 2.0 + 3.0 * math.sin(1.5 * t),
    }  # fmt: skip
    fixed = simulate(OneChannel(gains, dt=1e-3), **scenario)
    adapted = simulate(OneChannel(gains, dt=1e-3, adaptation=_adaptation()), **scenario)
    assert rmse(adapted, 5.0) < 0.75 * rmse(fixed, 5.0)
    assert adapted.internals["kp"].max() > 30.0, "premise: Kp adapted"


# --- RBF-ADRC ---------------------------------------------------------------------------


def _network() -> RbfConfig:
    return RbfConfig(
        output_scale=5.0, learning_rate=10.0, weight_bound=10.0, input_scale=(0.01, 0.1, 1.0)
    )


def test_network_lowers_error_under_persistent_disturbance() -> None:
    # The observer lags a persistent sinusoidal disturbance (error ~ 3 |d'| / omega_o); the
    # network, fed through the observer, learns to cancel what is left.
    gains = AdrcGains(kp=25.0, kd=10.0, b0=1.0, omega_o=30.0, r=100.0, h0=0.01)
    scenario = {
        "b": 1.0, "duration": 30.0, "reference": lambda t: 0.0,
        "disturbance": lambda t: 2.0 + 5.0 * math.sin(2.0 * t),
    }  # fmt: skip
    classic = simulate(OneChannel(gains, dt=1e-3), **scenario)
    robust = simulate(OneChannel(gains, dt=1e-3, network=_network()), **scenario)
    assert rmse(robust, 5.0) < 0.5 * rmse(classic, 5.0)
    assert rmse(classic, 5.0) > 0.01, "premise: LADRC alone leaves a visible error"


def test_network_stays_bounded_under_60_s_of_white_noise() -> None:
    rng = np.random.default_rng(9)
    n = 60_000
    push = rng.normal(scale=20.0, size=n)
    noise = rng.normal(scale=1e-3, size=n)
    config = _network()
    gains = AdrcGains(kp=25.0, kd=10.0, b0=1.0, omega_o=30.0, r=100.0, h0=0.01)
    scenario = {
        "b": 1.0, "duration": 60.0, "reference": lambda t: 0.5,
        "disturbance": lambda t: push[min(int(t * 1e3), n - 1)], "noise": noise, "substeps": 1,
    }  # fmt: skip
    robust = simulate(OneChannel(gains, dt=1e-3, network=config), **scenario)
    classic = simulate(OneChannel(gains, dt=1e-3), **scenario)
    u_robust, w_norm = robust.internals["u_robust"], robust.internals["w_norm"]
    assert np.max(np.abs(u_robust)) < config.output_scale
    assert np.max(w_norm) <= config.weight_bound * math.sqrt(6 * 3 + 6)
    assert np.all(np.isfinite(robust.y))
    assert np.max(w_norm) > w_norm[0] + 0.5, "premise: the network learned"
    assert np.std(robust.y[5000:]) <= np.std(classic.y[5000:])
