"""The priority mixer, compiled: a body wrench [F, tau_x, tau_y, tau_z] to four rotor
thrusts within their limits, and back.

The allocation matrix ``A`` (``controllers.vehicle.allocation_matrix``) maps rotor thrusts
to the wrench, ``w = A T`` (Qiao et al. 2022, Eq. 7, before division by m, p1, p2, p3);
the mixer is its inverse, invertible for both layouts since the rotors are not collinear
and ``ro > 0``. With unbounded thrust ("ideal actuator") it is exactly ``T = A^-1 w``.
With limits [thrust_min, thrust_max] a demand ``A^-1 w`` cannot meet is met in this order
(:func:`mix`):

1. the collective F, clipped to [4 thrust_min, 4 thrust_max] (the only way it is ever
   lost), then kept exactly;
2. the roll and pitch torque, scaled by one factor alpha in [0, 1] (direction kept), as
   large as any yaw torque between zero and the demand allows;
3. the yaw torque, scaled by the largest beta in [0, 1] that fits with that alpha.

``T = F/4 + alpha A^-1 [0, tau_x, tau_y, 0] + beta A^-1 [0, 0, 0, tau_z]``: each part moves
the rotors along a column of ``A^-1`` and leaves the other parts of the wrench unchanged.
Steps 2-3 are the lexicographic maximum of (alpha, beta) over a polygon (eight rotor
half-planes and the unit box), found exactly at its vertices, so the result is ``A^-1 w``
whenever that is feasible; a final clip only removes round-off. Yaw comes last: its
authority per newton is tiny (``ro`` = 0.01 m, Table 1), while losing roll/pitch costs
position.

Attitude priority ("airmode", :func:`mix_airmode`), only for the take-off pivot
(``PIVOT``): roll/pitch torque first (alpha), then yaw (beta), then the feasible
collective nearest the demand under a cap. A collective demand below what the torque
needs is raised to the least that carries it (on the pivot: all the thrust on the lifting
side); with collective-first mixing a saturated collective would leave no roll authority.
Eliminating the collective c (rotor i needs ``(lo - v_i) / f_i <= c <= (hi - v_i) / f_i``,
``v = alpha rp + beta yaw``, f the collective column of ``A^-1``, every entry > 0) leaves
the pairwise constraints ``v_j / f_j - v_i / f_i <= hi / f_j - lo / f_i``: again a polygon
in (alpha, beta), solved at its vertices by the same routine.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.kernel.jit import kernel_inline, kernel_jit, kernel_jit_internal

__all__ = [
    "airmode_fractions",
    "allocate",
    "lexicographic_max",
    "mix",
    "mix_airmode",
    "priority_fractions",
]


@kernel_inline
def _feasible_vertex(
    g0: np.ndarray, g1: np.ndarray, h: np.ndarray, m: int, i: int, j: int, tol: float
) -> tuple:
    """(feasible, alpha, beta) of the crossing of constraint lines ``i`` and ``j`` of the
    ``m`` lines ``g0 alpha + g1 beta <= h`` (not feasible if they are parallel)."""
    det = g0[i] * g1[j] - g1[i] * g0[j]
    if not abs(det) > 1e-12:
        return False, 0.0, 0.0
    alpha = (h[i] * g1[j] - h[j] * g1[i]) / det
    beta = (g0[i] * h[j] - g0[j] * h[i]) / det
    for k in range(m):
        if not g0[k] * alpha + g1[k] * beta <= h[k] + tol:
            return False, alpha, beta
    return True, alpha, beta


@kernel_jit_internal
def lexicographic_max(g0: np.ndarray, g1: np.ndarray, h: np.ndarray, m: int) -> tuple:
    """Lexicographic maximum of (alpha, beta) in [0, 1]^2 subject to the first ``m`` of
    ``g0 alpha + g1 beta <= h``: the unit box
    is appended (the arrays need ``m + 4`` entries), lines with an infinite bound are
    dropped and every pairwise intersection of the rest is tried."""
    for k in range(4):  # alpha <= 1, beta <= 1, -alpha <= 0, -beta <= 0
        sgn = 1.0 if k < 2 else -1.0
        g0[m + k] = sgn if k % 2 == 0 else 0.0
        g1[m + k] = sgn if k % 2 == 1 else 0.0
        h[m + k] = 1.0 if k < 2 else 0.0
    kept = 0
    for k in range(m + 4):
        if math.isfinite(h[k]):
            g0[kept], g1[kept], h[kept] = g0[k], g1[k], h[k]
            kept += 1
    h_max = 0.0
    for k in range(kept):
        h_max = max(h_max, abs(h[k]))
    tol = 1e-9 * (1.0 + h_max)
    best = -np.inf  # largest feasible alpha
    for i in range(kept):
        for j in range(i + 1, kept):
            ok, alpha, beta = _feasible_vertex(g0, g1, h, kept, i, j, tol)
            if ok and alpha > best:
                best = alpha
    if best == -np.inf:
        return 0.0, 0.0
    top_beta = -np.inf  # largest feasible beta with alpha on the top level
    for i in range(kept):
        for j in range(i + 1, kept):
            ok, alpha, beta = _feasible_vertex(g0, g1, h, kept, i, j, tol)
            if ok and alpha >= best - 1e-12 and beta > top_beta:
                top_beta = beta
    return min(max(best, 0.0), 1.0), min(max(top_beta, 0.0), 1.0)


@kernel_inline
def priority_fractions(
    base: np.ndarray, roll_pitch: np.ndarray, yaw: np.ndarray, lo: float, hi: float
) -> tuple:
    """Lexicographic maximum of (alpha, beta) in [0, 1]^2 with ``base + alpha roll_pitch
    + beta yaw`` (each (4,), N) inside [lo, hi]."""
    g0 = np.empty(12)
    g1 = np.empty(12)
    h = np.empty(12)
    for k in range(4):
        g0[k], g1[k], h[k] = roll_pitch[k], yaw[k], hi - base[k]
        g0[k + 4], g1[k + 4], h[k + 4] = -roll_pitch[k], -yaw[k], base[k] - lo
    return lexicographic_max(g0, g1, h, 8)


@kernel_inline
def airmode_fractions(
    f: np.ndarray, roll_pitch: np.ndarray, yaw: np.ndarray, lo: float, hi: float, cap: float
) -> tuple:
    """Lexicographic maximum of (alpha, beta) in [0, 1]^2 for which some collective ``c <=
    cap`` keeps ``c f + alpha roll_pitch + beta yaw`` inside [lo, hi]
    (the collective eliminated pairwise,
    ``v_j / f_j - v_i / f_i <= hi / f_j - lo / f_i`` for every ordered pair i != j, and
    ``-v_i / f_i <= cap - lo / f_i``)."""
    g0 = np.empty(20)
    g1 = np.empty(20)
    h = np.empty(20)
    m = 0
    for i in range(4):  # ordered pairs in numpy.nonzero(~eye(4)) order
        for j in range(4):
            if i != j:
                g0[m] = roll_pitch[j] / f[j] - roll_pitch[i] / f[i]
                g1[m] = yaw[j] / f[j] - yaw[i] / f[i]
                h[m] = hi / f[j] - lo / f[i]
                m += 1
    for i in range(4):
        g0[m], g1[m], h[m] = -(roll_pitch[i] / f[i]), -(yaw[i] / f[i]), cap - lo / f[i]
        m += 1
    return lexicographic_max(g0, g1, h, m)


@kernel_inline
def _ideal(p, wrench: np.ndarray, forces: np.ndarray, lo: float, hi: float) -> bool:
    """``A^-1 wrench`` into ``forces``; True if every rotor is within [lo, hi]."""
    inside = True
    for i in range(4):
        total = 0.0
        for j in range(4):
            total += p.mixer[i, j] * wrench[j]
        forces[i] = total
        if not lo <= total <= hi:
            inside = False
    return inside


@kernel_inline
def _columns(p, wrench: np.ndarray) -> tuple:
    """The collective column ``f`` of ``A^-1`` and the thrusts of the roll/pitch and of the
    yaw torque demands, each (4,)."""
    f = np.empty(4)
    roll_pitch = np.empty(4)
    yaw = np.empty(4)
    a_inv = p.mixer
    for i in range(4):
        f[i] = a_inv[i, 0]
        roll_pitch[i] = a_inv[i, 1] * wrench[1] + a_inv[i, 2] * wrench[2]
        yaw[i] = a_inv[i, 3] * wrench[3]
    return f, roll_pitch, yaw


@kernel_jit
def mix(p, wrench: np.ndarray, forces: np.ndarray) -> None:
    """Rotor thrusts (4,) N into ``forces`` for the wrench (4,) [F, tau_x, tau_y, tau_z]
    of one world (parameters ``p``, ``controllers.kernel.layout.PARAMS``), within its thrust limits
    (module docstring, collective first)."""
    lo, hi = p.thrust_min, p.thrust_max
    if _ideal(p, wrench, forces, lo, hi):
        return
    collective = min(max(wrench[0], 4.0 * lo), 4.0 * hi)
    f, roll_pitch, yaw = _columns(p, wrench)
    base = np.empty(4)
    for i in range(4):
        base[i] = f[i] * collective
    alpha, beta = priority_fractions(base, roll_pitch, yaw, lo, hi)
    for i in range(4):
        forces[i] = min(max(base[i] + alpha * roll_pitch[i] + beta * yaw[i], lo), hi)


@kernel_jit
def mix_airmode(p, wrench: np.ndarray, collective_max: float, forces: np.ndarray):
    """Rotor thrusts (4,) N into ``forces`` with attitude priority: roll/pitch torque,
    then yaw, then the collective nearest ``wrench[0]`` under ``collective_max``
    (module docstring; the take-off pivot's mixer)."""
    lo, hi = p.thrust_min, p.thrust_max
    cap = max(collective_max, 4.0 * lo)
    inside = _ideal(p, wrench, forces, lo, hi) and wrench[0] <= cap
    if inside or not (math.isfinite(lo) and math.isfinite(hi)):
        return
    f, roll_pitch, yaw = _columns(p, wrench)
    alpha, beta = airmode_fractions(f, roll_pitch, yaw, lo, hi, cap)
    c_lo, c_hi = -np.inf, cap  # airmode_collective_interval of the torque's thrusts
    for i in range(4):
        rest = alpha * roll_pitch[i] + beta * yaw[i]
        c_lo = max(c_lo, (lo - rest) / f[i])
        c_hi = min(c_hi, (hi - rest) / f[i])
    collective = min(max(wrench[0], c_lo), max(c_lo, c_hi))
    for i in range(4):
        rest = alpha * roll_pitch[i] + beta * yaw[i]
        forces[i] = min(max(f[i] * collective + rest, lo), hi)


@kernel_inline
def allocate(p, forces: np.ndarray, wrench: np.ndarray) -> None:
    """The wrench (4,) [F, tau_x, tau_y, tau_z] that rotor thrusts (4,) N produce, into
    ``wrench``: ``A T``."""
    for i in range(4):
        w = 0.0
        for j in range(4):
            w += p.allocation[i, j] * forces[j]
        wrench[i] = w
