"""ADRC channels of N worlds at once: numpy arrays of shape (N, C) for every state.

The vectorised form of :class:`controllers.channel.AdrcChannel` (TD, LESO, PD law, AP-ADRC
adaptation, RBF network) for C channels of N worlds: one call advances every channel of
every world, with per-channel parameters as (C,) arrays broadcast over the world axis. The
arithmetic of each element is the scalar modules' own, operation for operation, so world
``i`` channel ``c`` follows its scalar :class:`~controllers.channel.AdrcChannel` to
round-off (the transcendental functions and the network's dot products of numpy and
``math`` may differ in the last bit).

Per sample the caller runs :meth:`AdrcBank.observe` once (the LESO of all C channels,
Qiao et al. 2022, Eqs. 18-21), then :meth:`AdrcBank.control` per group of channels (a
group's references may depend on another group's output, as the attitude targets depend on
the position loops), then :meth:`AdrcBank.apply` with the controls really applied.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from controllers.adaptive import AdaptiveGainConfig
from controllers.channel import AdrcGains
from controllers.leso import LinearESO

__all__ = ["AdrcBank", "BankGroup", "BatchedRbf", "fhan", "wrap_angles"]

_TWO_PI = 2.0 * math.pi


def wrap_angles(angle: np.ndarray) -> np.ndarray:
    """``angle`` (rad, any shape) wrapped to (-pi, pi], exactly as
    :func:`controllers.cascade.wrap_angle`.

    ``fmod`` is exact, and so is the one correction by ``2 pi`` (Sterbenz), so the result
    is the IEEE remainder ``math.remainder(angle, 2 pi)`` bit for bit, with -pi mapped to pi.
    """
    r = np.fmod(angle, _TWO_PI)
    r = r - _TWO_PI * (r > math.pi)
    return r + _TWO_PI * (r <= -math.pi)


def fhan(x1: np.ndarray, x2: np.ndarray, r: np.ndarray, h0: np.ndarray) -> np.ndarray:
    """Han's fhan (Han 2009, Eq. 11; Qiao et al. 2022, Eq. 13) elementwise.

    The formula and operation order of :func:`controllers.td.fhan`; ``np.sign`` is the
    signum with sign(0) = 0. Arguments broadcast; units as there (x1 units, x2 units/s,
    r units/s^2, h0 s); returns the acceleration command, units/s^2.
    """
    d = r * h0 * h0
    a0 = h0 * x2
    y = x1 + a0
    a1 = np.sqrt(d * (d + 8.0 * np.abs(y)))
    a2 = a0 + np.sign(y) * (a1 - d) / 2.0
    sy = (np.sign(y + d) - np.sign(y - d)) / 2.0
    a = (a0 + y - a2) * sy + a2
    sa = (np.sign(a + d) - np.sign(a - d)) / 2.0
    sign_a = np.sign(a)
    return -r * (a / d - sign_a) * sa - r * sign_a


class BatchedRbf:
    """K robust networks (:class:`controllers.rbf.RbfNetwork`) for each of N worlds.

    Qiao et al. 2022, Eqs. 14-17, with the online law of :mod:`controllers.rbf`.

    Parameters
    ----------
    w_in0, w_out0:
        (N, K, H, 3) and (N, K, H) initial weights: world ``n`` channel ``k`` as its scalar
        network starts (seeded or warm-started).
    output_scale, learning_rate, weight_bound, leakage:
        (K,) per channel, as :class:`controllers.rbf.RbfConfig`.
    input_scale:
        (K, 3) per channel (s1, s2, s3).
    sign_b0:
        (K,) sign of each channel's b0.
    dt:
        Sample time, s.
    """

    def __init__(
        self,
        w_in0: np.ndarray,
        w_out0: np.ndarray,
        *,
        output_scale: np.ndarray,
        learning_rate: np.ndarray,
        weight_bound: np.ndarray,
        leakage: np.ndarray,
        input_scale: np.ndarray,
        sign_b0: np.ndarray,
        dt: float,
    ) -> None:
        self._w_in0 = np.array(w_in0, dtype=float)
        self._w_out0 = np.array(w_out0, dtype=float)
        n, k, hidden, _ = self._w_in0.shape
        decay = 1.0 - learning_rate * dt * leakage
        self._decay_in = decay[:, None, None]
        self._decay_out = decay[:, None]
        self._pull_in = (1.0 - self._decay_in) * self._w_in0
        self._pull_out = (1.0 - self._decay_out) * self._w_out0
        self._leaks = bool(np.any(leakage > 0.0))
        self._rate_sign = learning_rate * dt * sign_b0
        self._inv_scale = 1.0 / np.asarray(input_scale, dtype=float)
        self._inv_s1 = self._inv_scale[:, 0].copy()
        self._bound_in = np.asarray(weight_bound, dtype=float)[:, None, None]
        self._bound_out = np.asarray(weight_bound, dtype=float)[:, None]
        self._scale = np.asarray(output_scale, dtype=float)
        self.w_in = self._w_in0.copy()
        self.w_out = self._w_out0.copy()
        self._x = np.zeros((n, k, 3))
        self._h = np.zeros((n, k, hidden))
        self._t = np.zeros((n, k))
        self._primed = np.zeros(n, dtype=bool)
        self.output = np.zeros((n, k))
        """(N, K) last u_robust, units of u."""

    def reset(self, rows: np.ndarray | bool) -> None:
        """Initial weights and a cleared output for the worlds in ``rows`` ((N,) bool, or
        True for all)."""
        rows = np.broadcast_to(np.asarray(rows, dtype=bool), self._primed.shape)
        np.copyto(self.w_in, self._w_in0, where=rows[:, None, None, None])
        np.copyto(self.w_out, self._w_out0, where=rows[:, None, None])
        np.copyto(self._x, 0.0, where=rows[:, None, None])
        np.copyto(self._h, 0.0, where=rows[:, None, None])
        np.copyto(self._t, 0.0, where=rows[:, None])
        np.copyto(self.output, 0.0, where=rows[:, None])
        self._primed[rows] = False

    @property
    def weight_norm(self) -> np.ndarray:
        """(N, K) Euclidean norm of each network's weights."""
        w_in, w_out = self.w_in, self.w_out
        return np.sqrt((w_in * w_in).sum(axis=(2, 3)) + (w_out * w_out).sum(axis=2))

    def update(self, e1: np.ndarray, e2: np.ndarray, y1: np.ndarray, error: np.ndarray) -> None:
        """Train on ``error`` with the previous activations, then evaluate; all (N, K).

        As :meth:`controllers.rbf.RbfNetwork.update` (e1 units, e2 units/s, y1 units,
        error in units of e1); the result is :attr:`output`. Worlds evaluated for the
        first time since :meth:`reset` are not trained.
        """
        primed = self._primed
        if primed.any():
            t, h = self._t, self._h
            g = (self._rate_sign * error * self._inv_s1 * (1.0 - t * t))[:, :, None]
            hidden_grad = self.w_out * (1.0 - h * h) * g
            outer = hidden_grad[:, :, :, None] * self._x[:, :, None, :]
            w_out, w_in = self.w_out, self.w_in
            if self._leaks:
                w_out = w_out * self._decay_out + self._pull_out
                w_in = w_in * self._decay_in + self._pull_in
            w_out = np.maximum(np.minimum(w_out + h * g, self._bound_out), -self._bound_out)
            w_in = np.maximum(np.minimum(w_in + outer, self._bound_in), -self._bound_in)
            if primed.all():
                self.w_out, self.w_in = w_out, w_in
            else:
                np.copyto(self.w_out, w_out, where=primed[:, None, None])
                np.copyto(self.w_in, w_in, where=primed[:, None, None, None])
        self._x = np.stack((e1, e2, y1), axis=2) * self._inv_scale
        self._h = np.tanh(np.matmul(self.w_in, self._x[:, :, :, None])[:, :, :, 0])
        self._t = np.tanh((self.w_out * self._h).sum(axis=2))
        primed[:] = True
        self.output = self._scale * self._t


class _Adaptation:
    """AP-ADRC gain adaptation of K channels over N worlds (:mod:`controllers.adaptive`)."""

    def __init__(
        self, configs: Sequence[AdaptiveGainConfig], gains: Sequence[AdrcGains], dt: float
    ) -> None:
        def per(values: Iterable[float]) -> np.ndarray:
            return np.array([float(v) for v in values])

        kp0 = per(g.kp for g in gains)
        kd0 = per(g.kd for g in gains)
        wn = np.sqrt(kp0)
        self._kp0, self._kd0 = kp0, kd0
        self._gp_kp0 = per(c.gamma_p for c in configs) * kp0
        self._gd_kd0 = per(c.gamma_d for c in configs) * kd0
        self._sigma_p = per(c.sigma_p for c in configs)
        self._sigma_d = per(c.sigma_d for c in configs)
        self._kp_min = per(c.kp_min for c in configs)
        self._kp_max = per(c.kp_max for c in configs)
        self._kd_min = per(c.kd_min for c in configs)
        self._kd_max = per(c.kd_max for c in configs)
        self._dz1 = per(c.e_deadzone for c in configs)
        self._dz2 = wn * self._dz1
        self._scale1 = per(c.e_scale for c in configs)
        self._scale2 = wn * self._scale1
        self._dt = dt

    def update(
        self, kp: np.ndarray, kd: np.ndarray, e1: np.ndarray, e2: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """New (kp, kd), (N, K), from the errors e1 (units) and e2 (units/s); as
        :meth:`controllers.adaptive.AdaptiveGains.update` (Qiao et al. 2022, Eqs. 24-28)."""
        # Dead zone sign(e) max(|e| - delta, 0), exactly: e - clip(e, -delta, delta).
        eps1 = (e1 - np.minimum(np.maximum(e1, -self._dz1), self._dz1)) / self._scale1
        eps2 = (e2 - np.minimum(np.maximum(e2, -self._dz2), self._dz2)) / self._scale2
        eps1_sq = eps1 * eps1
        eps2_sq = eps2 * eps2
        m_sq = 1.0 + eps1_sq + eps2_sq
        dt = self._dt
        kp = kp + dt * (self._gp_kp0 * eps1_sq / m_sq - self._sigma_p * (kp - self._kp0))
        kd = kd + dt * (self._gd_kd0 * eps2_sq / m_sq - self._sigma_d * (kd - self._kd0))
        kp = np.minimum(np.maximum(kp, self._kp_min), self._kp_max)
        kd = np.minimum(np.maximum(kd, self._kd_min), self._kd_max)
        return kp, kd


@dataclass(frozen=True)
class BankGroup:
    """Channels of an :class:`AdrcBank` that :meth:`AdrcBank.control` advances together."""

    columns: slice
    """The group's columns of the bank (contiguous, ``slice(start, stop)``)."""
    adaptation: tuple[AdaptiveGainConfig, ...] | None = None
    """AP-ADRC adaptation of every channel of the group, or None for fixed gains."""
    network: BatchedRbf | None = None
    """The group's robust networks (K = group width), or None."""


class AdrcBank:
    """C ADRC channels of N worlds (:class:`controllers.channel.AdrcChannel`, vectorised).

    Parameters
    ----------
    gains:
        (C,) channel parameters, one per column.
    dt:
        Sample time of every channel, s.
    n_worlds:
        N.
    groups:
        Disjoint groups covering the columns; each has its own adaptation and network.

    Attributes
    ----------
    v1, v2, z1, z2, z3, kp, kd, u, u_applied:
        (N, C) the signals of :attr:`controllers.channel.AdrcChannel.internal_names`.
    """

    def __init__(
        self, gains: Sequence[AdrcGains], *, dt: float, n_worlds: int, groups: Sequence[BankGroup]
    ) -> None:
        c = len(gains)
        covered = sorted(i for g in groups for i in range(c)[g.columns])
        if covered != list(range(c)):
            raise ValueError(f"AdrcBank: groups must cover columns 0..{c - 1} once each")
        self.gains = tuple(gains)
        self.dt = float(dt)
        self.groups = tuple(groups)
        lesos = [LinearESO(dt, g.b0, g.omega_o, form=g.observer) for g in gains]
        l1, l2, l3 = (np.array([leso.gains[i] for leso in lesos]) for i in range(3))
        b0 = np.array([g.b0 for g in gains])
        self._zoh = np.array([g.observer == "zoh" for g in gains])
        self._l1, self._l2, self._l3 = l1, l2, l3
        self._t_l3 = dt * l3
        self._half_t2 = 0.5 * dt * dt
        self._b0_t = b0 * dt
        self._b0_half_t2 = b0 * self._half_t2
        self._b0 = b0
        self._td = np.array([g.td for g in gains])
        self._r = np.array([g.r for g in gains])
        self._h0 = np.array([g.h0 for g in gains])
        self._u_min = np.array([g.u_min for g in gains])
        self._u_max = np.array([g.u_max for g in gains])
        self._kp0 = np.array([g.kp for g in gains])
        self._kd0 = np.array([g.kd for g in gains])
        self._adaptation = [
            _Adaptation(g.adaptation, gains[g.columns], dt) if g.adaptation is not None else None
            for g in self.groups
        ]
        # Per group: its TD columns (absolute and within the group), or None.
        self._td_columns = []
        for g in self.groups:
            rel = np.flatnonzero(self._td[g.columns])
            self._td_columns.append((rel + g.columns.start, rel) if rel.size else None)
        shape = (n_worlds, c)
        self.z1, self.z2, self.z3 = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        self.v1, self.v2 = np.zeros(shape), np.zeros(shape)
        self.kp = np.broadcast_to(self._kp0, shape).copy()
        self.kd = np.broadcast_to(self._kd0, shape).copy()
        self.u, self.u_applied = np.zeros(shape), np.zeros(shape)
        self._ydot0 = np.zeros(shape)
        self._first = np.ones(shape, dtype=bool)

    def reset(
        self,
        rows: np.ndarray | bool,
        columns: slice,
        y0: np.ndarray,
        reference0: np.ndarray,
        ydot0: np.ndarray,
    ) -> None:
        """:meth:`controllers.channel.AdrcChannel.reset` of ``columns`` in the worlds
        ``rows`` ((N,) bool, or True for all); ``y0``, ``reference0``, ``ydot0`` are
        (N, width of ``columns``) (units, units, units/s)."""
        where = np.asarray(rows, dtype=bool)
        where = where[:, None] if where.ndim else where
        td = self._td[columns]

        def put(state: np.ndarray, value) -> None:
            np.copyto(state[:, columns], value, where=where)

        put(self._ydot0, ydot0)
        put(self.z1, y0)
        put(self.z2, ydot0)
        put(self.z3, 0.0)
        put(self.v1, np.where(td, y0, reference0))
        put(self.v2, 0.0)
        put(self.kp, self._kp0[columns])
        put(self.kd, self._kd0[columns])
        put(self.u, 0.0)
        put(self.u_applied, 0.0)
        put(self._first, True)
        span = range(len(self._td))[columns]
        for g in self.groups:
            if g.network is not None and set(range(len(self._td))[g.columns]) <= set(span):
                g.network.reset(rows)

    def observe(self, y: np.ndarray) -> None:
        """Advance every LESO with the measured outputs ``y`` (N, C) and the controls
        applied since the last sample (Qiao et al. 2022, Eqs. 18-21; :mod:`controllers.leso`);
        a channel's first sample after :meth:`reset` initialises its observer on ``y``."""
        z1, z2, z3, u = self.z1, self.z2, self.z3, self.u_applied
        dt = self.dt
        if self._zoh.all():
            n1, n2, n3 = self._zoh_step(y, z1, z2, z3, u, dt)
        elif not self._zoh.any():
            n1, n2, n3 = self._euler_step(y, z1, z2, z3, u, dt)
        else:
            zoh = self._zoh_step(y, z1, z2, z3, u, dt)
            euler = self._euler_step(y, z1, z2, z3, u, dt)
            n1, n2, n3 = (np.where(self._zoh, a, b) for a, b in zip(zoh, euler, strict=True))
        first = self._first
        if first.any():
            n1 = np.where(first, y, n1)
            n2 = np.where(first, self._ydot0, n2)
            n3 = np.where(first, 0.0, n3)
            first[...] = False
        self.z1, self.z2, self.z3 = n1, n2, n3

    def _zoh_step(self, y, z1, z2, z3, u, dt):
        p1 = z1 + dt * z2 + self._half_t2 * z3 + self._b0_half_t2 * u
        p2 = z2 + dt * z3 + self._b0_t * u
        e = y - p1
        return p1 + self._l1 * e, p2 + self._l2 * e, z3 + self._l3 * e

    def _euler_step(self, y, z1, z2, z3, u, dt):
        e = y - z1
        return (
            z1 + dt * (z2 + self._l1 * e),
            z2 + dt * (z3 + self._l2 * e) + self._b0_t * u,
            z3 + self._t_l3 * e,
        )

    def control(
        self,
        group: int,
        reference: np.ndarray,
        y: np.ndarray,
        reference_rate: np.ndarray,
        reference_accel: np.ndarray,
    ) -> np.ndarray:
        """Controls (N, K) of group ``group`` (K channels) after :meth:`observe`.

        Steps 2-5 of :meth:`controllers.channel.AdrcChannel.update`: TD (Eq. 13),
        errors, adaptive gains (Eqs. 24-28), network (Eqs. 14-17), law (Eqs. 22-23) and
        output limits. Arguments are (N, K): reference (units), measured output y (units),
        its rate (units/s) and acceleration (units/s^2).
        """
        g = self.groups[group]
        cols = g.columns
        z1, z2, z3 = self.z1[:, cols], self.z2[:, cols], self.z3[:, cols]
        v1, v2, accel = reference, reference_rate, reference_accel
        td = self._td_columns[group]
        if td is not None:
            absolute, rel = td
            old1, old2 = self.v1[:, absolute], self.v2[:, absolute]
            fh = fhan(old1 - reference[:, rel], old2, self._r[absolute], self._h0[absolute])
            v1, v2, accel = np.array(v1, dtype=float), np.array(v2, dtype=float), accel.copy()
            v1[:, rel] = old1 + self.dt * old2
            v2[:, rel] = old2 + self.dt * fh
            accel[:, rel] = 0.0
        e1 = v1 - z1
        e2 = v2 - z2
        adaptation = self._adaptation[group]
        if adaptation is not None:
            kp, kd = adaptation.update(self.kp[:, cols], self.kd[:, cols], e1, e2)
            self.kp[:, cols] = kp
            self.kd[:, cols] = kd
        else:
            kp, kd = self.kp[:, cols], self.kd[:, cols]
        u = (kp * e1 + kd * e2 + accel - z3) / self._b0[cols]
        if g.network is not None:
            ratio = np.divide(kd, kp, out=np.zeros_like(kp), where=kp > 0.0)
            g.network.update(e1, e2, y, e1 + ratio * e2)
            u = u + g.network.output
        u = np.minimum(np.maximum(u, self._u_min[cols]), self._u_max[cols])
        self.v1[:, cols] = v1
        self.v2[:, cols] = v2
        self.u[:, cols] = u
        self.u_applied[:, cols] = u
        return u

    def apply(self, u_applied: np.ndarray) -> None:
        """The controls (N, C) really applied over the coming interval (units of u)."""
        self.u_applied = np.array(u_applied, dtype=float)
