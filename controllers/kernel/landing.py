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
    APPROACH,
    DESCENT,
    M_POSITION,
    M_VELOCITY,
    P_APPROACH_HEIGHT,
    P_APPROACH_TIME,
    P_CONTACT_BAND,
    P_CONTACT_ERROR,
    P_CONTACT_RATE,
    P_DECK_GAIN,
    P_DESCENT_RAMP,
    P_DESCENT_SPEED,
    P_LAND_HOLD,
    P_LAND_OFFSET,
    P_LAND_WAIT,
    P_PUSH_DEPTH,
    P_QUIET_RATE,
    P_REST_HEIGHT,
    R_ACCELERATION,
    R_POSITION,
    R_VELOCITY,
    REFERENCE_WIDTH,
    S_DECK_ACCEL,
    S_DECK_RATE,
    S_LAND_TIME,
    S_PHASE,
    S_THRUST,
    S_TOUCHDOWN_THRUST,
    TOUCHDOWN,
)
from controllers.kernel.takeoff import min_jerk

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
def landing_reference(
    t: float, p: np.ndarray, s: np.ndarray, m: np.ndarray, r: np.ndarray, out: np.ndarray
) -> None:
    """One ``APPROACH`` / ``DESCENT`` sample: the deck filter, the touchdown rule, the
    landing reference (``REFERENCE_WIDTH``,) into ``out`` and the contact check, which sets
    ``TOUCHDOWN`` (``QuadrotorCascade._landing_phase``)."""
    gain = p[P_DECK_GAIN]
    s[S_DECK_RATE] += gain * (r[R_VELOCITY + 2] - s[S_DECK_RATE])
    s[S_DECK_ACCEL] += gain * (r[R_ACCELERATION + 2] - s[S_DECK_ACCEL])
    ox, oy, oz = p[P_LAND_OFFSET], p[P_LAND_OFFSET + 1], p[P_LAND_OFFSET + 2]
    rest, speed, ramp = p[P_REST_HEIGHT], p[P_DESCENT_SPEED], p[P_DESCENT_RAMP]
    top = rest + p[P_APPROACH_HEIGHT]
    elapsed = t - s[S_LAND_TIME]
    if s[S_PHASE] == APPROACH:
        waited = elapsed - p[P_APPROACH_TIME] - p[P_LAND_HOLD]
        lead = touchdown_lead(p[P_APPROACH_HEIGHT], speed, ramp)
        quiet = descent_ready(s[S_DECK_RATE], s[S_DECK_ACCEL], lead, p[P_QUIET_RATE])
        if waited >= 0.0 and (quiet or waited >= p[P_LAND_WAIT]):
            s[S_PHASE] = DESCENT
            s[S_LAND_TIME] = t
            elapsed = 0.0
    d, dv, da = np.empty(3), np.empty(3), np.empty(3)
    if s[S_PHASE] == APPROACH:
        b, db, ddb = approach_blend(elapsed, p[P_APPROACH_TIME])
        d[0], d[1], d[2] = -ox * b, -oy * b, (top - oz) * b
        dv[0], dv[1], dv[2] = -ox * db, -oy * db, (top - oz) * db
        da[0], da[1], da[2] = -ox * ddb, -oy * ddb, (top - oz) * ddb
    else:
        h, rate, accel = descent_profile(elapsed, top, rest - p[P_PUSH_DEPTH], speed, ramp)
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
    if s[S_PHASE] == DESCENT and in_contact(
        height,
        z - out[R_POSITION + 2],
        m[M_VELOCITY + 2] - s[S_DECK_RATE],
        p[P_CONTACT_BAND],
        p[P_CONTACT_ERROR],
        p[P_CONTACT_RATE],
    ):
        s[S_PHASE] = TOUCHDOWN
        s[S_LAND_TIME] = t
        s[S_TOUCHDOWN_THRUST] = s[S_THRUST]
