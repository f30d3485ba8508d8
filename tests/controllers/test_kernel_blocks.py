"""Compiled blocks of ``controllers.kernel`` against analytic expectations and against the
scalar reference blocks they transcribe."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers import takeoff as rt
from controllers.cascade import wrap_angle as reference_wrap
from controllers.kernel import takeoff as kt
from controllers.kernel.blocks import attitude_targets, fhan, leso_step, td_step, wrap_angle
from controllers.kernel.mixer import mix
from controllers.kernel.mixer import mix_airmode as kernel_mix_airmode
from controllers.kernel.pack import pack
from controllers.mixer import Mixer
from controllers.settings import PidGains, TakeoffConfig, observer_gains
from controllers.spec import CascadeSpec, ChannelSpec
from controllers.targets import attitude_targets as reference_targets
from controllers.td import fhan as reference_fhan
from controllers.vehicle import VehicleParams

TOL = {"rtol": 1e-12, "atol": 1e-12}


def test_fhan_equals_the_reference_and_is_bounded() -> None:
    rng = np.random.default_rng(0)
    for x1, x2, r, h0 in zip(
        rng.normal(0, 2, 1000),
        rng.normal(0, 5, 1000),
        rng.uniform(0.1, 50, 1000),
        rng.uniform(1e-3, 0.3, 1000),
        strict=True,
    ):
        got = fhan(x1, x2, r, h0)
        assert got == pytest.approx(reference_fhan(x1, x2, r, h0), rel=1e-12, abs=1e-12)
        assert abs(got) <= r * (1 + 1e-12)
    assert fhan(0.0, 0.0, 3.0, 0.01) == 0.0


def test_td_reaches_a_step_in_minimum_time_without_overshoot() -> None:
    """With h0 = dt a unit step is reached in about 2 sqrt(1/r) s, |dv2/dt| <= r."""
    dt, r = 1e-3, 4.0
    v1 = v2 = 0.0
    trace = []
    for _ in range(3000):
        new1, new2 = td_step(v1, v2, 1.0, dt, r, dt)
        assert abs(new2 - v2) <= r * dt * (1 + 1e-9)
        v1, v2 = new1, new2
        trace.append(v1)
    trace = np.array(trace)
    reached = np.flatnonzero(np.abs(trace - 1.0) < 1e-3)[0] * dt
    assert reached == pytest.approx(2.0 * math.sqrt(1.0 / r), rel=0.05)
    assert trace.max() < 1.0 + 1e-6


def _error_matrix(form: str, dt: float, omega_o: float) -> np.ndarray:
    """The observer's homogeneous map z -> z' (y = 0, u = 0): column j is the step of
    the unit estimate e_j, i.e. the estimation-error dynamics."""
    l1, l2, l3 = observer_gains(dt, omega_o, form)
    columns = [
        leso_step(form == "zoh", *e, 0.0, 0.0, dt, 0.5 * dt * dt, 2.0 * dt, dt * dt, l1, l2, l3)
        for e in np.eye(3)
    ]
    return np.array(columns).T  # the estimation error e = x - z obeys the same map


@pytest.mark.parametrize(("form", "omega_o"), [("zoh", 30.0), ("zoh", 900.0), ("euler", 30.0)])
def test_leso_poles_are_the_designed_triple_pole(form: str, omega_o: float) -> None:
    """ZOH: all three at exp(-omega_o dt) for every omega_o dt (here 0.03 and 0.9); Euler:
    at 1 - omega_o dt. Checked through the characteristic polynomial (l - q)^3."""
    dt = 1e-3
    m = _error_matrix(form, dt, omega_o)
    q = math.exp(-omega_o * dt) if form == "zoh" else 1.0 - omega_o * dt
    np.testing.assert_allclose(np.poly(m), np.poly([q, q, q]), rtol=0, atol=1e-12)


def test_zoh_leso_is_exact_for_a_held_input_and_constant_disturbance() -> None:
    """y'' = f + b0 u with u held per sample and f constant: the ZOH observer's estimate
    converges to the exact (y, y', f) like q^k and stays exact."""
    dt, b0, omega_o, f = 0.01, 2.0, 40.0, -3.0
    l1, l2, l3 = observer_gains(dt, omega_o, "zoh")
    x = np.array([0.5, 0.0])
    z = (0.0, 0.0, 0.0)
    rng = np.random.default_rng(1)
    u = 0.0
    for _ in range(200):
        u_next = float(rng.uniform(-1, 1))
        a = f + b0 * u  # exact discretisation of the double integrator over one sample
        x = np.array([x[0] + dt * x[1] + 0.5 * dt * dt * a, x[1] + dt * a])
        z = leso_step(True, *z, x[0], u, dt, 0.5 * dt * dt, b0 * dt, b0 * 0.5 * dt * dt, l1, l2, l3)
        u = u_next
    np.testing.assert_allclose(z, (x[0], x[1], f), rtol=0, atol=1e-9)


def test_wrap_angle_is_the_reference_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    two_pi = 2.0 * math.pi
    angles = np.concatenate(
        [
            rng.uniform(-50.0, 50.0, 3000),
            [0.0, -0.0, math.pi, -math.pi, two_pi, -two_pi, 3 * math.pi, -3 * math.pi],
            np.nextafter(math.pi, [0.0, 10.0]),
            np.nextafter(-math.pi, [0.0, -10.0]),
        ]
    )
    for a in angles.tolist():
        assert wrap_angle(a) == reference_wrap(a)


def test_attitude_targets_equal_the_reference() -> None:
    rng = np.random.default_rng(4)
    for _ in range(1000):
        hx, hy = rng.normal(0, 4, 2)
        hz = rng.uniform(-3, 20)
        yaw, roll, pitch = rng.uniform(-4, 4), rng.normal(0, 0.3), rng.normal(0, 0.3)
        tilt, floor = rng.uniform(0.1, 1.4), rng.uniform(0.5, 3)
        got = attitude_targets(hx, hy, hz, yaw, roll, pitch, math.tan(tilt), math.cos(tilt), floor)
        want = reference_targets(
            hx, hy, hz, yaw, roll, pitch, max_tilt=tilt, min_vertical_accel=floor
        )
        np.testing.assert_allclose(got, (want.roll, want.pitch, want.collective), **TOL)


def _mixer_row(params: VehicleParams, lo: float, hi: float) -> np.ndarray:
    pid = ChannelSpec(PidGains(1.0, 0.0, 0.0, 0.0))
    spec = CascadeSpec(params, (pid,) * 6, thrust_min=lo, thrust_max=hi, max_tilt=0.3)
    return pack([spec], 1e-3).params[0]


@pytest.mark.parametrize("layout", ["x", "+"])
def test_mixer_equals_the_reference_mixer(layout: str) -> None:
    params = VehicleParams(layout=layout)
    rng = np.random.default_rng(11)
    m = 1500
    limits = [(0.0, 9.8), (0.5, 6.0), (-np.inf, np.inf), (0.0, np.inf)]
    rows = {lim: _mixer_row(params, *lim) for lim in limits}
    mixers = {lim: Mixer(params, thrust_min=lim[0], thrust_max=lim[1]) for lim in limits}
    saturated = 0
    forces = np.empty(4)
    for _ in range(m):
        lo, hi = limits[rng.integers(len(limits))]
        torques = rng.standard_normal(3) * [2.0, 2.0, 0.3] * rng.choice([0.0, 0.1, 1.0, 5.0])
        if rng.random() < 0.1:
            torques[2] = 0.0  # yaw torque exactly zero
        wrench = np.array([rng.uniform(0.0, 45.0), *torques])
        mix(rows[(lo, hi)], wrench, forces)
        want = mixers[(lo, hi)].mix(wrench)
        np.testing.assert_allclose(forces, want, rtol=1e-9, atol=1e-9)
        saturated += not ((want > lo) & (want < hi)).all()
    assert saturated > m // 4  # premise: many rows take the priority path


@pytest.mark.parametrize("layout", ["x", "+"])
def test_airmode_mixer_equals_the_reference_mixer(layout: str) -> None:
    """Random wrenches, collective demands and caps (infinite, above and below the
    demand), finite and infinite rotor limits."""
    params = VehicleParams(layout=layout)
    rng = np.random.default_rng(12)
    limits = [(0.0, 9.81), (0.5, 6.0), (-np.inf, np.inf)]
    rows = {lim: _mixer_row(params, *lim) for lim in limits}
    mixers = {lim: Mixer(params, thrust_min=lim[0], thrust_max=lim[1]) for lim in limits}
    limited = 0
    forces = np.empty(4)
    for _ in range(1500):
        lo, hi = limits[rng.integers(len(limits))]
        torques = rng.standard_normal(3) * [2.0, 2.0, 0.3] * rng.choice([0.0, 0.1, 1.0, 5.0])
        wrench = np.array([rng.uniform(-5.0, 45.0), *torques])
        cap = float(rng.choice([np.inf, rng.uniform(0.0, 40.0)]))
        kernel_mix_airmode(rows[(lo, hi)], wrench, cap, forces)
        want = mixers[(lo, hi)].mix_airmode(wrench, cap)
        np.testing.assert_allclose(forces, want, rtol=1e-9, atol=1e-9)
        limited += not np.allclose(want, mixers[(lo, hi)].inverse @ wrench)
    assert limited > 500  # premise: many rows take the priority path


def test_pivot_functions_equal_the_reference() -> None:
    """``controllers.kernel.takeoff`` against ``controllers.takeoff`` on random poses."""
    rng = np.random.default_rng(13)
    cfg = TakeoffConfig()
    span, depth, radius = cfg.foot
    signs = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
    mask = np.empty(4)
    for _ in range(500):
        rest = np.concatenate([rng.normal(0, 1, 3), rng.normal(0, 0.3, 2), rng.uniform(-4, 4, 1)])
        pose = rest + np.concatenate([rng.normal(0, 0.01, 3), rng.normal(0, 0.2, 3)])
        r0, r1 = tuple(rest[3:]), tuple(pose[3:])
        roll, pitch, yaw = r1
        fraction, elapsed, duration = rng.uniform(-0.2, 1.2), rng.uniform(0, 1), rng.uniform(0.3, 1)
        kt.pivot_feet(roll, pitch, span, depth, cfg.pair_tilt, mask)
        feet = rt.pivot_feet(roll, pitch, cfg.foot, cfg.pair_tilt)
        chosen = [
            (sx * span, sy * span, -depth) for (sx, sy), k in zip(signs, mask, strict=True) if k
        ]
        assert tuple(chosen) == feet
        rotation = kt.pivot_rotation(rest, roll, pitch, yaw)
        slope, hold, mu = abs(rest[3]), rng.uniform(0.5, 1.0), rng.uniform(0.2, 1.2)
        pairs = [
            (kt.slope_angle(roll, pitch), rt.slope_angle(roll, pitch)),
            (kt.rotation_zyx(*r1), rt.rotation_zyx(*r1)),
            (kt.min_jerk(fraction), rt.min_jerk(fraction)),
            (
                kt.pivot_reference(*r0[:2], *r1[:2], elapsed, duration),
                rt.pivot_reference(r0[:2], r1[:2], elapsed, duration),
            ),
            (
                kt.foot_slip(rest, pose, mask, span, depth, radius),
                rt.foot_slip(tuple(rest[:3]), r0, tuple(pose[:3]), r1, feet, radius),
            ),
            (rotation, rt.pivot_rotation(r0, r1)),
            (
                kt.pivot_collective_cap(slope, rotation, 19.6, mu, hold),
                rt.pivot_collective_cap(slope, rotation, 19.6, mu, hold),
            ),
        ]
        for got, want in pairs:
            np.testing.assert_allclose(got, want, **TOL)


def test_pivot_step_equals_the_reference() -> None:
    cfg = TakeoffConfig(mode="pivot")
    rng = np.random.default_rng(14)
    seen = set()
    for _ in range(2000):
        elapsed, level_held = rng.uniform(0, 3), rng.choice([0.0, rng.uniform(0, 4)])
        slip, vz = rng.uniform(0, 0.005), rng.uniform(-0.1, 0.1)
        near = bool(rng.integers(2))
        want = rt.pivot_step(
            elapsed=elapsed,
            duration=0.5,
            level_held=level_held,
            slip=slip,
            vertical_velocity=vz,
            takeoff=cfg,
            near_level=near,
        )
        got = kt.pivot_step(
            elapsed,
            0.5,
            level_held,
            slip,
            vz,
            cfg.slip_limit,
            cfg.pivot_settle,
            cfg.heave_rise_limit,
            cfg.heave_wait,
            cfg.pivot_timeout,
            near,
            cfg.slip_yield,
        )
        assert got == float(want)
        seen.add(want)
    assert len(seen) == 4  # premise: every outcome
