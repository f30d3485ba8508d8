"""AP-ADRC: online adaptation of the PD gains Kp, Kd (Qiao et al. 2022, Eqs. 24-28).

**Reference implementation.** AdaptiveGains here is the slow, readable scalar form the
compiled kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``). :class:`AdaptiveGainConfig` is production configuration.

Why not the printed law
-----------------------
The paper's law (Eqs. 25-26) divides by the estimation error K~ = K - K^, which is singular
when the estimate is right and needs the unknown "ideal" gain K; its rewrite as an integral
(Eqs. 27-28) keeps the division. We implement instead a bounded, well-defined law in the
spirit of the paper's intent (raise the gains while the tracking error is large, return to
the designed values when it is small).

The law implemented
-------------------
With the observer-based errors e1 = v1 - z1 and e2 = v2 - z2, the natural frequency of the
design wn = sqrt(Kp0), an error scale e_s (units of the channel output) and a dead zone
delta::

    eps1 = dz(e1, delta) / e_s,      eps2 = dz(e2, wn delta) / (wn e_s)
    m^2  = 1 + eps1^2 + eps2^2                                     (normalisation)
    Kp'  = gamma_p Kp0 eps1^2 / m^2 - sigma_p (Kp - Kp0)
    Kd'  = gamma_d Kd0 eps2^2 / m^2 - sigma_d (Kd - Kd0)
    (Kp, Kd) projected onto [kp_min, kp_max] x [kd_min, kd_max]

where dz(e, delta) = sign(e) max(|e| - delta, 0). For small errors Kp' ~ gamma_p Kp0 e1^2 /
e_s^2, the low-frequency MIT-rule gradient of 1/2 e1^2 with respect to Kp (the sensitivity
of e1 to Kp is about -e1 / Kp for a stiff loop); it is the high-gain "lambda-tracking"
adaptation of Ilchmann & Ryan (1994) with its dead zone, plus sigma-modification
(Ioannou & Kokotovic 1983). Kd is driven by the rate error e2^2 rather than the sign-
indefinite e1 e2 (which averages to zero on an oscillating error and so adds no damping
when Kp has grown).

Scaling: the forcing is multiplied by the design gain K0 and the errors are normalised,
so gamma and sigma are rates in 1/s, independent of the magnitude of the gains: the same
gamma works for Kp0 = 25 and for the paper's Kp0 = 600-900.

Boundedness (Lyapunov argument): take W = 1/2 (K - K0)^2. The forcing
phi = eps^2 / m^2 lies in [0, 1), so W' = (K - K0)(gamma K0 phi - sigma (K - K0)) <= 0
whenever |K - K0| >= gamma K0 / sigma. Hence, even before projection, every solution stays
in (or enters and stays in) K0 <= K <= K0 (1 + gamma / sigma), and the gains never drop
below K0. Projection onto [K_min, K_max] (which must contain K0) is non-expansive and can
only shrink that set. Inside that set each gain moves by at most 2 gamma K0 per second
(forcing plus leakage), so the loop is a slowly-varying PD loop whose frozen-time
characteristic polynomial s^2 + Kd s + Kp is Hurwitz for every admissible pair (Kp, Kd > 0).
Keep sqrt(kp_max) below omega_o (with margin where b0 is uncertain), so the adapted loop
stays slower than its observer. The paper's own Lyapunov proof (Eqs. 29-35) is not
reproduced: this gives bounded gains and a frozen-time stable loop, not an asymptotic-
tracking proof (the paper's Eq. 35, V' = -eps kappa^2 <= 0, likewise shows only
stability, as its text concedes).

Discretisation: forward Euler at the channel sample time dt, then projection. Stability of
the leakage recursion needs sigma dt < 1 (checked).

References
----------
A. Ilchmann, E. P. Ryan, "Universal lambda-tracking for nonlinearly-perturbed systems in
the presence of noise", Automatica 30(2), 337-346, 1994.
P. Ioannou, P. Kokotovic, "Adaptive systems with reduced models", Springer, 1983
(sigma-modification).
"""

from __future__ import annotations

import math

from controllers.settings import AdaptiveGainConfig, check_adaptation

__all__ = ["AdaptiveGains"]


def _deadzone(e: float, delta: float) -> float:
    """sign(e) max(|e| - delta, 0)."""
    if e > delta:
        return e - delta
    if e < -delta:
        return e + delta
    return 0.0


class AdaptiveGains:
    """Bounded online adaptation of Kp, Kd (module docstring; Qiao et al. 2022, Eqs. 24-28).

    Parameters
    ----------
    config:
        Rates, leakage and bounds.
    kp0, kd0:
        Designed gains (1/s^2, 1/s): the initial values and the leakage targets; must lie
        inside the projection bounds, kp0 > 0.
    dt:
        Sample time, s.

    Attributes
    ----------
    kp, kd:
        Current gains, 1/s^2 and 1/s.
    """

    def __init__(self, config: AdaptiveGainConfig, *, kp0: float, kd0: float, dt: float) -> None:
        check_adaptation(config, kp0=kp0, kd0=kd0, dt=dt)
        self.config = config
        self.kp0 = float(kp0)
        self.kd0 = float(kd0)
        self.dt = float(dt)
        self._wn = math.sqrt(self.kp0)
        self.kp = self.kp0
        self.kd = self.kd0

    def reset(self) -> None:
        """Return to the designed gains."""
        self.kp = self.kp0
        self.kd = self.kd0

    def update(self, e1: float, e2: float) -> tuple[float, float]:
        """Advance one sample with the errors e1 = v1 - z1 (units) and e2 = v2 - z2
        (units/s); return the new (kp, kd)."""
        c = self.config
        eps1 = _deadzone(e1, c.e_deadzone) / c.e_scale
        eps2 = _deadzone(e2, self._wn * c.e_deadzone) / (self._wn * c.e_scale)
        eps1_sq = eps1 * eps1
        eps2_sq = eps2 * eps2
        m_sq = 1.0 + eps1_sq + eps2_sq
        dt = self.dt
        kp = self.kp + dt * (
            c.gamma_p * self.kp0 * eps1_sq / m_sq - c.sigma_p * (self.kp - self.kp0)
        )
        kd = self.kd + dt * (
            c.gamma_d * self.kd0 * eps2_sq / m_sq - c.sigma_d * (self.kd - self.kd0)
        )
        self.kp = min(max(kp, c.kp_min), c.kp_max)
        self.kd = min(max(kd, c.kd_min), c.kd_max)
        return self.kp, self.kd
