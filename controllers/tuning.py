"""Bandwidth tuning: two numbers (wc, wo) instead of four gains (Gao 2003).

With a perfect observer the LADRC loop is s^2 + Kd s + Kp; Kp = wc^2, Kd = 2 wc put both
poles at -wc (critically damped, closed-loop bandwidth about wc). The observer's triple pole
at -wo should be several times faster so its estimation lag barely disturbs the loop: the
usual rule of thumb is **wo = 3 to 10 wc** (Gao 2003; Herbst 2013, section 4). Below about
3 wc the observer lag erodes the phase margin (most with b0 smaller than the true b);
above 10 wc the gain only amplifies measurement noise (z3 noise grows like wo^3) and, for
the Euler observer, approaches its limit wo dt < 2.

References
----------
Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proc. ACC 2003.
G. Herbst, Electronics 2(3), 246-279, 2013.
"""

from __future__ import annotations

import math

from controllers.settings import AdrcGains

__all__ = ["bandwidth_gains"]


def bandwidth_gains(
    omega_c: float,
    omega_o: float,
    b0: float,
    *,
    r: float | None = None,
    h0: float | None = None,
    u_min: float = -math.inf,
    u_max: float = math.inf,
    observer: str = "zoh",
) -> AdrcGains:
    """Channel gains from the controller bandwidth wc and the observer bandwidth wo.

    Parameters
    ----------
    omega_c:
        Closed-loop (controller) bandwidth wc, rad/s, > 0: Kp = wc^2, Kd = 2 wc.
    omega_o:
        Observer bandwidth wo, rad/s, > 0; 3 to 10 times wc is the usual choice.
    b0:
        Nominal input gain, (units/s^2) per unit of u.
    r, h0:
        Tracking differentiator speed factor (units/s^2) and filter factor (s); give both
        to switch the TD on, neither to leave it off (then r = h0 = 0 are stored).
    u_min, u_max:
        Output limits, units of u.
    observer:
        LESO form, ``"zoh"`` or ``"euler"``.

    Returns
    -------
    AdrcGains
    """
    if not (math.isfinite(omega_c) and omega_c > 0.0):
        raise ValueError(f"bandwidth_gains: omega_c must be > 0 rad/s, got {omega_c}")
    if (r is None) != (h0 is None):
        raise ValueError("bandwidth_gains: give both r and h0 (TD on) or neither (TD off)")
    td = r is not None
    return AdrcGains(
        kp=omega_c**2,
        kd=2.0 * omega_c,
        b0=b0,
        omega_o=omega_o,
        r=r if r is not None else 0.0,
        h0=h0 if h0 is not None else 0.0,
        u_min=u_min,
        u_max=u_max,
        td=td,
        observer=observer,
    )
