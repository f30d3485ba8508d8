"""The six SISO channels of one world, compiled: ADRC (TD + LESO + law + AP-ADRC gains +
RBF network) or PID, chosen per channel by the world's switches.

``c`` is the channel (0 x, 1 y, 2 z, 3 roll, 4 pitch, 5 yaw); its parameters are
``p.ch[c]`` and its state ``s.ch[c]`` (``controllers.kernel.layout``); ``nets`` the
world's network arrays (``controllers.kernel.rbf``). Per sample the cascade calls
:func:`channel_update`, then :func:`channel_apply` with the control really applied after
the mixer.
"""

from __future__ import annotations

from controllers.kernel.blocks import deadzone, ladrc_law, leso_step, td_step
from controllers.kernel.jit import kernel_inline, kernel_jit_internal
from controllers.kernel.rbf import network_reset, network_update, weight_norm
from controllers.pid import SATURATION_TOL

__all__ = ["adapt_gains", "channel_apply", "channel_reset", "channel_update"]


@kernel_inline
def adapt_gains(pc, kp: float, kd: float, e1: float, e2: float) -> tuple:
    """One AP-ADRC step of (Kp, Kd) from the errors e1, e2 (Qiao et al. 2022, Eqs. 24-28;
    ``controllers.adaptive.AdaptiveGains.update``). ``pc``: the channel's parameters."""
    a = pc.adaptation
    eps1 = deadzone(e1, a.e_deadzone) / a.e_scale
    eps2 = deadzone(e2, pc.deadzone2) / pc.scale2
    eps1_sq = eps1 * eps1
    eps2_sq = eps2 * eps2
    m_sq = 1.0 + eps1_sq + eps2_sq
    dt = pc.dt
    kp0, kd0 = pc.adrc.kp, pc.adrc.kd
    kp = kp + dt * (pc.gamma_p_kp0 * eps1_sq / m_sq - a.sigma_p * (kp - kp0))
    kd = kd + dt * (pc.gamma_d_kd0 * eps2_sq / m_sq - a.sigma_d * (kd - kd0))
    kp = min(max(kp, a.kp_min), a.kp_max)
    kd = min(max(kd, a.kd_min), a.kd_max)
    return kp, kd


@kernel_inline
def _adrc_reset(p, s, nets, c: int, y0: float, ref0: float, ydot0: float) -> None:
    """``controllers.channel.AdrcChannel.reset``."""
    pc, sc = p.ch[c], s.ch[c]
    sc.ydot0 = ydot0
    sc.z1 = y0
    sc.z2 = ydot0
    sc.z3 = 0.0
    sc.v1 = y0 if pc.td else ref0
    sc.v2 = 0.0
    sc.kp = pc.adrc.kp
    sc.kd = pc.adrc.kd
    sc.u = 0.0
    sc.u_applied = 0.0
    sc.u_robust = 0.0
    sc.first = 1.0
    if pc.has_network:
        network_reset(sc, nets, c - 3)
        sc.w_norm = weight_norm(nets, c - 3)


@kernel_jit_internal
def _adrc_update(
    p,
    s,
    nets: tuple,
    c: int,
    reference: float,
    y: float,
    reference_rate: float,
    reference_accel: float,
) -> float:
    """``controllers.channel.AdrcChannel.update``: LESO, TD, errors, gains, network, law."""
    pc, sc = p.ch[c], s.ch[c]
    if sc.first > 0.0:
        z1, z2, z3 = y, sc.ydot0, 0.0
        sc.first = 0.0
    else:
        z1, z2, z3 = leso_step(
            pc.zoh != 0,
            sc.z1,
            sc.z2,
            sc.z3,
            y,
            sc.u_applied,
            pc.dt,
            pc.half_t2,
            pc.b0_t,
            pc.b0_half_t2,
            pc.l1,
            pc.l2,
            pc.l3,
        )
    sc.z1, sc.z2, sc.z3 = z1, z2, z3
    if pc.td:
        v1, v2 = td_step(sc.v1, sc.v2, reference, pc.dt, pc.adrc.r, pc.adrc.h0)
        accel = 0.0
    else:
        v1, v2, accel = reference, reference_rate, reference_accel
    sc.v1, sc.v2 = v1, v2
    e1 = v1 - z1
    e2 = v2 - z2
    kp, kd = sc.kp, sc.kd
    if pc.adaptive:
        kp, kd = adapt_gains(pc, kp, kd, e1, e2)
        sc.kp, sc.kd = kp, kd
    if pc.has_network:
        error = e1 + (kd / kp) * e2 if kp > 0.0 else e1
        sc.u_robust = network_update(pc, sc, nets, c - 3, e1, e2, y, error)
        sc.w_norm = weight_norm(nets, c - 3)
    u = ladrc_law(
        v1,
        v2,
        z1,
        z2,
        z3,
        kp,
        kd,
        pc.adrc.b0,
        sc.u_robust,
        accel,
        pc.adrc.u_min,
        pc.adrc.u_max,
    )
    sc.u = u
    sc.u_applied = u
    return u


@kernel_inline
def _pid_reset(pc, sc, y0: float, ref0: float, ydot0: float) -> None:
    """``controllers.pid.PidChannel.reset``."""
    sc.y_prev = y0
    sc.integral = 0.0
    sc.derivative = -ydot0
    sc.kd_derivative = pc.pid.kd * -ydot0
    sc.error = ref0 - y0
    sc.demand = 0.0
    sc.u = 0.0
    sc.u_applied = 0.0
    sc.pending = 0.0


@kernel_inline
def _pid_update(
    pc, sc, reference: float, y: float, reference_rate: float, reference_accel: float
) -> float:
    """``controllers.pid.PidChannel.update`` with the backward-difference rate: filtered
    derivative on measurement, conditional-integration anti-windup."""
    g = pc.pid
    demand, pending = sc.demand, sc.pending
    gap = demand - sc.u_applied
    limited = abs(gap) > SATURATION_TOL * max(1.0, abs(demand))
    if not (limited and gap * pending > 0.0):
        sc.integral += pending
    dt = pc.dt
    rate = (y - sc.y_prev) / dt
    sc.y_prev = y
    a = pc.pid_pole
    derivative = a * sc.derivative - (1.0 - a) * rate
    sc.derivative = derivative
    kd = g.kd
    sc.kd_derivative = kd * derivative
    error = reference - y
    sc.error = error
    demand = g.kp * error + sc.integral + kd * (derivative + reference_rate) + reference_accel
    sc.demand = demand
    u = min(max(demand, g.u_min), g.u_max)
    sc.u = u
    sc.u_applied = u
    sc.pending = g.ki * error * dt
    return u


@kernel_jit_internal
def channel_reset(p, s, nets: tuple, c: int, y0: float, ref0: float, ydot0: float) -> None:
    """Return channel ``c`` to its initial state at output ``y0`` (rate ``ydot0``) and
    reference ``ref0``."""
    if p.ch[c].is_pid:
        _pid_reset(p.ch[c], s.ch[c], y0, ref0, ydot0)
    else:
        _adrc_reset(p, s, nets, c, y0, ref0, ydot0)


@kernel_jit_internal
def channel_update(
    p,
    s,
    nets: tuple,
    c: int,
    reference: float,
    y: float,
    reference_rate: float,
    reference_accel: float,
) -> float:
    """Control u of channel ``c`` for this sample (plant y'' = f + b0 u)."""
    if p.ch[c].is_pid:
        return _pid_update(p.ch[c], s.ch[c], reference, y, reference_rate, reference_accel)
    return _adrc_update(p, s, nets, c, reference, y, reference_rate, reference_accel)


@kernel_inline
def channel_apply(s, c: int, u_applied: float) -> None:
    """The control really applied by channel ``c`` after downstream saturation."""
    s.ch[c].u_applied = u_applied
