"""The names of the cascade's six channels, in cascade order.

Plain tuples with no imports, so that the parameter sets, the cascade specification and
the simulator's tables share one channel order without loading any control law.
"""

from __future__ import annotations

__all__ = ["ATTITUDE_CHANNELS", "CHANNELS", "POSITION_CHANNELS"]

POSITION_CHANNELS = ("x", "y", "z")
"""Position channels: world x, y, z (m); their u is an acceleration, m/s^2."""
ATTITUDE_CHANNELS = ("roll", "pitch", "yaw")
"""Attitude channels: phi, theta, psi (rad); their u is an angular acceleration, rad/s^2."""
CHANNELS = POSITION_CHANNELS + ATTITUDE_CHANNELS
"""All six channels of the cascade, in cascade order."""
