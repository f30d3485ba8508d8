"""Landing on a moving deck: the phases after ``FLYING`` (docs/landing.md).

The paper (Qiao et al. 2022) flies the vehicle and takes it off a moving deck; it has no
landing. Ours, as a ship-deck autopilot's, after ``FLYING`` and ``t >= start``:

What the controller knows of the deck
    Only what the reference carries. With ``reference.relative_to: deck_tracked`` the
    reference origin is the deck's top-surface centre as a ship's motion reference unit
    reports it (heave, its rate and acceleration, with configurable white noise; the
    platform jitter filtered out), so ``reference = deck + offset``. ``offset`` (m, the
    reference pieces' value from ``start`` on, constant) is the mission plan: the
    scenario loader fills it in (``quadsim.sim.controller_factory``). The controller then
    knows ``deck = reference - offset`` and the deck's vertical rate and acceleration
    (``reference.velocity[2]``, ``reference.acceleration[2]``, first-order filtered over
    ``deck_filter``). It does not know the deck's attitude.
``APPROACH`` (6)
    The reference moves from the flight reference to the approach point
    ``approach_height`` above the resting height over the deck centre, a minimum-jerk
    blend over ``approach_time`` in deck coordinates (so it heaves with the deck: station
    keeping relative to the deck), then holds there at least ``hold_time``.
``DESCENT`` (7)
    Started by the touchdown rule (:func:`descent_ready`): the deck's vertical velocity
    predicted, linearly from its filtered rate and acceleration, for the moment of
    touchdown (:func:`touchdown_lead` ahead) is within ``quiet_rate``: touchdown falls
    near a heave crest or trough. After ``wait_max`` without it the descent starts anyway.
    The height above the deck falls at ``descent_speed`` (a minimum-jerk ramp of the
    speed over ``descent_ramp``, :func:`descent_profile`) through the resting height to
    ``push_depth`` below it, so the vehicle presses onto the deck.
``TOUCHDOWN`` (8)
    Contact detected from what the controller measures (:func:`in_contact`): the measured
    height above the deck (measured altitude minus the tracked deck) is within
    ``contact_band`` of the resting height, the altitude is more than ``contact_error``
    above its descending reference, and the vertical velocity relative to the deck has
    risen above ``-contact_rate`` (the deck stopped the descent). Then every channel is
    re-initialised on the measurement each sample (no observer learns the contact force),
    no torque is asked (the feet follow the deck's attitude), and the collective drops to
    ``settle_start`` of the last flight demand and falls linearly from there to zero over
    ``settle_time``.
``LANDED`` (9)
    Rotors at idle, channels held at the measurement; latched (the reference's hover
    height does not spool it up again).
"""

from __future__ import annotations

from enum import IntEnum

from controllers.settings import LandingConfig
from controllers.takeoff import min_jerk

__all__ = [
    "LandingPhase",
    "approach_blend",
    "descent_profile",
    "descent_ready",
    "in_contact",
    "touchdown_lead",
]


class LandingPhase(IntEnum):
    """Landing phases, recorded as the internal ``phase`` after the take-off's (0-5)."""

    APPROACH = 6
    DESCENT = 7
    TOUCHDOWN = 8
    LANDED = 9


# ---------------------------------------------------------------- pure functions
# Floats in, floats out, so the numba kernel (controllers.kernel.landing) copies them.


def approach_blend(elapsed: float, duration: float) -> tuple[float, float, float]:
    """Blend fraction and its first two time derivatives (1/s, 1/s^2) ``elapsed`` s into
    the minimum-jerk approach of ``duration`` s (1, 0, 0 after it)."""
    s, ds, dds = min_jerk(elapsed / duration)
    return s, ds / duration, dds / (duration * duration)


def descent_profile(
    elapsed: float, top: float, bottom: float, speed: float, ramp: float
) -> tuple[float, float, float]:
    """Height above the deck (m), its rate and acceleration ``elapsed`` s into the descent.

    The speed rises as the minimum-jerk ``s(u)``, ``u = elapsed / ramp``, to ``speed``:
    ``h = top - speed ramp S(u)`` with ``S(u) = u^4 (5/2 - 3 u + u^2)`` (the integral of
    ``s``, ``S(1) = 1/2``), then ``h = top - speed (elapsed - ramp / 2)``; held at
    ``bottom`` once reached.
    """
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


def touchdown_lead(approach_height: float, speed: float, ramp: float) -> float:
    """s from the start of the descent to the resting height (:func:`descent_profile`
    from ``approach_height`` above it): ``approach_height / speed + ramp / 2``."""
    return approach_height / speed + 0.5 * ramp


def descent_ready(deck_rate: float, deck_accel: float, lead: float, quiet_rate: float) -> bool:
    """The touchdown rule: the deck's vertical velocity predicted ``lead`` s ahead,
    ``deck_rate + deck_accel lead`` (m/s), is within ``quiet_rate``."""
    return abs(deck_rate + deck_accel * lead) <= quiet_rate


def in_contact(
    height: float,
    altitude_error: float,
    relative_rate: float,
    landing: LandingConfig,
) -> bool:
    """Touchdown: the measured ``height`` above the resting height over the tracked deck
    (m) is at most ``contact_band``, the measured altitude is more than ``contact_error``
    above its reference (``altitude_error`` = measured - reference, m) and the vertical
    velocity relative to the deck (m/s) is above ``-contact_rate``."""
    return (
        height <= landing.contact_band
        and altitude_error > landing.contact_error
        and relative_rate > -landing.contact_rate
    )
