"""Take-off from a (tilted, moving) deck: the ground phase of the cascade.

A vehicle resting on a tilted deck must not fight the deck. If the full cascade ran from
the first sample it would (a) command hover thrust at once, along a body axis tilted with
the deck, so the vehicle floats and slides downhill, and (b) try to level itself while its
feet are on the deck, rocking on them; its observers would meanwhile learn the contact
forces as "disturbance" and carry that estimate into the air. The paper's motivating case
(Qiao et al. 2022, section 1: take-off "not on a horizontal plane") needs a take-off rule,
which the paper does not give; ours is the one autopilots use (a land detector's
"landed" state at arming, spool-up when the altitude set-point rises):

``IDLE``
    On the deck, rotors at their minimum. Every channel is re-initialised to the
    measurement at each sample, so no observer or integrator accumulates contact forces.
    Left when the altitude reference is more than ``spool_threshold`` above the vehicle.
``SPOOLED``
    Climbing off the deck: the altitude loop runs from a clean start; the attitude
    references start at the attitude measured at spool-up (the deck's), so the thrust is
    normal to the deck and the feet leave it together, and blend linearly into the
    position loop's targets as the vehicle climbs: fraction ``h / clearance`` at ``h`` m
    above the spool-up height. Holding the deck's attitude until ``clearance`` let the
    vehicle accelerate downhill at g tan(15 deg) = 2.6 m/s^2 on tilted_deck (measured).
    Leveling by an angle ``a`` lowers the uphill feet by about ``0.15 sin a + 0.12 (1 -
    cos a)`` m (``models/quadrotor.xml``: feet 0.15 m out, 0.12 m below the COM), 0.043 m
    for 15 deg, about the 0.048 m climbed normal to a 15 deg deck at ``clearance`` = 0.05
    m; the exact rigid-body check (``tests/controllers/test_takeoff_clearance.py``) keeps
    the uphill feet above the deck plane at every fraction, by 0.09 mm at worst (0.04 m
    would touch). In flight the margin is larger: the attitude lags its reference and the
    vehicle drifts downhill, away from the deck. Every centimetre climbed tilted adds
    downhill drift (tuned set on tilted_deck, measured: 0.1 m levelled 2.0 s after
    lift-off on 3 of 10 seeds; 0.05 m levels within 1.28 s on all 10, no re-contact).
    The horizontal loops stay re-initialised on the measured drift.
    Left once the vehicle is ``clearance`` above its spool-up height.
``FLYING``
    The full cascade. Latched: the vehicle never returns to the ground phase by itself.
    The horizontal drift at take-over (position and velocity off the reference) becomes an
    offset on the x/y reference that returns smoothly to zero
    (``controllers.cascade.takeover_offset``), so the loops do not saturate the tilt to
    recover it at once (which limit-cycled, measured on tilted_deck). The return has two
    stages, as an autopilot's "level first, then navigate back" after an upset:

    * **hold** (``hold_time`` = 1.6 s after take-over, i.e. until about 1.8 s after
      lift-off, past the window in which the vehicle must become level): the offset decays
      as ``(s + hold_bandwidth)^2`` with ``hold_bandwidth`` = 1.3 rad/s, slowly, so the x/y
      loops brake the drift without also pulling hard back towards the hover point; the
      attitude then settles early. Measured (tuned set with x/y ``omega_o`` 15, gust 3 N):
      one critically damped decay at 1.5 rad/s levelled tilted_deck with 2 mm / 0.1 deg
      sensor noise within 1.5 s of lift-off on 1 of 3 seeds (1.60, 1.68 s late); 1.2 rad/s
      levelled all three (<= 1.10 s) but was then never within 0.05 m of the hover point
      in the 4.5 s run, on those and on all 10 noise-free seeds.
    * **return** (from ``hold_time`` on): re-based where it is (offset and rate continuous)
      and decaying at ``return_bandwidth`` = 2.5 rad/s, so the hover point is reached in
      time (tilted_deck within 0.05 m 2.55-2.70 s after lift-off, seeds 0-19).

    Equal bandwidths give the single decay of the earlier rule (the ``paper*`` sets).
    Not solved by this rule (measured, tuned set, seeds 0-19): tilted_deck with its gust
    off, downhill, or at 6 N uphill. With no gust the vehicle stops about 0.8 m downhill
    1.1 s after lift-off at the 0.2 rad tilt limit and then has to tilt again to return;
    a downhill gust adds to the drift. At 6 N the x/y loop rings after the gust (the roll
    lags its target by about 0.2 s) whatever the return bandwidths. README, "Reproducing
    the paper", shows the sweep over the gust.
"""

from __future__ import annotations

import math
from enum import IntEnum

from controllers.settings import TakeoffConfig

__all__ = [
    "TakeoffPhase",
    "breakout_ramp",
    "downhill",
    "foot_slip",
    "leashed",
    "min_jerk",
    "pivot_collective_cap",
    "pivot_duration",
    "pivot_feet",
    "pivot_level",
    "pivot_levers",
    "pivot_moment_collective",
    "pivot_normal",
    "pivot_reference",
    "pivot_rotation",
    "pivot_step",
    "pivot_torques",
    "rotation_zyx",
    "setdown_fade",
    "slip_governor",
    "slip_relief",
    "slope_angle",
]


class TakeoffPhase(IntEnum):
    """Phase of the take-off state machine (recorded as the internal ``phase``).

    ``PIVOT`` and the two ``ABORTED_*`` phases occur only with ``takeoff.mode: pivot``;
    the abort reason is the phase value itself, so the telemetry says how a refused
    take-off ended (``quadsim.analysis.metrics``, ``takeoff.abort``).
    """

    IDLE = 0
    SPOOLED = 1
    FLYING = 2
    PIVOT = 3
    """On the uphill feet: levelling the thrust axis before lift-off (slope take-off)."""
    ABORTED_SLID = 4
    """The pivot feet slid more than ``slip_limit``: rotors idle, stays on the deck."""
    ABORTED_CANNOT_LEVEL = 5
    """The slope exceeds ``max_slope`` or the pivot did not level in time: rotors idle."""


# ---------------------------------------------------------------- slope pivot (pure functions)
# Each takes and returns floats / tuples only (no objects), so a numba kernel can copy it.


def slope_angle(roll: float, pitch: float) -> float:
    """Tilt of the body z axis from vertical, rad: ``arccos(cos roll cos pitch)``."""
    return math.acos(min(1.0, max(-1.0, math.cos(roll) * math.cos(pitch))))


def rotation_zyx(roll: float, pitch: float, yaw: float) -> tuple[tuple[float, ...], ...]:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (Qiao et al. 2022, Eq. 1) as three row tuples."""
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cp, sp = math.cos(yaw), math.sin(yaw)
    return (
        (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
        (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
        (-st, ct * sf, ct * cf),
    )


def _apply(r: tuple[tuple[float, ...], ...], v: tuple[float, float, float]) -> tuple:
    return tuple(r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2] for i in range(3))


def min_jerk(fraction: float) -> tuple[float, float, float]:
    """Minimum-jerk blend ``s = 10 u^3 - 15 u^4 + 6 u^5`` and its first two derivatives
    with respect to ``u`` = ``fraction``, clipped to [0, 1]."""
    u = min(max(fraction, 0.0), 1.0)
    s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
    ds = 30.0 * u * u * (1.0 - u) * (1.0 - u)
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return s, ds, dds


def pivot_duration(slope: float, pivot_rate: float, pivot_min_time: float) -> float:
    """Length of the attitude ramp, s: ``max(pivot_min_time, slope / pivot_rate)``."""
    return max(pivot_min_time, slope / pivot_rate)


def pivot_reference(
    start: tuple[float, float], end: tuple[float, float], elapsed: float, duration: float
) -> tuple[float, float, float, float, float, float]:
    """Roll and pitch references ``elapsed`` s into a ramp of ``duration`` s.

    A minimum-jerk ramp from ``start`` to ``end`` (roll, pitch; rad): the pivot's from the
    deck's attitude to level, the set-down's back. Returns (roll, roll rate, roll
    acceleration, pitch, pitch rate, pitch acceleration) in rad, rad/s, rad/s^2 (the rates
    and accelerations are the channels' feed-forward).
    """
    s, ds, dds = min_jerk(elapsed / duration)
    k1, k2 = ds / duration, dds / (duration * duration)
    d_roll, d_pitch = end[0] - start[0], end[1] - start[1]
    return (
        start[0] + d_roll * s,
        d_roll * k1,
        d_roll * k2,
        start[1] + d_pitch * s,
        d_pitch * k1,
        d_pitch * k2,
    )


def leashed(reference: float, measured: float, lead: float) -> float:
    """``reference`` moved to within ``lead`` of ``measured`` (rad): the pivot's leash."""
    return min(max(reference, measured - lead), measured + lead)


def pivot_feet(
    rest_roll: float, rest_pitch: float, foot: tuple[float, float, float], pair_tilt: float
) -> tuple[tuple[float, float, float], ...]:
    """Body-frame centres of the feet the pivot turns about: those within ``2 foot[0]
    sin(pair_tilt)`` m of the highest foot at rest (``TakeoffConfig.pair_tilt``): the
    uphill pair across a slope, one corner on a diagonal one, all four on a level deck.
    Yaw does not change which feet are uphill."""
    span, depth, _ = foot
    feet = [(sx * span, sy * span, -depth) for sx in (1.0, -1.0) for sy in (1.0, -1.0)]
    r = rotation_zyx(rest_roll, rest_pitch, 0.0)
    heights = [_apply(r, f)[2] for f in feet]
    top = max(heights)
    band = 2.0 * span * math.sin(pair_tilt)
    return tuple(f for f, z in zip(feet, heights, strict=True) if z >= top - band)


def foot_slip(
    rest_position: tuple[float, float, float],
    rest_euler: tuple[float, float, float],
    position: tuple[float, float, float],
    euler: tuple[float, float, float],
    feet: tuple[tuple[float, float, float], ...],
    radius: float,
) -> float:
    """Largest horizontal slide of the pivot ``feet`` since rest, m (rolling removed).

    Foot centre ``c = p + R f``. A sphere of ``radius`` r rolling without slip on a plane of
    normal ``n`` moves its centre by ``r (theta x n)`` for a rotation vector ``theta``; that
    part is removed, using the small-rotation vector of ``R R0^T`` and the resting normal
    ``n = R0 e3``. Horizontal (world x, y) only, so a heaving deck (vertical motion) reads
    as no slide; the slide along a slope of angle s shows as ``cos s`` of it.
    """
    r0 = rotation_zyx(*rest_euler)
    r1 = rotation_zyx(*euler)
    # relative rotation R1 R0^T and its (small-angle) rotation vector
    rel = [[sum(r1[i][k] * r0[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
    theta = (
        0.5 * (rel[2][1] - rel[1][2]),
        0.5 * (rel[0][2] - rel[2][0]),
        0.5 * (rel[1][0] - rel[0][1]),
    )
    size = math.sqrt(theta[0] ** 2 + theta[1] ** 2 + theta[2] ** 2)
    if size > 1e-12:  # the skew part holds sin(angle): scale to the angle itself
        scale = math.asin(min(size, 1.0)) / size
        theta = (theta[0] * scale, theta[1] * scale, theta[2] * scale)
    n = (r0[0][2], r0[1][2], r0[2][2])
    roll_x = radius * (theta[1] * n[2] - theta[2] * n[1])
    roll_y = radius * (theta[2] * n[0] - theta[0] * n[2])
    worst = 0.0
    for f in feet:
        c0 = _apply(r0, f)
        c1 = _apply(r1, f)
        dx = position[0] + c1[0] - rest_position[0] - c0[0] - roll_x
        dy = position[1] + c1[1] - rest_position[1] - c0[1] - roll_y
        worst = max(worst, math.hypot(dx, dy))
    return worst


def downhill(rest_roll: float, rest_pitch: float) -> tuple[float, float]:
    """Unit downhill direction in the body plane at rest: the body-frame horizontal part of
    gravity, ``(sin pitch, -sin roll cos pitch)`` normalised; ``-y`` on a level deck."""
    nx, ny = math.sin(rest_pitch), -math.sin(rest_roll) * math.cos(rest_pitch)
    size = math.hypot(nx, ny)
    return (nx / size, ny / size) if size > 1e-12 else (0.0, -1.0)


def pivot_normal(
    rest_roll: float, rest_pitch: float, feet: tuple[tuple[float, float, float], ...]
) -> tuple[float, float]:
    """Unit body-plane direction the pivot tips towards. On a foot pair the normal of the
    feet's line, from them towards the COM: the pair turns about its own line whatever
    the deck's tilt along it, so a torque about any other axis would shift the load
    between the two feet. Else :func:`downhill`."""
    if len(feet) == 2:
        mx, my = feet[0][0] + feet[1][0], feet[0][1] + feet[1][1]
        size = math.hypot(mx, my)
        return (-mx / size, -my / size)
    return downhill(rest_roll, rest_pitch)


def pivot_torques(
    tau_x: float, tau_y: float, tau_z: float, n: tuple[float, float], pair: bool
) -> tuple[float, float, float]:
    """The torque (N m) the pivot demands: on a foot ``pair`` only the part about the
    tipping axis ``e_z x n`` (``n`` = :func:`pivot_normal`: the pair's line), no yaw;
    else unchanged.

    The two feet hold the other two axes, so a channel there moves nothing: its observer
    would learn its own command as a disturbance and wind it up (measured: the yaw channel
    saturated on its feet), and the torque shifts the load between the two feet until the
    lighter one slides and the vehicle twists. One pivot foot (a diagonal slope) holds
    nothing but the tipping, so all three pass.
    """
    if not pair:
        return tau_x, tau_y, tau_z
    ax, ay = -n[1], n[0]
    about = tau_x * ax + tau_y * ay
    return about * ax, about * ay, 0.0


def pivot_level(
    roll: float, pitch: float, n: tuple[float, float], pair: bool, tolerance: float
) -> bool:
    """Level enough to lift off: ``|roll|, |pitch| < tolerance`` (rad); on a foot ``pair``
    only the tilt about the tipping axis (small angles, ``n`` = :func:`pivot_normal`). The
    feet set the other, the deck's own tilt about that axis, which a moving deck changes
    and :func:`pivot_torques` does not fight; the flight after lift-off levels it."""
    if pair:
        return abs(roll * -n[1] + pitch * n[0]) < tolerance
    return abs(roll) < tolerance and abs(pitch) < tolerance


def pivot_levers(
    n: tuple[float, float],
    feet: tuple[tuple[float, float, float], ...],
    rotors: tuple[tuple[float, float], ...],
) -> tuple[float, float]:
    """(a, L), m: the COM's distance downhill of the pivot feet, and the thrust's lever.

    Along the direction ``n`` the pivot tips towards (:func:`pivot_normal`): ``a = max(-f
    . n)`` over the pivot ``feet`` (body-frame centres). ``L`` is the moment about the feet
    per newton of the least collective that carries a pure tipping torque with no yaw:
    thrusts ``c / 4 + k g_i`` with ``g_i = r_i . n`` over the ``rotors`` (body (x, y); this
    distribution has no collective, no yaw and its torque about the tipping axis, for
    either layout), ``k`` as large as keeps every rotor >= 0, so ``L = a + sum g_i^2 / (4
    max(-g_i))``. Across a foot pair of Table 1's vehicle ``a = 0.15``, ``L = 0.397`` (the
    downhill pair carries it all); on the diagonal ``a = 0.212``, ``L = 0.387``: the
    corner rotor (0.562 m out) carries half, the two side rotors (on the axis through the
    COM) a quarter each, to balance its reaction torque (docs/slope_takeoff.md, "The slope
    limit").
    """
    nx, ny = n
    a = max(-(f[0] * nx + f[1] * ny) for f in feet)
    g = [r[0] * nx + r[1] * ny for r in rotors]
    return a, a + sum(v * v for v in g) / (len(g) * max(-v for v in g))


def pivot_moment_collective(
    slope: float, rotation: float, weight: float, a: float, lever: float, height: float
) -> float:
    """Least collective (N) whose moment about the pivot feet balances the weight's.

    After pivoting by ``rotation`` d (rad) on a deck of ``slope`` s the body still leans
    ``b = s - min(d, s)``; the COM, ``a`` m downhill of the feet and ``height`` h m above
    their contact points (body frame), has the horizontal lever ``a cos b + h sin b``,
    and the thrust on the rotors ``lever`` L m downhill acts at L:
    ``T = W (a cos b + h sin b) / L`` (Table 1: 8.9 N at 15 deg, 7.4 N once level).
    """
    b = slope - min(rotation, slope)
    return weight * (a * math.cos(b) + height * math.sin(b)) / lever


def slip_governor(slip: float, slip_yield: float, slip_limit: float) -> float:
    """Fraction of the collective cap left after a slide of ``slip`` m: 1 up to
    ``slip_yield``, falling linearly to 0 at ``slip_limit``."""
    return min(1.0, max(0.0, (slip_limit - slip) / (slip_limit - slip_yield)))


def slip_relief(governor: float, slope: float, rotation: float) -> float:
    """The :func:`slip_governor` fraction ``g`` applied in proportion to what it buys:
    ``1 - (1 - g) min(1, sin b / sin s)``, ``b = s - min(d, s)`` the lean left after
    pivoting by ``d`` on a deck of slope ``s`` (rad).

    The feet's load ratio ``F / N = (W sin s - T sin d) / (W cos s - T cos d)``
    (:func:`pivot_collective_cap`) falls with the thrust at the rate ``W sin(s - d) /
    N^2``: at the breakout (``b = s``) less thrust gives the feet their friction back
    (the full cut), near level it gives nothing (``F / N = tan s`` whatever ``T``) and only
    drops the raised side back onto the deck. On a level deck (``s = 0``) the full cut.
    """
    if slope <= 0.0:
        return governor
    lean = slope - min(rotation, slope)
    return 1.0 - (1.0 - governor) * min(1.0, math.sin(lean) / math.sin(slope))


def pivot_rotation(
    rest_euler: tuple[float, float, float], euler: tuple[float, float, float]
) -> float:
    """Angle between the resting and the current body z axes, rad (how far it has pivoted)."""
    r0 = rotation_zyx(*rest_euler)
    r1 = rotation_zyx(*euler)
    cos = sum(r0[i][2] * r1[i][2] for i in range(3))
    return math.acos(min(1.0, max(-1.0, cos)))


def pivot_collective_cap(
    slope: float, rotation: float, weight: float, friction: float, hold: float
) -> float:
    """Largest collective (N) for which the uphill feet hold by friction ``friction``.

    Quasi-static, on a deck of ``slope`` s (rad) after pivoting by ``rotation`` d (rad,
    towards level): the thrust ``T`` along the body z axis, at ``d`` from the deck normal,
    leaves the normal force ``N = W cos s - T cos d`` and asks the feet for the in-plane
    force ``F = W sin s - T sin d``; ``F <= mu N`` gives ``T <= W (mu cos s - sin s) / (mu
    cos d - sin d)``. At ``d = 0`` this is the breakout (all four feet still down, the
    hardest moment); it grows to ``W`` at level. Capped to ``hold W``, at least 0 (a slope
    steeper than ``atan(mu)`` allows no thrust at all).
    """
    d = min(rotation, slope)
    denominator = friction * math.cos(d) - math.sin(d)
    numerator = friction * math.cos(slope) - math.sin(slope)
    if numerator <= 0.0:
        return 0.0
    cap = weight * numerator / denominator if denominator > 0.0 else math.inf
    return max(0.0, min(cap, hold * weight))


def breakout_ramp(elapsed: float, breakout_time: float) -> float:
    """Fraction of the collective cap ``elapsed`` s into the pivot: ``min(1, elapsed /
    breakout_time)``, 1 with no ramp."""
    if breakout_time <= 0.0:
        return 1.0
    return min(1.0, elapsed / breakout_time)


def setdown_fade(
    elapsed: float, duration: float, rotation: float, slope: float, abort_time: float
) -> float:
    """Fraction of the collective cap in the set-down after an abort, ``elapsed`` s ago:
    ``min(1, d / s)``, how far the vehicle is still turned from the deck (``d`` rad on a
    deck of slope ``s``), times a linear fade from 1 to 0 over ``abort_time`` s once the
    ramp back (``duration`` s) is over.

    The thrust brakes the raised side's fall back onto the downhill feet and is gone once
    they are down; an abort at the breakout (``d`` ~ 0: a downhill gust the feet cannot
    hold) sets down with none, so the sliding feet get their normal force back. Fading the
    cap on a clock from the abort, and the slip governor's cut at ``slip_limit``, dropped
    the raised side: 60 deg/s at the deck and 30-180 deg of roll after ``slid`` aborts
    on tilted_deck (measured, docs/slope_takeoff.md).
    """
    raised = min(1.0, rotation / slope)
    if abort_time <= 0.0:
        return raised if elapsed < duration else 0.0
    return raised * min(1.0, max(0.0, 1.0 - (elapsed - duration) / abort_time))


def pivot_step(
    *,
    elapsed: float,
    duration: float,
    level_held: float,
    slip: float,
    vertical_velocity: float,
    takeoff: TakeoffConfig,
    near_level: bool = False,
) -> TakeoffPhase:
    """The phase after one ``PIVOT`` sample.

    Parameters
    ----------
    elapsed:
        s since the pivot began.
    duration:
        s, length of the attitude ramp (:func:`pivot_duration`).
    level_held:
        s for which |roll| and |pitch| have stayed below ``takeoff.level_tolerance``.
    slip:
        m, filtered :func:`foot_slip`.
    vertical_velocity:
        m/s, measured (the deck's while the vehicle rests on it).
    near_level:
        within ``takeoff.liftoff_lean`` of level (:func:`pivot_level`).

    Returns
    -------
    ``SPOOLED`` (lift off) if the feet slide (``slip > slip_yield``) ``near_level``;
    ``ABORTED_SLID`` if ``slip > slip_limit``; ``SPOOLED`` once the ramp is over,
    level has held ``pivot_settle`` and the deck is not rising (``vertical_velocity <=
    heave_rise_limit``) or the wait for that has lasted ``heave_wait``;
    ``ABORTED_CANNOT_LEVEL`` if not ready ``pivot_timeout`` after the ramp; else ``PIVOT``.
    """
    if near_level and slip > takeoff.slip_yield:
        return TakeoffPhase.SPOOLED
    if slip > takeoff.slip_limit:
        return TakeoffPhase.ABORTED_SLID
    ready = elapsed >= duration and level_held >= takeoff.pivot_settle
    if ready and (
        vertical_velocity <= takeoff.heave_rise_limit
        or level_held >= takeoff.pivot_settle + takeoff.heave_wait
    ):
        return TakeoffPhase.SPOOLED
    if not ready and elapsed >= duration + takeoff.pivot_timeout:
        return TakeoffPhase.ABORTED_CANNOT_LEVEL
    return TakeoffPhase.PIVOT
