"""The channels of the cascade (Qiao et al. 2022, Fig. 2) and the checks of its own settings:
attitude-target limits (Eqs. 10-12), position-loop decimation and rotor limits."""

from __future__ import annotations

import math

__all__ = [
    "ATTITUDE_CHANNELS",
    "CHANNEL_NAMES",
    "POSITION_CHANNELS",
    "check_cascade",
    "check_thrust_limits",
]

POSITION_CHANNELS = ("x", "y", "z")
"""Position channels: world x, y, z (m); their u is an acceleration, m/s^2."""


ATTITUDE_CHANNELS = ("roll", "pitch", "yaw")
"""Attitude channels: phi, theta, psi (rad); their u is an angular acceleration, rad/s^2."""

CHANNEL_NAMES = POSITION_CHANNELS + ATTITUDE_CHANNELS
"""The six channels in cascade order."""


def check_cascade(
    *, dt: float, max_tilt: float, min_vertical_accel: float, position_decimation: int
) -> None:
    """Raise ``ValueError`` for a cascade setting outside its range: attitude sample time
    ``dt`` (s), tilt limit (rad, Eq. 12), vertical-acceleration floor (m/s^2, Eq. 10) and
    position-loop decimation (samples)."""
    if not dt > 0.0:
        raise ValueError(f"dt must be > 0 s, got {dt}")
    if int(position_decimation) != position_decimation or position_decimation < 1:
        raise ValueError(f"position_decimation must be an integer >= 1, got {position_decimation}")
    if not 0.0 < max_tilt < 0.5 * math.pi:
        raise ValueError(f"max_tilt must lie in (0, pi/2) rad, got {max_tilt}")
    if not min_vertical_accel > 0.0:
        raise ValueError(f"min_vertical_accel must be > 0 m/s^2, got {min_vertical_accel}")


def check_thrust_limits(thrust_min: float, thrust_max: float) -> None:
    """Raise ``ValueError`` unless ``thrust_min < thrust_max`` (N per rotor)."""
    if not thrust_min < thrust_max:
        raise ValueError(f"thrust_min ({thrust_min} N) must be below thrust_max ({thrust_max} N)")
