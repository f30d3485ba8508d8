"""The landing on a moving deck (``controllers.landing``), compiled.

The pure functions are their scalar references of the same name, operation for operation;
:func:`landing_reference` is ``QuadrotorCascade._landing_phase`` for ``APPROACH`` and
``DESCENT``. The settle (``TOUCHDOWN``, ``LANDED``) re-initialises the channels and lives
in ``controllers.kernel.cascade``.
"""

from __future__ import annotations

import numpy as np

from controllers.kernel.jit import kernel_inline, kernel_jit_internal
from controllers.kernel.layout import (
    M_POSITION,
    M_VELOCITY,
    R_ACCELERATION,
    R_POSITION,
    R_VELOCITY,
    REFERENCE_WIDTH,
)
from controllers.kernel.takeoff import min_jerk
from controllers.phase import Phase

__all__ = [
    "approach_blend",
    "descent_profile",
    "descent_ready",
    "in_contact",
    "landing_reference",
    "touchdown_lead",
]


@kernel_inline
def approach_blend(elapsed: float, duration: float) -> tuple:
    """Minimum-jerk blend fraction and its time derivatives
    (``controllers.landing.approach_blend``)."""
    s, ds, dds = min_jerk(elapsed / duration)
    return s, ds / duration, dds / (duration * duration)


@kernel_inline
def descent_profile(elapsed: float, top: float, bottom: float, speed: float, ramp: float) -> tuple:
    """Height above the deck, rate, acceleration (``controllers.landing.descent_profile``)."""
    if elapsed < ramp:
        u = elapsed / ramp
        s, ds, _ = min_jerk(u)
        height = top - speed * ramp * u * u * u * u * (2.5 - 3.0 * u + u * u)
        rate, accel = -speed * s, -speed * ds / ramp
    else:
        height = top - speed * (elapsed - 0.5 * ramp)
        rate, accel = -speed, 0.0
    if height <= bottom:
        return bottom, 0.0, 0.0
    return height, rate, accel


@kernel_inline
def touchdown_lead(approach_height: float, speed: float, ramp: float) -> float:
    """s from the descent's start to the resting height (``controllers.landing``)."""
    return approach_height / speed + 0.5 * ramp


@kernel_inline
def descent_ready(deck_rate: float, deck_accel: float, lead: float, quiet_rate: float) -> bool:
    """The touchdown rule (``controllers.landing.descent_ready``)."""
    return abs(deck_rate + deck_accel * lead) <= quiet_rate


@kernel_inline
def in_contact(
    height: float,
    altitude_error: float,
    relative_rate: float,
    contact_band: float,
    contact_error: float,
    contact_rate: float,
) -> bool:
    """Touchdown detected (``controllers.landing.in_contact``)."""
    return (
        height <= contact_band and altitude_error > contact_error and relative_rate > -contact_rate
    )


@kernel_jit_internal
def landing_reference(t: float, p, s, m: np.ndarray, r: np.ndarray, out: np.ndarray) -> None:
    """One ``APPROACH`` / ``DESCENT`` sample: the deck filter, the touchdown rule, the
    landing reference (``REFERENCE_WIDTH``,) into ``out`` and the contact check, which sets
    ``TOUCHDOWN`` (``QuadrotorCascade._landing_phase``)."""
    land = p.landing
    gain = p.deck_gain
    s.deck_rate += gain * (r[R_VELOCITY + 2] - s.deck_rate)
    s.deck_accel += gain * (r[R_ACCELERATION + 2] - s.deck_accel)
    ox, oy, oz = p.landing_offset[0], p.landing_offset[1], p.landing_offset[2]
    rest, speed, ramp = land.rest_height, land.descent_speed, land.descent_ramp
    top = rest + land.approach_height
    elapsed = t - s.land_time
    if s.phase == Phase.APPROACH:
        waited = elapsed - land.approach_time - land.hold_time
        lead = touchdown_lead(land.approach_height, speed, ramp)
        quiet = descent_ready(s.deck_rate, s.deck_accel, lead, land.quiet_rate)
        if waited >= 0.0 and (quiet or waited >= land.wait_max):
            s.phase = Phase.DESCENT
            s.land_time = t
            elapsed = 0.0
    d, dv, da = np.empty(3), np.empty(3), np.empty(3)
    if s.phase == Phase.APPROACH:
        b, db, ddb = approach_blend(elapsed, land.approach_time)
        d[0], d[1], d[2] = -ox * b, -oy * b, (top - oz) * b
        dv[0], dv[1], dv[2] = -ox * db, -oy * db, (top - oz) * db
        da[0], da[1], da[2] = -ox * ddb, -oy * ddb, (top - oz) * ddb
    else:
        h, rate, accel = descent_profile(elapsed, top, rest - land.push_depth, speed, ramp)
        d[0], d[1], d[2] = -ox, -oy, h - oz
        dv[0], dv[1], dv[2] = 0.0, 0.0, rate
        da[0], da[1], da[2] = 0.0, 0.0, accel
    for c in range(REFERENCE_WIDTH):
        out[c] = r[c]
    for i in range(3):
        out[R_POSITION + i] = r[R_POSITION + i] + d[i]
        out[R_VELOCITY + i] = r[R_VELOCITY + i] + dv[i]
        out[R_ACCELERATION + i] = r[R_ACCELERATION + i] + da[i]
    z = m[M_POSITION + 2]
    height = z - (r[R_POSITION + 2] - oz) - rest
    if s.phase == Phase.DESCENT and in_contact(
        height,
        z - out[R_POSITION + 2],
        m[M_VELOCITY + 2] - s.deck_rate,
        land.contact_band,
        land.contact_error,
        land.contact_rate,
    ):
        s.phase = Phase.TOUCHDOWN
        s.land_time = t
        s.touchdown_thrust = s.thrust
