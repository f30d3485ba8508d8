"""Slope take-off pivot (controllers.takeoff "pivot" mode): the attitude-priority mixer
(reference and compiled) against SciPy's linprog, the friction-limited collective, the
slip monitor and the phase sequence of the production (compiled) controller on synthetic
measurements (no simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from controllers import takeoff as rt
from controllers.config import load_parameter_set
from controllers.interface import Measurement, Reference
from controllers.kernel import takeoff as kt
from controllers.kernel.mixer import mix_airmode as kernel_mix_airmode
from controllers.kernel.pack import pack
from controllers.mixer import Mixer
from controllers.registry import build_controller
from controllers.settings import PidGains, TakeoffConfig
from controllers.spec import CascadeSpec, ChannelSpec
from controllers.takeoff import (
    TakeoffPhase,
    foot_slip,
    pivot_collective_cap,
    pivot_feet,
    pivot_levers,
    pivot_moment_collective,
    pivot_step,
    rotation_zyx,
)
from controllers.vehicle import Layout, VehicleParams

HI = 9.81  # N per rotor: "realistic" rotors, 2 x hover thrust


def airmode_by_linprog(mixer: Mixer, wrench: np.ndarray, cap: float) -> np.ndarray:
    """Second implementation of the attitude-priority order: LPs over (alpha, beta, c)."""
    a = mixer.inverse
    cols = np.column_stack([a[:, 1:3] @ wrench[1:3], a[:, 3] * wrench[3], a[:, 0]])
    a_ub = np.vstack([cols, -cols, [0.0, 0.0, 1.0]])
    b_ub = np.concatenate([np.full(4, HI), np.zeros(4), [min(cap, 1e3)]])
    free = (None, None)
    alpha = linprog([-1, 0, 0], A_ub=a_ub, b_ub=b_ub, bounds=[(0, 1), (0, 1), free]).x[0]
    fixed_a = (alpha - 1e-9, alpha)
    beta = linprog([0, -1, 0], A_ub=a_ub, b_ub=b_ub, bounds=[fixed_a, (0, 1), free]).x[1]
    fixed_b = (beta - 1e-9, beta)
    bounds = [fixed_a, fixed_b, free]
    c_lo = linprog([0, 0, 1], A_ub=a_ub, b_ub=b_ub, bounds=bounds).x[2]
    c_hi = linprog([0, 0, -1], A_ub=a_ub, b_ub=b_ub, bounds=bounds).x[2]
    collective = min(max(wrench[0], c_lo), c_hi)
    return np.array([collective, alpha * wrench[1], alpha * wrench[2], beta * wrench[3]])


@pytest.mark.parametrize("layout", [Layout.X, Layout.PLUS])
@pytest.mark.parametrize("cap", [math.inf, 12.0])
def test_airmode_matches_linprog(layout: Layout, cap: float) -> None:
    """The reference mixer and the compiled one (``controllers.kernel.mixer``)."""
    params = VehicleParams(layout=layout)
    mixer = Mixer(params, thrust_min=0.0, thrust_max=HI)
    pid = ChannelSpec(PidGains(1.0, 0.0, 0.0, 0.0))
    row = pack([CascadeSpec(params, (pid,) * 6, 0.0, HI, max_tilt=0.3)], 1e-3).params[0]
    compiled = np.empty(4)
    rng = np.random.default_rng(3)
    for _ in range(150):
        wrench = np.array([rng.uniform(-5, 45), *rng.normal(0, 4, 2), rng.normal(0, 0.3)])
        forces = mixer.mix_airmode(wrench, cap)
        assert np.all(forces >= 0.0) and np.all(forces <= HI)
        assert forces.sum() <= cap + 1e-9
        expected = airmode_by_linprog(mixer, wrench, cap)
        np.testing.assert_allclose(mixer.allocate(forces), expected, atol=1e-6)
        kernel_mix_airmode(row, wrench, cap, compiled)
        np.testing.assert_allclose(mixer.allocate(compiled), expected, atol=1e-6)


def test_airmode_is_the_inverse_when_feasible_and_keeps_torque_when_not() -> None:
    params = VehicleParams()
    mixer = Mixer(params, thrust_min=0.0, thrust_max=HI)
    feasible = mixer.allocate(np.array([3.0, 5.0, 4.0, 6.0]))
    np.testing.assert_allclose(mixer.mix_airmode(feasible), mixer.mix(feasible), atol=1e-12)
    # a roll torque with no collective: collective-first gives no torque at all (collective
    # 0 means every rotor at 0), airmode raises the collective to the least that carries it
    wrench = np.array([0.0, -2.0, 0.0, 0.0])
    np.testing.assert_allclose(mixer.allocate(mixer.mix(wrench))[1], 0.0, atol=1e-12)
    forces = mixer.mix_airmode(wrench)
    np.testing.assert_allclose(mixer.allocate(forces)[1:], wrench[1:], atol=1e-9)
    arm = params.arm_length / math.sqrt(2.0)  # "x" layout: rotors at +-j/sqrt(2)
    assert forces.sum() == pytest.approx(2.0 / arm)  # all on the two -y rotors
    assert forces[1] == pytest.approx(0.0) and forces[2] == pytest.approx(0.0)


def test_collective_cap_is_the_friction_limit() -> None:
    weight, mu = 19.6, 0.75
    for slope_deg in (5.0, 15.0, 20.0):
        s = math.radians(slope_deg)
        for d in (0.0, 0.5 * s):
            cap = pivot_collective_cap(s, d, weight, mu, hold=1.0)
            normal = weight * math.cos(s) - cap * math.cos(d)
            in_plane = weight * math.sin(s) - cap * math.sin(d)
            assert in_plane == pytest.approx(mu * normal)  # on the edge of the cone
    assert pivot_collective_cap(0.3, 0.3, weight, mu, hold=0.9) == pytest.approx(0.9 * weight)
    assert pivot_collective_cap(math.atan(mu) + 0.01, 0.0, weight, mu, hold=0.9) == 0.0


ROTORS_X = (
    (0.247487, -0.247487),
    (0.247487, 0.247487),
    (-0.247487, 0.247487),
    (-0.247487, -0.247487),
)
"""Body (x, y) of the four rotors, "x" layout, Table 1 (``models/quadrotor.xml``)."""


def _breakout_by_moments(roll: float, pitch: float, weight: float) -> float:
    """Second implementation: the least collective whose moment about the uphill contact
    points balances the weight's, from the 3-D geometry at rest and the thrusts the
    attitude-priority mixer gives a pure tipping torque with no yaw at collective demand 0
    (the least collective that carries it)."""
    span, depth, radius = TakeoffConfig().foot
    r = np.array(rotation_zyx(roll, pitch, 0.0))
    normal = r[:, 2]
    down = np.array([normal[0], normal[1], 0.0])  # the deck normal leans downhill
    down /= np.linalg.norm(down)
    signs = ((1, 1), (1, -1), (-1, 1), (-1, -1))
    feet = [r @ np.array([sx * span, sy * span, -depth]) - radius * normal for sx, sy in signs]
    contact = max(feet, key=lambda c: -float(c @ down) + 10.0 * float(c[2]))
    axis = np.cross(down, normal)  # turning about it raises the downhill side
    axis /= np.linalg.norm(axis)
    mixer = Mixer(VehicleParams(), thrust_min=0.0, thrust_max=HI)
    tipping = (r.T @ axis)[:2]
    thrusts = mixer.mix_airmode(np.array([0.0, *(0.5 * tipping), 0.0]))
    assert mixer.allocate(thrusts)[3] == pytest.approx(0.0, abs=1e-12)  # premise: no yaw
    rotors = [r @ np.array([x, y, 0.0]) for x, y in ROTORS_X]
    gravity = float(np.cross(-contact, [0.0, 0.0, -weight]) @ axis)
    lift = sum(
        float(np.cross(p - contact, t * normal) @ axis)
        for p, t in zip(rotors, thrusts, strict=True)
    )
    return -gravity / lift * float(thrusts.sum())


@pytest.mark.parametrize(("roll_deg", "pitch_deg"), [(15.0, 0.0), (0.0, 20.0), (10.0, 10.0)])
def test_moment_collective_is_the_statics_of_the_breakout(
    roll_deg: float, pitch_deg: float
) -> None:
    roll, pitch = math.radians(roll_deg), math.radians(pitch_deg)
    foot = TakeoffConfig().foot
    feet = pivot_feet(roll, pitch, foot, TakeoffConfig().pair_tilt)
    a, lever = pivot_levers(rt.pivot_normal(roll, pitch, feet), feet, ROTORS_X)
    across = len(feet) == 2  # a foot pair, or one corner foot on the diagonal
    want = (0.15, 0.397487) if across else (0.212132, 0.387132)  # 10 + 10 deg: near 45 deg
    assert (a, lever) == pytest.approx(want, rel=1e-3)
    weight = VehicleParams().weight
    slope = math.acos(math.cos(roll) * math.cos(pitch))
    got = pivot_moment_collective(slope, 0.0, weight, a, lever, foot[1] + foot[2])
    assert got == pytest.approx(_breakout_by_moments(roll, pitch, weight), rel=1e-4)
    level = pivot_moment_collective(slope, slope, weight, a, lever, foot[1] + foot[2])
    assert level == pytest.approx(weight * a / lever)  # once level: the COM's lever alone


def test_new_pivot_functions_equal_their_reference() -> None:
    """``controllers.kernel.takeoff`` against ``controllers.takeoff`` to round-off, on random
    resting poses: levers, moment collective, tipping torques, level test, slip governor
    and its relief, the breakout ramp and the set-down fade."""
    rng = np.random.default_rng(5)
    cfg = TakeoffConfig()
    allocation = Mixer(VehicleParams()).matrix
    rotors = tuple((-float(allocation[2, i]), float(allocation[1, i])) for i in range(4))
    mask = np.empty(4)
    for _ in range(300):
        roll, pitch = rng.normal(0.0, 0.25, 2)
        kt.pivot_feet(roll, pitch, cfg.foot[0], cfg.foot[1], cfg.pair_tilt, mask)
        feet = rt.pivot_feet(roll, pitch, cfg.foot, cfg.pair_tilt)
        assert kt.downhill(roll, pitch) == pytest.approx(
            rt.downhill(roll, pitch), rel=1e-12, abs=1e-15
        )
        n = rt.pivot_normal(roll, pitch, feet)
        assert kt.pivot_normal(roll, pitch, mask) == pytest.approx(n, rel=1e-12, abs=1e-15)
        levers = rt.pivot_levers(n, feet, rotors)
        got = kt.pivot_levers(*n, mask, cfg.foot[0], allocation)
        assert got == pytest.approx(levers, rel=1e-12)
        slope, rotation = abs(roll) + abs(pitch), rng.uniform(0.0, 0.5)
        args = (slope, rotation, 19.6, *levers, 0.14)
        assert kt.pivot_moment_collective(*args) == pytest.approx(
            rt.pivot_moment_collective(*args), rel=1e-12
        )
        tau = tuple(rng.normal(0.0, 1.0, 3))
        pair = len(feet) == 2
        want = rt.pivot_torques(*tau, n, pair)
        assert kt.pivot_torques(*tau, *n, pair) == pytest.approx(want, rel=1e-12, abs=1e-15)
        tilt = tuple(rng.normal(0.0, 0.01, 2))
        assert kt.pivot_level(*tilt, *n, pair, 0.01) == rt.pivot_level(*tilt, n, pair, 0.01)
        slip = rng.uniform(0.0, 0.005)
        want = rt.slip_governor(slip, 0.002, 0.004)
        assert kt.slip_governor(slip, 0.002, 0.004) == pytest.approx(want, rel=1e-12)
        slope, turned = rng.uniform(0.0, 0.4), rng.uniform(0.0, 0.5)
        relief = rt.slip_relief(want, slope, turned)
        assert kt.slip_relief(want, slope, turned) == pytest.approx(relief, rel=1e-12)
        elapsed, duration = rng.uniform(0.0, 1.5), rng.uniform(0.3, 0.6)
        fade = rt.setdown_fade(elapsed, duration, turned, slope + 0.01, 0.6)
        assert kt.setdown_fade(elapsed, duration, turned, slope + 0.01, 0.6) == pytest.approx(
            fade, rel=1e-12, abs=1e-15
        )
        assert kt.breakout_ramp(elapsed, 0.1) == rt.breakout_ramp(elapsed, 0.1)
    assert rt.pivot_torques(1.0, 2.0, 3.0, (0.0, -1.0), True) == (1.0, 0.0, 0.0)  # roll axis
    assert rt.slip_governor(0.003, 0.002, 0.004) == pytest.approx(0.5)


def test_foot_slip_ignores_rolling_about_the_uphill_feet_and_sees_a_slide() -> None:
    cfg = TakeoffConfig()
    span, depth, radius = cfg.foot
    rest = (0.25, 0.0, 0.0)  # roll slope: the +y feet are uphill
    feet = ((span, span, -depth), (-span, span, -depth))
    r0 = np.array(rotation_zyx(*rest))
    normal = r0[:, 2]
    p0 = np.array([0.1, -0.2, 0.7])
    contact0 = p0 + r0 @ np.array([0.0, span, -depth]) - radius * normal
    axis = r0[:, 0]  # the uphill feet line
    for angle in (0.05, 0.15, 0.25):
        # roll the body by -angle about the axis through the sphere centres, then add the
        # sphere's rolling: the contact point moves r * angle along the deck, no slide
        roll = rest[0] - angle
        r1 = np.array(rotation_zyx(roll, 0.0, 0.0))
        centre0 = contact0 + radius * normal
        centre1 = centre0 + radius * np.cross(-angle * axis, normal)
        p1 = centre1 - r1 @ np.array([0.0, span, -depth])
        slide = foot_slip(tuple(p0), rest, tuple(p1), (roll, 0.0, 0.0), feet, radius)
        assert slide < 1e-4
        shifted = foot_slip(
            tuple(p0),
            rest,
            tuple(p1 + np.array([0.0, -0.006, 0.0])),
            (roll, 0.0, 0.0),
            feet,
            radius,
        )
        assert shifted == pytest.approx(0.006, abs=2e-4)


def test_pivot_step_sequence() -> None:
    cfg = TakeoffConfig(mode="pivot")
    step = dict(duration=0.6, slip=0.0, vertical_velocity=0.0, takeoff=cfg)
    assert pivot_step(elapsed=0.3, level_held=0.0, **step) is TakeoffPhase.PIVOT
    # ramp over but not yet level long enough
    assert pivot_step(elapsed=0.7, level_held=0.05, **step) is TakeoffPhase.PIVOT
    assert pivot_step(elapsed=0.7, level_held=cfg.pivot_settle, **step) is TakeoffPhase.SPOOLED
    # the deck still rising: wait for the top of the heave, at most heave_wait
    rising = {**step, "vertical_velocity": 0.1}
    assert pivot_step(elapsed=0.7, level_held=cfg.pivot_settle, **rising) is TakeoffPhase.PIVOT
    long = cfg.pivot_settle + cfg.heave_wait
    assert pivot_step(elapsed=4.5, level_held=long, **rising) is TakeoffPhase.SPOOLED
    # slide and timeout
    slid = {**step, "slip": 1.01 * cfg.slip_limit}
    assert pivot_step(elapsed=0.2, level_held=0.0, **slid) is TakeoffPhase.ABORTED_SLID
    late = 0.6 + cfg.pivot_timeout
    assert pivot_step(elapsed=late, level_held=0.0, **step) is TakeoffPhase.ABORTED_CANNOT_LEVEL
    # sliding near level: lift off at once, even past the slide that aborts
    sliding = {**step, "slip": 1.01 * cfg.slip_limit, "near_level": True}
    assert pivot_step(elapsed=0.2, level_held=0.0, **sliding) is TakeoffPhase.SPOOLED
    creeping = {**step, "slip": 0.99 * cfg.slip_yield, "near_level": True}
    assert pivot_step(elapsed=0.2, level_held=0.0, **creeping) is TakeoffPhase.PIVOT


def test_a_moving_decks_pitch_keeps_the_uphill_pair_and_its_line() -> None:
    """15 deg of roll with the deck pitched 1.5 deg (tilted_deck's motion) pivots on the two
    uphill feet about their own line (body x), not about the downhill direction's normal;
    10 + 10 deg (a 14.1 deg diagonal) keeps its one corner foot."""
    cfg = TakeoffConfig()
    span, depth, _ = cfg.foot
    roll, pitch = math.radians(15.0), math.radians(1.5)
    feet = pivot_feet(roll, pitch, cfg.foot, cfg.pair_tilt)
    assert set(feet) == {(span, span, -depth), (-span, span, -depth)}
    assert rt.pivot_normal(roll, pitch, feet) == pytest.approx((0.0, -1.0))
    assert rt.downhill(roll, pitch)[0] > 0.05  # premise: the downhill direction is not it
    assert len(pivot_feet(math.radians(15.0), math.radians(1.0), cfg.foot, 0.0)) == 1
    corner = pivot_feet(math.radians(10.0), math.radians(10.0), cfg.foot, cfg.pair_tilt)
    assert len(corner) == 1


def test_slip_relief_cuts_at_the_breakout_and_not_near_level() -> None:
    """The governor's cut buys normal force only while lean is left: the full cut at the
    breakout, none once level; the set-down holds the raised side in proportion to the
    turn left and fades after its ramp; the breakout ramp rises over breakout_time."""
    slope = math.radians(16.0)
    assert rt.slip_relief(0.25, slope, 0.0) == pytest.approx(0.25)
    assert rt.slip_relief(0.25, slope, slope) == pytest.approx(1.0)
    assert rt.slip_relief(0.25, 0.0, 0.0) == pytest.approx(0.25)  # level deck: the full cut
    half = math.radians(8.0)
    want = 1.0 - 0.75 * math.sin(slope - half) / math.sin(slope)
    assert rt.slip_relief(0.25, slope, half) == pytest.approx(want)
    assert rt.setdown_fade(0.2, 0.3, slope, slope, 0.6) == pytest.approx(1.0)
    assert rt.setdown_fade(0.2, 0.3, 0.0, slope, 0.6) == pytest.approx(0.0)
    assert rt.setdown_fade(0.6, 0.3, slope, slope, 0.6) == pytest.approx(0.5)
    assert rt.setdown_fade(1.0, 0.3, slope, slope, 0.6) == pytest.approx(0.0)
    assert rt.breakout_ramp(0.05, 0.1) == pytest.approx(0.5)
    assert rt.breakout_ramp(0.3, 0.1) == 1.0 and rt.breakout_ramp(0.0, 0.0) == 1.0


def _cascade(**takeoff: float | str):
    ps = load_parameter_set("tuned")
    tk = {**ps.takeoff.__dict__, "mode": "pivot", **takeoff}
    ps = type(ps)(**{**ps.__dict__, "takeoff": TakeoffConfig(**tk)})
    return build_controller(
        "ladrc",
        params=VehicleParams(),
        parameter_set=ps,
        dt=0.001,
        thrust_min=0.0,
        thrust_max=HI,
        on_ground=True,
    )


def _pivoted(slope: float, roll: float) -> np.ndarray:
    """COM position after rolling from ``slope`` to ``roll`` about the uphill (+y) feet,
    their spheres rolling on the deck without sliding (rest COM at (0, 0, 0.7))."""
    span, depth, radius = TakeoffConfig().foot
    foot = np.array([0.0, span, -depth])
    r0 = np.array(rotation_zyx(slope, 0.0, 0.0))
    r1 = np.array(rotation_zyx(roll, 0.0, 0.0))
    centre0 = np.array([0.0, 0.0, 0.7]) + r0 @ foot
    centre1 = centre0 + radius * np.cross((roll - slope) * r0[:, 0], r0[:, 2])
    return centre1 - r1 @ foot


def _measure(
    roll: float, z: float = 0.7, vz: float = 0.0, slope: float | None = None
) -> Measurement:
    position = np.array([0.0, 0.0, z]) if slope is None else _pivoted(slope, roll)
    return Measurement(
        position=position,
        velocity=np.array([0.0, 0.0, vz]),
        euler=np.array([roll, 0.0, 0.0]),
        euler_rates=np.zeros(3),
        body_rates=np.zeros(3),
    )


def test_cascade_pivots_on_the_downhill_rotors_then_lifts_off() -> None:
    """Synthetic pivot: the measured roll follows the roll target with a 20 ms lag."""
    cascade = _cascade()
    names = cascade.internal_names
    slope = math.radians(15.0)
    cascade.reset(_measure(slope), Reference(position=np.array([0.0, 0.0, 0.7]), yaw=0.0))
    roll, phases, pivot_forces = slope, [], []
    for k in range(3000):
        ref_z = 0.7 + (0.02 if k >= 100 else 0.0)
        measured = _measure(roll, slope=slope)
        forces = cascade.update(k * 1e-3, measured, Reference(np.array([0, 0, ref_z]), 0.0))
        internals = cascade.internals()
        phase = TakeoffPhase(int(internals[names.index("phase")]))
        if not phases or phases[-1] is not phase:
            phases.append(phase)
        if phase is TakeoffPhase.PIVOT:
            pivot_forces.append(forces)
            roll += (internals[names.index("roll_target")] - roll) * 1e-3 / 0.02
        if phase is TakeoffPhase.SPOOLED:
            break
    assert phases == [TakeoffPhase.IDLE, TakeoffPhase.PIVOT, TakeoffPhase.SPOOLED]
    forces = np.array(pivot_forces)
    weight = VehicleParams().weight
    cap = pivot_collective_cap(slope, 0.0, weight, 0.75, 0.9)
    assert forces.sum(axis=1).max() <= max(cap, 0.9 * weight) + 1e-9
    # a positive roll (uphill +y) is levelled by the -y rotors (1 and 4, "x" layout)
    assert forces[:200, [0, 3]].sum() > 5.0 * forces[:200, [1, 2]].sum()


def test_cascade_refuses_a_slope_beyond_max_slope() -> None:
    cascade = _cascade(max_slope=0.3)
    cascade.reset(_measure(0.35), Reference(position=np.array([0.0, 0.0, 0.7]), yaw=0.0))
    names = cascade.internal_names
    for k in range(200):
        forces = cascade.update(k * 1e-3, _measure(0.35), Reference(np.array([0, 0, 0.8]), 0.0))
    assert cascade.internals()[names.index("phase")] == TakeoffPhase.ABORTED_CANNOT_LEVEL
    assert np.all(forces == 0.0)


def test_a_slope_the_feet_cannot_hold_at_the_breakout_is_refused_at_once() -> None:
    """``tan s* = mu (L - a) / (L + mu h)`` (docs/slope_takeoff.md): 20.3 deg at the
    design friction 0.75 across a foot pair; just below it the pivot starts, just above
    the take-off ends ``ABORTED_CANNOT_LEVEL`` with the rotors never spun up."""
    mu, (a, lever), h = 0.75, (0.15, 0.397487), 0.14
    limit = math.atan(mu * (lever - a) / (lever + mu * h))
    for slope, want in ((limit - 0.005, TakeoffPhase.PIVOT), (limit + 0.005, None)):
        cascade = _cascade(pivot_friction=mu)
        cascade.reset(_measure(slope), Reference(position=np.array([0.0, 0.0, 0.7]), yaw=0.0))
        names = cascade.internal_names
        spun = 0.0
        for k in range(150):
            ref = Reference(np.array([0.0, 0.0, 0.7 + (0.02 if k >= 100 else 0.0)]), 0.0)
            spun = max(spun, float(cascade.update(k * 1e-3, _measure(slope), ref).sum()))
        phase = cascade.internals()[names.index("phase")]
        if want is None:
            assert phase == TakeoffPhase.ABORTED_CANNOT_LEVEL and spun == 0.0
        else:
            assert phase == want and spun > 1.0


def test_takeoff_mode_is_validated() -> None:
    with pytest.raises(ValueError, match="mode"):
        TakeoffConfig(mode="hop")
    with pytest.raises(ValueError, match="pivot_mixer"):
        TakeoffConfig(pivot_mixer="yaw_first")
