"""One channel of one compiled world, driven sample by sample: imported by the channel
tests so that a test reads like the law it checks.

:class:`OneChannel` packs a :class:`controllers.spec.ChannelSpec` into one world's records
(``controllers.kernel.pack``; the other five channels are inert PID fillers) and calls the
kernel's own channel functions (``controllers.kernel.channels``) on them, compiled: each
call goes through a small numba function that views the world's rows as the kernel does,
so the long closed-loop tests run at compiled speed (``NUMBA_DISABLE_JIT=1`` runs the same
source as Python).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from controllers.kernel.channels import channel_apply, channel_reset, channel_update
from controllers.kernel.layout import N_PARAMS, N_STATE, PARAMS, STATE
from controllers.kernel.pack import pack
from controllers.kernel.rbf import network_update, network_weights, networks
from controllers.settings import AdaptiveGainConfig, AdrcGains, PidGains, RbfConfig
from controllers.spec import CascadeSpec, ChannelSpec
from controllers.vehicle import VehicleParams

ROLL = 3
"""Index of the roll channel, the first that may carry a network."""

_FILLER = ChannelSpec(PidGains(1.0, 0.0, 0.0, 0.0))


@numba.njit
def _reset(p_row, s_row, c, y0, ref0, ydot0):
    p = p_row[:N_PARAMS].view(PARAMS)[0]
    s = s_row[:N_STATE].view(STATE)[0]
    channel_reset(p, s, networks(p_row, s_row, p.hidden), c, y0, ref0, ydot0)


@numba.njit
def _update(p_row, s_row, c, reference, y, rate, accel):
    p = p_row[:N_PARAMS].view(PARAMS)[0]
    s = s_row[:N_STATE].view(STATE)[0]
    nets = networks(p_row, s_row, p.hidden)
    return channel_update(p, s, nets, c, reference, y, rate, accel)


@numba.njit
def _train(p_row, s_row, c, e1, e2, y1, error):
    p = p_row[:N_PARAMS].view(PARAMS)[0]
    s = s_row[:N_STATE].view(STATE)[0]
    nets = networks(p_row, s_row, p.hidden)
    return network_update(p.ch[c], s.ch[c], nets, c - ROLL, e1, e2, y1, error)


@numba.njit
def _apply(s_row, c, u):
    channel_apply(s_row[:N_STATE].view(STATE)[0], c, u)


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
        self._rows = packed.P[0], packed.S[0]
        self.c, self.dt = c, dt

    def reset(self, y0: float, reference: float | None = None, ydot0: float = 0.0) -> None:
        """Initial state at output ``y0`` (rate ``ydot0``), reference ``reference``."""
        ref0 = y0 if reference is None else reference
        _reset(*self._rows, self.c, float(y0), float(ref0), float(ydot0))

    def update(self, reference: float, y: float, rate: float = 0.0, accel: float = 0.0) -> float:
        """Control u for the reference (with its rate and acceleration) and measurement."""
        return _update(*self._rows, self.c, float(reference), float(y), float(rate), float(accel))

    def apply(self, u: float) -> None:
        """Report the control really applied after downstream saturation."""
        _apply(self._rows[1], self.c, float(u))

    def train(self, e1: float, e2: float, y1: float, error: float) -> float:
        """The network alone: train on ``error`` with the previous activations, then
        u_robust for the inputs (``controllers.kernel.rbf.network_update``)."""
        return _train(*self._rows, self.c, float(e1), float(e2), float(y1), float(error))

    def __getitem__(self, name: str) -> float:
        """The channel's state field ``name`` (``controllers.kernel.layout.CHANNEL_STATE``)."""
        return float(self.s.ch[self.c][name])

    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """The network's (W_in (H, 3), w_out (H,)), views of the kernel's state."""
        w = network_weights(self.nets, self.c - ROLL)
        hidden = w.shape[0] // 4
        return w[: 3 * hidden].reshape(hidden, 3), w[3 * hidden :]
