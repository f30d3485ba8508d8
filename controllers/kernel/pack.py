"""Per-world settings (``controllers.spec.CascadeSpec``) into the kernel's arrays P and F.

Every derived number (observer gains, dt^2 / 2, b0 dt, tan of the tilt limit, the mixer
inverse, the network's initial weights and leakage pull ...) is computed here once, with
the expressions the scalar reference objects use in their constructors, so the compiled
kernel starts from the same doubles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from controllers.kernel import layout
from controllers.settings import (
    LandingConfig,
    RbfConfig,
    TakeoffConfig,
    derivative_pole,
    initial_weights,
    observer_gains,
)
from controllers.spec import CHANNEL_NAMES, CascadeSpec, ChannelSpec
from controllers.vehicle import allocation_matrix

__all__ = ["Packed", "batch_internal_names", "pack"]

_OWN = tuple(layout.OWN_SIGNALS)


@dataclass(frozen=True)
class Packed:
    """The arrays of N worlds, ready for ``controllers.kernel.cascade``."""

    P: np.ndarray
    """(N, n_params) parameters."""
    F: np.ndarray
    """(N, n_flags) switches and internals columns."""
    S: np.ndarray
    """(N, n_state) state, zero (``reset`` initialises it)."""
    layout: layout.Layout
    internal_names: tuple[str, ...]
    """Columns of the internals buffer."""


def batch_internal_names(specs: Sequence[CascadeSpec]) -> tuple[str, ...]:
    """Internals columns of a batch: per channel, the signals of every world in the order
    they first appear (so a batch of one configuration has exactly its
    ``QuadrotorCascade.internal_names``), then the cascade's own signals."""
    names: dict[str, None] = {}
    for c, channel in enumerate(CHANNEL_NAMES):
        for spec in specs:
            for signal in spec.channels[c].internal_names:
                names[f"{channel}.{signal}"] = None
    return (*names, *_OWN)


def _signal_column(spec: CascadeSpec, name: str) -> int:
    """``S`` column of internal ``name`` in a world of ``spec``, or -1 if it has none."""
    if name in layout.OWN_SIGNALS:
        return layout.OWN_SIGNALS[name]
    channel, signal = name.split(".")
    c = CHANNEL_NAMES.index(channel)
    ch = spec.channels[c]
    if signal not in ch.internal_names:
        return -1
    offsets = layout.PID_SIGNALS if ch.is_pid else layout.ADRC_SIGNALS
    return layout.S_CHANNELS + c * layout.SC_SIZE + offsets[signal]


def _hidden(specs: Sequence[CascadeSpec]) -> int:
    sizes = {ch.network.hidden for s in specs for ch in s.channels if ch.network is not None}
    if len(sizes) > 1:
        raise ValueError(
            f"every RBF network of one batch must have the same hidden size, got {sorted(sizes)}"
        )
    return sizes.pop() if sizes else 0


class _Weights:
    """Initial network weights, each configuration (seed or warm-start file) read once."""

    def __init__(self) -> None:
        self._done: dict[RbfConfig, np.ndarray] = {}

    def __call__(self, config: RbfConfig) -> np.ndarray:
        if config not in self._done:
            w_in, w_out = initial_weights(config)
            self._done[config] = np.concatenate([w_in.ravel(), w_out])
        return self._done[config]


def _pack_adrc(
    p: np.ndarray, f: np.ndarray, c: int, ch: ChannelSpec, dt: float, lay: layout.Layout, weights
) -> None:
    g = ch.gains
    pc = lay.channel_param(c, 0)
    fc = lay.channel_flag(c, 0)
    l1, l2, l3 = observer_gains(dt, g.omega_o, g.observer)
    half_t2 = 0.5 * dt * dt
    values = {
        layout.PC_KP0: g.kp,
        layout.PC_KD0: g.kd,
        layout.PC_B0: g.b0,
        layout.PC_L1: l1,
        layout.PC_L2: l2,
        layout.PC_L3: l3,
        layout.PC_HALF_T2: half_t2,
        layout.PC_B0_T: g.b0 * dt,
        layout.PC_B0_HALF_T2: g.b0 * half_t2,
        layout.PC_R: g.r,
        layout.PC_H0: g.h0,
    }
    f[fc + layout.FC_TD] = g.td
    f[fc + layout.FC_ZOH] = g.observer == "zoh"
    a = ch.adaptation
    if a is not None:
        wn = math.sqrt(g.kp)
        values |= {
            layout.PC_GAMMA_P_KP0: a.gamma_p * g.kp,
            layout.PC_GAMMA_D_KD0: a.gamma_d * g.kd,
            layout.PC_SIGMA_P: a.sigma_p,
            layout.PC_SIGMA_D: a.sigma_d,
            layout.PC_KP_MIN: a.kp_min,
            layout.PC_KP_MAX: a.kp_max,
            layout.PC_KD_MIN: a.kd_min,
            layout.PC_KD_MAX: a.kd_max,
            layout.PC_DEADZONE1: a.e_deadzone,
            layout.PC_DEADZONE2: wn * a.e_deadzone,
            layout.PC_SCALE1: a.e_scale,
            layout.PC_SCALE2: wn * a.e_scale,
        }
        f[fc + layout.FC_ADAPTIVE] = 1
    net = ch.network
    if net is not None:
        decay = 1.0 - net.learning_rate * dt * net.leakage
        values |= {
            layout.PC_NET_SCALE: net.output_scale,
            layout.PC_NET_RATE: net.learning_rate * dt * math.copysign(1.0, g.b0),
            layout.PC_NET_LEARNING_RATE: net.learning_rate,
            layout.PC_NET_BOUND: net.weight_bound,
            layout.PC_NET_DECAY: decay,
            layout.PC_NET_LEAKAGE: net.leakage,
        }
        for i, scale in enumerate(net.input_scale):
            values[layout.PC_NET_INV_SCALE + i] = 1.0 / float(scale)
        w0 = weights(net)
        pn = lay.network_param(c - 3)
        p[pn : pn + w0.size] = w0
        p[pn + w0.size : pn + 2 * w0.size] = (1.0 - decay) * w0
        f[fc + layout.FC_NETWORK] = 1
    for field, value in values.items():
        p[pc + field] = value


def _pack_pid(p: np.ndarray, f: np.ndarray, c: int, ch: ChannelSpec, dt: float, lay: layout.Layout):
    g = ch.gains
    pc = lay.channel_param(c, 0)
    p[pc + layout.PC_PID_KP] = g.kp
    p[pc + layout.PC_PID_KI] = g.ki
    p[pc + layout.PC_PID_KD] = g.kd
    p[pc + layout.PC_PID_POLE] = derivative_pole(dt, g.derivative_tau)
    f[lay.channel_flag(c, layout.FC_PID)] = 1


def _pack_pivot(p: np.ndarray, f: np.ndarray, tk: TakeoffConfig, weight: float, dt: float):
    """The slope pivot's settings (``controllers.takeoff.TakeoffConfig``, mode ``pivot``)."""
    p[layout.P_DT] = dt
    p[layout.P_WEIGHT] = weight
    p[layout.P_PIVOT_RATE] = tk.pivot_rate
    p[layout.P_PIVOT_MIN_TIME] = tk.pivot_min_time
    p[layout.P_PIVOT_LEAD] = tk.pivot_lead
    p[layout.P_PIVOT_COLLECTIVE] = tk.pivot_collective
    p[layout.P_PIVOT_FRICTION] = tk.pivot_friction
    p[layout.P_PIVOT_HOLD] = tk.pivot_hold
    p[layout.P_PIVOT_MARGIN] = tk.pivot_margin
    p[layout.P_LEVEL_TOLERANCE] = tk.level_tolerance
    p[layout.P_PIVOT_SETTLE] = tk.pivot_settle
    p[layout.P_PIVOT_TIMEOUT] = tk.pivot_timeout
    p[layout.P_SLIP_LIMIT] = tk.slip_limit
    p[layout.P_SLIP_YIELD] = tk.slip_yield
    p[layout.P_PAIR_TILT] = tk.pair_tilt
    p[layout.P_LIFTOFF_LEAN] = tk.liftoff_lean
    p[layout.P_BREAKOUT_TIME] = tk.breakout_time
    p[layout.P_SLIP_GAIN] = dt / (tk.slip_filter + dt)
    p[layout.P_MAX_SLOPE] = tk.max_slope
    p[layout.P_HEAVE_RISE_LIMIT] = tk.heave_rise_limit
    p[layout.P_HEAVE_WAIT] = tk.heave_wait
    p[layout.P_ABORT_TIME] = tk.abort_time
    p[layout.P_FOOT : layout.P_FOOT + 3] = tk.foot
    f[layout.F_PIVOT] = tk.mode == "pivot"
    f[layout.F_AIRMODE] = tk.pivot_mixer == "airmode"


def _pack_landing(
    p: np.ndarray,
    f: np.ndarray,
    landing: LandingConfig | None,
    offset: tuple[float, float, float],
    dt: float,
) -> None:
    """The landing's settings (``controllers.landing.LandingConfig``), if any."""
    f[layout.F_LANDING] = landing is not None
    if landing is None:
        return
    p[layout.P_LAND_START] = landing.start
    p[layout.P_LAND_OFFSET : layout.P_LAND_OFFSET + 3] = offset
    p[layout.P_APPROACH_HEIGHT] = landing.approach_height
    p[layout.P_APPROACH_TIME] = landing.approach_time
    p[layout.P_LAND_HOLD] = landing.hold_time
    p[layout.P_DESCENT_SPEED] = landing.descent_speed
    p[layout.P_DESCENT_RAMP] = landing.descent_ramp
    p[layout.P_QUIET_RATE] = landing.quiet_rate
    p[layout.P_LAND_WAIT] = landing.wait_max
    p[layout.P_PUSH_DEPTH] = landing.push_depth
    p[layout.P_CONTACT_BAND] = landing.contact_band
    p[layout.P_CONTACT_ERROR] = landing.contact_error
    p[layout.P_CONTACT_RATE] = landing.contact_rate
    p[layout.P_SETTLE_START] = landing.settle_start
    p[layout.P_SETTLE_TIME] = landing.settle_time
    p[layout.P_DECK_GAIN] = dt / (landing.deck_filter + dt)
    p[layout.P_REST_HEIGHT] = landing.rest_height


def _pack_world(
    p: np.ndarray,
    f: np.ndarray,
    spec: CascadeSpec,
    dt: float,
    lay: layout.Layout,
    names: tuple[str, ...],
    weights: _Weights,
) -> None:
    params = spec.params
    matrix = allocation_matrix(params)
    p[layout.P_MASS] = params.mass
    p[layout.P_GRAVITY] = params.gravity
    p[layout.P_INERTIA : layout.P_INERTIA + 3] = params.inertia
    p[layout.P_ALLOCATION : layout.P_ALLOCATION + 16] = matrix.ravel()
    p[layout.P_MIXER : layout.P_MIXER + 16] = np.linalg.inv(matrix).ravel()
    p[layout.P_THRUST_MIN] = spec.thrust_min
    p[layout.P_THRUST_MAX] = spec.thrust_max
    p[layout.P_IDLE_THRUST] = max(spec.thrust_min, 0.0)
    p[layout.P_TAN_TILT] = math.tan(spec.max_tilt)
    p[layout.P_COS_TILT] = math.cos(spec.max_tilt)
    p[layout.P_MIN_VERTICAL] = spec.min_vertical_accel
    p[layout.P_DT_POSITION] = dt * spec.position_decimation
    p[layout.P_CLEARANCE] = spec.takeoff.clearance
    p[layout.P_SPOOL_THRESHOLD] = spec.takeoff.spool_threshold
    p[layout.P_HOLD_BANDWIDTH] = spec.takeoff.hold_bandwidth
    p[layout.P_HOLD_TIME] = spec.takeoff.hold_time
    p[layout.P_RETURN_BANDWIDTH] = spec.takeoff.return_bandwidth
    _pack_pivot(p, f, spec.takeoff, params.weight, dt)
    _pack_landing(p, f, spec.landing, spec.landing_offset, dt)
    f[layout.F_DECIMATION] = spec.position_decimation
    f[layout.F_ON_GROUND] = spec.on_ground
    f[layout.F_HIDDEN] = lay.hidden
    for c, (name, ch) in enumerate(zip(CHANNEL_NAMES, spec.channels, strict=True)):
        channel_dt = spec.channel_dt(name, dt)
        pc = lay.channel_param(c, 0)
        p[pc + layout.PC_DT] = channel_dt
        p[pc + layout.PC_U_MIN] = ch.gains.u_min
        p[pc + layout.PC_U_MAX] = ch.gains.u_max
        if ch.is_pid:
            _pack_pid(p, f, c, ch, channel_dt, lay)
        else:
            _pack_adrc(p, f, c, ch, channel_dt, lay, weights)
    f[layout.F_INTERNALS :] = [_signal_column(spec, n) for n in names]


def pack(specs: Sequence[CascadeSpec], dt: float) -> Packed:
    """The kernel arrays of the worlds ``specs`` at attitude sample time ``dt`` (s).

    Raises
    ------
    ValueError
        For a world that cannot run (prefixed ``world i:`` in a batch), or networks of
        different sizes in one batch.
    """
    if not specs:
        raise ValueError("need at least one world")
    dt = float(dt)
    for i, spec in enumerate(specs):
        try:
            spec.check(dt)
        except ValueError as exc:
            if len(specs) == 1:
                raise
            raise ValueError(f"world {i}: {exc}") from None
    names = batch_internal_names(specs)
    lay = layout.Layout(hidden=_hidden(specs), n_internals=len(names))
    n = len(specs)
    P = np.zeros((n, lay.n_params))
    F = np.zeros((n, lay.n_flags), dtype=np.int64)
    weights = _Weights()
    for w, spec in enumerate(specs):
        _pack_world(P[w], F[w], spec, dt, lay, names, weights)
    return Packed(P, F, np.zeros((n, lay.n_state)), lay, names)
