"""The six SISO channels of one world, compiled: ADRC (TD + LESO + law + AP-ADRC gains +
RBF network) or PID, chosen per channel by the world's flags.

``c`` is the channel (0 x, 1 y, 2 z, 3 roll, 4 pitch, 5 yaw); its parameters are
``p[P_CHANNELS + c PC_SIZE + PC_*]``, its state ``s[S_CHANNELS + c SC_SIZE + SC_*]`` and
its switches ``f[F_CHANNELS + c FC_SIZE + FC_*]`` (``controllers.kernel.layout``).
Per sample the cascade calls :func:`channel_update`, then :func:`channel_apply` with the
control really applied after the mixer.
"""

from __future__ import annotations

import numpy as np

from controllers.kernel.blocks import deadzone, ladrc_law, leso_step, td_step
from controllers.kernel.jit import kernel_inline, kernel_jit_internal
from controllers.kernel.layout import (
    F_CHANNELS,
    F_HIDDEN,
    FC_ADAPTIVE,
    FC_NETWORK,
    FC_PID,
    FC_SIZE,
    FC_TD,
    FC_ZOH,
    P_CHANNELS,
    PC_B0,
    PC_B0_HALF_T2,
    PC_B0_T,
    PC_DEADZONE1,
    PC_DEADZONE2,
    PC_DT,
    PC_GAMMA_D_KD0,
    PC_GAMMA_P_KP0,
    PC_H0,
    PC_HALF_T2,
    PC_KD0,
    PC_KD_MAX,
    PC_KD_MIN,
    PC_KP0,
    PC_KP_MAX,
    PC_KP_MIN,
    PC_L1,
    PC_L2,
    PC_L3,
    PC_PID_KD,
    PC_PID_KI,
    PC_PID_KP,
    PC_PID_POLE,
    PC_R,
    PC_SCALE1,
    PC_SCALE2,
    PC_SIGMA_D,
    PC_SIGMA_P,
    PC_SIZE,
    PC_U_MAX,
    PC_U_MIN,
    S_CHANNELS,
    SC_DEMAND,
    SC_DERIVATIVE,
    SC_ERROR,
    SC_FIRST,
    SC_INTEGRAL,
    SC_KD,
    SC_KD_DERIVATIVE,
    SC_KP,
    SC_PENDING,
    SC_SIZE,
    SC_U,
    SC_U_APPLIED,
    SC_U_ROBUST,
    SC_V1,
    SC_V2,
    SC_W_NORM,
    SC_Y_PREV,
    SC_YDOT0,
    SC_Z1,
    SC_Z2,
    SC_Z3,
)
from controllers.kernel.rbf import network_reset, network_update, weight_norm
from controllers.pid import SATURATION_TOL

__all__ = ["adapt_gains", "channel_apply", "channel_reset", "channel_update"]


@kernel_inline
def adapt_gains(p: np.ndarray, pc: int, kp: float, kd: float, e1: float, e2: float) -> tuple:
    """One AP-ADRC step of (Kp, Kd) from the errors e1, e2 (Qiao et al. 2022, Eqs. 24-28;
    ``controllers.adaptive.AdaptiveGains.update``). ``pc``: the channel's ``P`` block."""
    eps1 = deadzone(e1, p[pc + PC_DEADZONE1]) / p[pc + PC_SCALE1]
    eps2 = deadzone(e2, p[pc + PC_DEADZONE2]) / p[pc + PC_SCALE2]
    eps1_sq = eps1 * eps1
    eps2_sq = eps2 * eps2
    m_sq = 1.0 + eps1_sq + eps2_sq
    dt = p[pc + PC_DT]
    kp0, kd0 = p[pc + PC_KP0], p[pc + PC_KD0]
    kp = kp + dt * (p[pc + PC_GAMMA_P_KP0] * eps1_sq / m_sq - p[pc + PC_SIGMA_P] * (kp - kp0))
    kd = kd + dt * (p[pc + PC_GAMMA_D_KD0] * eps2_sq / m_sq - p[pc + PC_SIGMA_D] * (kd - kd0))
    kp = min(max(kp, p[pc + PC_KP_MIN]), p[pc + PC_KP_MAX])
    kd = min(max(kd, p[pc + PC_KD_MIN]), p[pc + PC_KD_MAX])
    return kp, kd


@kernel_inline
def _adrc_reset(
    p: np.ndarray, s: np.ndarray, f: np.ndarray, c: int, y0: float, ref0: float, ydot0: float
) -> None:
    """``controllers.channel.AdrcChannel.reset``."""
    pc, sc, fc = P_CHANNELS + c * PC_SIZE, S_CHANNELS + c * SC_SIZE, F_CHANNELS + c * FC_SIZE
    s[sc + SC_YDOT0] = ydot0
    s[sc + SC_Z1] = y0
    s[sc + SC_Z2] = ydot0
    s[sc + SC_Z3] = 0.0
    s[sc + SC_V1] = y0 if f[fc + FC_TD] else ref0
    s[sc + SC_V2] = 0.0
    s[sc + SC_KP] = p[pc + PC_KP0]
    s[sc + SC_KD] = p[pc + PC_KD0]
    s[sc + SC_U] = 0.0
    s[sc + SC_U_APPLIED] = 0.0
    s[sc + SC_U_ROBUST] = 0.0
    s[sc + SC_FIRST] = 1.0
    if f[fc + FC_NETWORK]:
        hidden = f[F_HIDDEN]
        network_reset(p, s, c - 3, hidden)
        s[sc + SC_W_NORM] = weight_norm(s, c - 3, hidden)


@kernel_jit_internal
def _adrc_update(
    p: np.ndarray,
    s: np.ndarray,
    f: np.ndarray,
    c: int,
    reference: float,
    y: float,
    reference_rate: float,
    reference_accel: float,
) -> float:
    """``controllers.channel.AdrcChannel.update``: LESO, TD, errors, gains, network, law."""
    pc, sc, fc = P_CHANNELS + c * PC_SIZE, S_CHANNELS + c * SC_SIZE, F_CHANNELS + c * FC_SIZE
    if s[sc + SC_FIRST] > 0.0:
        z1, z2, z3 = y, s[sc + SC_YDOT0], 0.0
        s[sc + SC_FIRST] = 0.0
    else:
        z1, z2, z3 = leso_step(
            f[fc + FC_ZOH] != 0,
            s[sc + SC_Z1],
            s[sc + SC_Z2],
            s[sc + SC_Z3],
            y,
            s[sc + SC_U_APPLIED],
            p[pc + PC_DT],
            p[pc + PC_HALF_T2],
            p[pc + PC_B0_T],
            p[pc + PC_B0_HALF_T2],
            p[pc + PC_L1],
            p[pc + PC_L2],
            p[pc + PC_L3],
        )
    s[sc + SC_Z1], s[sc + SC_Z2], s[sc + SC_Z3] = z1, z2, z3
    if f[fc + FC_TD]:
        v1, v2 = td_step(
            s[sc + SC_V1], s[sc + SC_V2], reference, p[pc + PC_DT], p[pc + PC_R], p[pc + PC_H0]
        )
        accel = 0.0
    else:
        v1, v2, accel = reference, reference_rate, reference_accel
    s[sc + SC_V1], s[sc + SC_V2] = v1, v2
    e1 = v1 - z1
    e2 = v2 - z2
    kp, kd = s[sc + SC_KP], s[sc + SC_KD]
    if f[fc + FC_ADAPTIVE]:
        kp, kd = adapt_gains(p, pc, kp, kd, e1, e2)
        s[sc + SC_KP], s[sc + SC_KD] = kp, kd
    if f[fc + FC_NETWORK]:
        error = e1 + (kd / kp) * e2 if kp > 0.0 else e1
        hidden = f[F_HIDDEN]
        s[sc + SC_U_ROBUST] = network_update(p, s, pc, c - 3, hidden, e1, e2, y, error)
        s[sc + SC_W_NORM] = weight_norm(s, c - 3, hidden)
    u = ladrc_law(
        v1,
        v2,
        z1,
        z2,
        z3,
        kp,
        kd,
        p[pc + PC_B0],
        s[sc + SC_U_ROBUST],
        accel,
        p[pc + PC_U_MIN],
        p[pc + PC_U_MAX],
    )
    s[sc + SC_U] = u
    s[sc + SC_U_APPLIED] = u
    return u


@kernel_inline
def _pid_reset(p: np.ndarray, s: np.ndarray, c: int, y0: float, ref0: float, ydot0: float) -> None:
    """``controllers.pid.PidChannel.reset``."""
    pc, sc = P_CHANNELS + c * PC_SIZE, S_CHANNELS + c * SC_SIZE
    s[sc + SC_Y_PREV] = y0
    s[sc + SC_INTEGRAL] = 0.0
    s[sc + SC_DERIVATIVE] = -ydot0
    s[sc + SC_KD_DERIVATIVE] = p[pc + PC_PID_KD] * -ydot0
    s[sc + SC_ERROR] = ref0 - y0
    s[sc + SC_DEMAND] = 0.0
    s[sc + SC_U] = 0.0
    s[sc + SC_U_APPLIED] = 0.0
    s[sc + SC_PENDING] = 0.0


@kernel_inline
def _pid_update(
    p: np.ndarray,
    s: np.ndarray,
    c: int,
    reference: float,
    y: float,
    reference_rate: float,
    reference_accel: float,
) -> float:
    """``controllers.pid.PidChannel.update`` with the backward-difference rate: filtered
    derivative on measurement, conditional-integration anti-windup."""
    pc, sc = P_CHANNELS + c * PC_SIZE, S_CHANNELS + c * SC_SIZE
    demand, pending = s[sc + SC_DEMAND], s[sc + SC_PENDING]
    gap = demand - s[sc + SC_U_APPLIED]
    limited = abs(gap) > SATURATION_TOL * max(1.0, abs(demand))
    if not (limited and gap * pending > 0.0):
        s[sc + SC_INTEGRAL] += pending
    dt = p[pc + PC_DT]
    rate = (y - s[sc + SC_Y_PREV]) / dt
    s[sc + SC_Y_PREV] = y
    a = p[pc + PC_PID_POLE]
    derivative = a * s[sc + SC_DERIVATIVE] - (1.0 - a) * rate
    s[sc + SC_DERIVATIVE] = derivative
    kd = p[pc + PC_PID_KD]
    s[sc + SC_KD_DERIVATIVE] = kd * derivative
    error = reference - y
    s[sc + SC_ERROR] = error
    demand = (
        p[pc + PC_PID_KP] * error
        + s[sc + SC_INTEGRAL]
        + kd * (derivative + reference_rate)
        + reference_accel
    )
    s[sc + SC_DEMAND] = demand
    u = min(max(demand, p[pc + PC_U_MIN]), p[pc + PC_U_MAX])
    s[sc + SC_U] = u
    s[sc + SC_U_APPLIED] = u
    s[sc + SC_PENDING] = p[pc + PC_PID_KI] * error * dt
    return u


@kernel_jit_internal
def channel_reset(
    p: np.ndarray, s: np.ndarray, f: np.ndarray, c: int, y0: float, ref0: float, ydot0: float
) -> None:
    """Return channel ``c`` to its initial state at output ``y0`` (rate ``ydot0``) and
    reference ``ref0``."""
    if f[F_CHANNELS + c * FC_SIZE + FC_PID]:
        _pid_reset(p, s, c, y0, ref0, ydot0)
    else:
        _adrc_reset(p, s, f, c, y0, ref0, ydot0)


@kernel_jit_internal
def channel_update(
    p: np.ndarray,
    s: np.ndarray,
    f: np.ndarray,
    c: int,
    reference: float,
    y: float,
    reference_rate: float,
    reference_accel: float,
) -> float:
    """Control u of channel ``c`` for this sample (plant y'' = f + b0 u)."""
    if f[F_CHANNELS + c * FC_SIZE + FC_PID]:
        return _pid_update(p, s, c, reference, y, reference_rate, reference_accel)
    return _adrc_update(p, s, f, c, reference, y, reference_rate, reference_accel)


@kernel_inline
def channel_apply(s: np.ndarray, c: int, u_applied: float) -> None:
    """The control really applied by channel ``c`` after downstream saturation."""
    s[S_CHANNELS + c * SC_SIZE + SC_U_APPLIED] = u_applied
