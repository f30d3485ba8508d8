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

from dataclasses import dataclass
from enum import IntEnum

__all__ = ["TakeoffConfig", "TakeoffPhase"]


class TakeoffPhase(IntEnum):
    """Phase of the take-off state machine (recorded as the internal ``phase``)."""

    IDLE = 0
    SPOOLED = 1
    FLYING = 2


@dataclass(frozen=True)
class TakeoffConfig:
    """Parameters of the ground phase."""

    clearance: float = 0.05
    """m climbed above the spool-up height over which the attitude blends from the deck's
    to the position loop's targets; then the full cascade takes over."""
    spool_threshold: float = 0.01
    """m by which the altitude reference must exceed the altitude to spool up."""
    hold_bandwidth: float = 1.3
    """rad/s: the x/y reference offset taken over from the ground phase first decays as
    ``(s + hold_bandwidth)^2`` (``controllers.cascade.takeover_offset``)."""
    hold_time: float = 1.6
    """s after take-over at which the offset is re-based to decay at ``return_bandwidth``."""
    return_bandwidth: float = 2.5
    """rad/s: the decay ``(s + return_bandwidth)^2`` from ``hold_time`` on."""

    def __post_init__(self) -> None:
        if not self.clearance > 0.0:
            raise ValueError(f"takeoff clearance must be > 0 m, got {self.clearance}")
        if not self.spool_threshold >= 0.0:
            raise ValueError(f"takeoff spool_threshold must be >= 0 m, got {self.spool_threshold}")
        for name in ("hold_bandwidth", "return_bandwidth"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"takeoff {name} must be > 0 rad/s, got {getattr(self, name)}")
        if not self.hold_time >= 0.0:
            raise ValueError(f"takeoff hold_time must be >= 0 s, got {self.hold_time}")
