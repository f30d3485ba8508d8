"""One channel of one compiled world, driven sample by sample: imported by the channel
tests so that a test reads like the law it checks.

:class:`OneChannel` packs a :class:`controllers.spec.ChannelSpec` into one world's records
(``controllers.kernel.pack``; the other five channels are inert PID fillers) and calls the
kernel's own channel functions (``controllers.kernel.channels``) on them.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.kernel.channels import channel_apply, channel_reset, channel_update
from controllers.kernel.pack import pack
from controllers.kernel.rbf import network_weights, networks
from controllers.settings import AdaptiveGainConfig, AdrcGains, PidGains, RbfConfig
from controllers.spec import CascadeSpec, ChannelSpec
from controllers.vehicle import VehicleParams

ROLL = 3
"""Index of the roll channel, the first that may carry a network."""

_FILLER = ChannelSpec(PidGains(1.0, 0.0, 0.0, 0.0))


class OneChannel:
    """Channel ``c`` (default roll) of a one-world kernel, sample time ``dt`` s."""

    def __init__(
        self,
        gains: AdrcGains | PidGains,
        dt: float,
        *,
        adaptation: AdaptiveGainConfig | None = None,
        network: RbfConfig | None = None,
        c: int = ROLL,
    ) -> None:
        channels = [_FILLER] * 6
        channels[c] = ChannelSpec(gains, adaptation, network)
        spec = CascadeSpec(VehicleParams(), tuple(channels), -math.inf, math.inf, max_tilt=0.5)
        packed = pack([spec], dt)
        self.p, self.s = packed.params[0], packed.state[0]
        self.nets = networks(packed.P[0], packed.S[0], self.p.hidden)
        self.c, self.dt = c, dt

    def reset(self, y0: float, reference: float | None = None, ydot0: float = 0.0) -> None:
        """Initial state at output ``y0`` (rate ``ydot0``), reference ``reference``."""
        ref0 = y0 if reference is None else reference
        channel_reset(self.p, self.s, self.nets, self.c, y0, ref0, ydot0)

    def update(self, reference: float, y: float, rate: float = 0.0, accel: float = 0.0) -> float:
        """Control u for the reference (with its rate and acceleration) and measurement."""
        return channel_update(self.p, self.s, self.nets, self.c, reference, y, rate, accel)

    def apply(self, u: float) -> None:
        """Report the control really applied after downstream saturation."""
        channel_apply(self.s, self.c, u)

    def __getitem__(self, name: str) -> float:
        """The channel's state field ``name`` (``controllers.kernel.layout.CHANNEL_STATE``)."""
        return float(self.s.ch[self.c][name])

    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """The network's (W_in (H, 3), w_out (H,)), views of the kernel's state."""
        w = network_weights(self.nets, self.c - ROLL)
        hidden = w.shape[0] // 4
        return w[: 3 * hidden].reshape(hidden, 3), w[3 * hidden :]
