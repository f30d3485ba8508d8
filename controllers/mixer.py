"""The mixer: a body wrench [F, tau_x, tau_y, tau_z] to four rotor thrusts, and back.

**Reference implementation.** Mixer here is the slow, readable scalar form the compiled
kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``).

The allocation matrix ``A`` of :func:`controllers.vehicle.allocation_matrix` maps rotor
thrusts to the wrench, ``w = A @ T`` (Qiao et al. 2022, Eq. 7, before division by m, p1, p2,
p3); the mixer is its inverse (the paper's inverse of Eq. 7). Both layouts ("x" and "+")
give an invertible ``A`` because the four rotors are not collinear and ``ro > 0``.

With unbounded rotor thrust ("ideal actuator" mode, docs/paper.md, section 5) the mixer is
exactly ``T = A^-1 w``. With thrust limits ``[thrust_min, thrust_max]`` (N, per rotor) a
demand that ``A^-1 w`` cannot meet within the limits is met in this priority order:

1. **Collective thrust** ``F``: clipped to ``[4 thrust_min, 4 thrust_max]`` (the only way
   it is ever lost), then kept exactly.
2. **Roll and pitch torque** ``(tau_x, tau_y)``: scaled by one common factor ``alpha`` in
   [0, 1] (the torque direction is kept), as large as any yaw torque between zero and the
   demand allows.
3. **Yaw torque** ``tau_z``: scaled by the largest ``beta`` in [0, 1] that fits with that
   ``alpha``.

The thrusts are ``T = F/4 + alpha A^-1 [0, tau_x, tau_y, 0] + beta A^-1 [0, 0, 0, tau_z]``;
each part moves the rotors along a column of ``A^-1``, which leaves the other parts of the
wrench unchanged. Steps 2-3 are the lexicographic maximum of ``(alpha, beta)`` over a
polygon (eight rotor half-planes and the unit box), found exactly at its vertices, so the
result is identical to ``A^-1 w`` whenever that is feasible. A final clip only removes
floating-point round-off. Yaw comes last because its authority per newton is tiny
(``ro`` = 0.01 m in Table 1) while losing roll/pitch costs position.

**Attitude-priority ("airmode") mixing**, :meth:`Mixer.mix_airmode`, used only by the
take-off pivot (``controllers.takeoff``, ``PIVOT``), reorders the priorities: roll/pitch
torque first (common factor ``alpha``), then yaw (``beta``), then the collective, which is
the feasible value closest to the demand once ``alpha`` and ``beta`` are fixed. The
collective is then a free variable of steps 1-2: a collective demand below what the torque
needs is *raised* to the least collective that carries that torque (on the pivot: all the
thrust on the rotors on the lifting side). Eliminating the collective ``c`` (rotor ``i``
needs ``(lo - v_i) / f_i <= c <= (hi - v_i) / f_i`` with ``v = alpha rp + beta yaw`` and
``f`` the collective column of ``A^-1``, every entry > 0) leaves the pairwise constraints
``v_j / f_j - v_i / f_i <= hi / f_j - lo / f_i``: again a polygon in ``(alpha, beta)``,
solved exactly at its vertices by the same routine. With collective-first mixing a
saturated collective leaves no roll authority at all (``c = 4 lo`` or ``4 hi``).
"""

from __future__ import annotations

import numpy as np

from controllers.settings import check_thrust_limits
from controllers.vehicle import VehicleParams, allocation_matrix

__all__ = ["Mixer", "airmode_collective_interval", "airmode_fractions"]


def _priority_fractions(
    base: np.ndarray, roll_pitch: np.ndarray, yaw: np.ndarray, lo: float, hi: float
) -> tuple[float, float]:
    """Lexicographic maximum of ``(alpha, beta)`` in [0, 1]^2 with the thrusts in limits.

    Thrusts are ``base + alpha roll_pitch + beta yaw`` (each (4,), N); ``base`` must lie
    within ``[lo, hi]``, so ``(0, 0)`` is feasible.
    """
    direction = np.column_stack([roll_pitch, yaw])
    return _lexicographic_max(
        np.vstack([direction, -direction]), np.concatenate([hi - base, base - lo])
    )


def airmode_fractions(
    collective_column: np.ndarray,
    roll_pitch: np.ndarray,
    yaw: np.ndarray,
    lo: float,
    hi: float,
    collective_max: float = np.inf,
) -> tuple[float, float]:
    """Lexicographic maximum of ``(alpha, beta)`` in [0, 1]^2 for which SOME collective fits.

    Thrusts are ``c f + alpha roll_pitch + beta yaw`` (each (4,), N; ``f`` =
    ``collective_column`` > 0) with ``c <= collective_max`` free; ``lo < hi`` finite,
    ``collective_max >= 4 lo``. Rotor ``i`` bounds ``c`` to ``[(lo - v_i) / f_i, (hi - v_i)
    / f_i]``; the intervals meet exactly when ``v_j / f_j - v_i / f_i <= hi / f_j - lo /
    f_i`` for every ordered pair (module docstring), and reach below the cap when ``-v_i /
    f_i <= collective_max - lo / f_i``. ``(0, 0)`` is always feasible.
    """
    f = collective_column
    scaled = np.column_stack([roll_pitch / f, yaw / f])
    i, j = np.nonzero(~np.eye(len(f), dtype=bool))
    g = np.vstack([scaled[j] - scaled[i], -scaled])
    h = np.concatenate([hi / f[j] - lo / f[i], collective_max - lo / f])
    return _lexicographic_max(g, h)


def airmode_collective_interval(
    collective_column: np.ndarray,
    thrusts: np.ndarray,
    lo: float,
    hi: float,
    collective_max: float = np.inf,
) -> tuple[float, float]:
    """``[c_lo, c_hi]``: the collectives ``c <= collective_max`` (N) with ``c f + thrusts``
    within limits."""
    f = collective_column
    c_hi = min(float(np.min((hi - thrusts) / f)), collective_max)
    return float(np.max((lo - thrusts) / f)), c_hi


def _lexicographic_max(g: np.ndarray, h: np.ndarray) -> tuple[float, float]:
    """Lexicographic maximum of ``(alpha, beta)`` in [0, 1]^2 subject to ``g [a, b] <= h``.

    ``(0, 0)`` must be feasible (``h >= 0``). The optimum is a vertex of the feasible
    polygon; every pairwise intersection of constraint lines (the unit box included) is
    tried. Constraints with an infinite bound are dropped.
    """
    g = np.vstack([g, np.eye(2), -np.eye(2)])
    h = np.concatenate([h, [1.0, 1.0, 0.0, 0.0]])
    keep = np.isfinite(h)
    g, h = g[keep], h[keep]
    i, j = np.triu_indices(len(h), k=1)
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > 1e-12
    i, j, det = i[ok], j[ok], det[ok]
    alpha = (h[i] * g[j, 1] - h[j] * g[i, 1]) / det
    beta = (g[i, 0] * h[j] - g[j, 0] * h[i]) / det
    tol = 1e-9 * (1.0 + np.abs(h).max())
    feasible = (g @ np.vstack([alpha, beta]) <= h[:, None] + tol).all(axis=0)
    alpha, beta = alpha[feasible], beta[feasible]
    if alpha.size == 0:
        return 0.0, 0.0
    best = alpha.max()
    top = alpha >= best - 1e-12
    return float(np.clip(best, 0.0, 1.0)), float(np.clip(beta[top].max(), 0.0, 1.0))


class Mixer:
    """Rotor thrusts from a body wrench, with a documented saturation priority.

    Parameters
    ----------
    params:
        Nominal vehicle (layout, arm length ``j``, yaw coefficient ``ro``).
    thrust_min, thrust_max:
        Per-rotor thrust limits, N. Both infinite (the default) is the paper's ideal,
        unbounded actuator; then :meth:`mix` is exactly ``A^-1 w``.
    """

    def __init__(
        self,
        params: VehicleParams,
        *,
        thrust_min: float = -np.inf,
        thrust_max: float = np.inf,
    ) -> None:
        check_thrust_limits(thrust_min, thrust_max)
        self.thrust_min = float(thrust_min)
        self.thrust_max = float(thrust_max)
        self.matrix = allocation_matrix(params)
        """A, shape (4, 4): rotor thrusts (N) to [F (N), tau_x, tau_y, tau_z (N m)]."""
        self.inverse = np.linalg.inv(self.matrix)
        """A^-1, shape (4, 4): the ideal mixer."""
        self._col_f = self.inverse[:, 0].copy()
        self._rp = self.inverse[:, 1:3].copy()
        self._col_yaw = self.inverse[:, 3].copy()

    def mix(self, wrench: np.ndarray) -> np.ndarray:
        """Rotor thrusts for a demanded wrench.

        Parameters
        ----------
        wrench:
            (4,) [F (N, along body z), tau_x, tau_y, tau_z (N m, body frame)].

        Returns
        -------
        numpy.ndarray
            (4,) rotor thrusts, N, rotor order 1..4, within ``[thrust_min, thrust_max]``.
        """
        forces = self.inverse @ wrench
        lo, hi = self.thrust_min, self.thrust_max
        f1, f2, f3, f4 = forces.tolist()
        if lo <= f1 <= hi and lo <= f2 <= hi and lo <= f3 <= hi and lo <= f4 <= hi:
            return forces
        collective = min(max(float(wrench[0]), 4.0 * lo), 4.0 * hi)
        base = self._col_f * collective
        roll_pitch = self._rp @ wrench[1:3]
        yaw = self._col_yaw * float(wrench[3])
        alpha, beta = _priority_fractions(base, roll_pitch, yaw, lo, hi)
        forces = base + alpha * roll_pitch + beta * yaw
        return np.clip(forces, lo, hi)

    def mix_airmode(self, wrench: np.ndarray, collective_max: float = np.inf) -> np.ndarray:
        """Rotor thrusts for a demanded wrench with attitude priority (module docstring).

        Roll/pitch torque first (scaled by the largest common ``alpha``), then yaw (the
        largest ``beta``), then the collective: the feasible value nearest ``wrench[0]``, at
        most ``collective_max``. Identical to :meth:`mix` whenever ``A^-1 w`` is within the
        limits (and its collective within the cap); with infinite limits it is ``A^-1 w``.

        Parameters
        ----------
        wrench:
            (4,) [F (N), tau_x, tau_y, tau_z (N m)].
        collective_max:
            N, cap on the collective (the take-off pivot's friction limit); at least
            ``4 thrust_min``. The torque is scaled down (``alpha``) to fit under it.

        Returns
        -------
        numpy.ndarray
            (4,) rotor thrusts, N, within ``[thrust_min, thrust_max]``.
        """
        forces = self.inverse @ wrench
        lo, hi = self.thrust_min, self.thrust_max
        cap = max(float(collective_max), 4.0 * lo)
        within = bool(np.all((forces >= lo) & (forces <= hi))) and float(wrench[0]) <= cap
        if within or not (np.isfinite(lo) and np.isfinite(hi)):
            return forces
        roll_pitch = self._rp @ wrench[1:3]
        yaw = self._col_yaw * float(wrench[3])
        alpha, beta = airmode_fractions(self._col_f, roll_pitch, yaw, lo, hi, cap)
        rest = alpha * roll_pitch + beta * yaw
        c_lo, c_hi = airmode_collective_interval(self._col_f, rest, lo, hi, cap)
        collective = min(max(float(wrench[0]), c_lo), max(c_lo, c_hi))
        return np.clip(self._col_f * collective + rest, lo, hi)

    def allocate(self, forces: np.ndarray) -> np.ndarray:
        """The wrench (4,) [F, tau_x, tau_y, tau_z] that rotor thrusts (4,) N produce."""
        return self.matrix @ forces
