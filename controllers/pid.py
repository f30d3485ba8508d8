"""A discrete PID channel: the classic baseline beside the ADRC channels.

**Reference implementation.** PidChannel here is the slow, readable scalar form the
compiled kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``). :class:`PidGains` is production configuration.

Same call pattern as ``controllers.channel.AdrcChannel`` (``reset``, ``update``, ``apply``,
``internal_names``, ``internals``), so the quadrotor cascade drives either without knowing
which it holds. At sample ``k`` (period ``dt``), with ``e = r - y``::

    u_k = clip(kp e_k + I_k + kd D_k, u_min, u_max)

* **Derivative on measurement** (no derivative kick on reference steps): the raw rate is
  the supplied ``ydot`` or the backward difference ``(y_k - y_{k-1}) / dt``, passed through
  a first-order low-pass with time constant ``derivative_tau`` discretised exactly for a
  held input, ``D_k = a D_{k-1} - (1 - a) ydot_k`` with ``a = exp(-dt / derivative_tau)``
  (``derivative_tau = 0`` means no filter). For white measurement noise of variance s^2
  the filtered finite difference has variance ``2 s^2 (1 - a)^2 / ((1 + a) dt^2)``.
* **Integrator** (forward Euler), ``I_{k+1} = I_k + ki e_k dt``, with **conditional
  integration** anti-windup (Astrom & Hagglund, Advanced PID Control, 2006, section 3.5):
  the increment is skipped when the output actually applied was limited *and* the error
  would drive the integral further in the limited direction. "Applied" is this channel's
  own clip or, if :meth:`apply` is called, what the downstream actuator really delivered
  (mixer saturation), so windup is also stopped by limits the channel cannot see.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.settings import PidGains, check_pid, derivative_pole

__all__ = ["SATURATION_TOL", "PidChannel"]

SATURATION_TOL = 1e-9
"""Relative gap between demanded and applied output below which the output counts as met."""


class PidChannel:
    """PID with filtered derivative on measurement and conditional-integration anti-windup.

    Parameters
    ----------
    dt:
        Sample time, s.
    kp, ki, kd, derivative_tau, u_min, u_max:
        See :class:`PidGains`.
    name:
        Channel name for messages, e.g. ``"z"``.
    """

    internal_names: tuple[str, ...] = ("error", "integral", "derivative", "u")
    """``e`` (units of y), ``I`` and ``kd D`` (units of u), and the returned ``u``."""

    def __init__(
        self,
        *,
        dt: float,
        kp: float,
        ki: float,
        kd: float,
        derivative_tau: float,
        u_min: float = -math.inf,
        u_max: float = math.inf,
        name: str = "",
    ) -> None:
        self.gains = PidGains(kp, ki, kd, derivative_tau, u_min, u_max)
        check_pid(self.gains, dt=dt, name=name)
        self.dt = float(dt)
        self.name = name
        self._a = derivative_pole(dt, derivative_tau)
        self.reset(0.0, 0.0)

    def reset(self, y0: float, reference0: float, ydot0: float = 0.0) -> None:
        """Zero the integrator; start the derivative filter at the measured rate ``ydot0``.

        ``y0`` is remembered for the first backward difference.
        """
        self._y_prev = float(y0)
        self._integral = 0.0
        self._derivative = -float(ydot0)
        self._error = float(reference0) - float(y0)
        self._demand = 0.0
        self._u = 0.0
        self._applied = 0.0
        self._pending = 0.0

    def update(
        self,
        reference: float,
        y: float,
        reference_rate: float = 0.0,
        reference_accel: float = 0.0,
        ydot: float | None = None,
    ) -> float:
        """Control output for this sample.

        Parameters
        ----------
        reference, y:
            Reference and measured output, units of y.
        reference_rate:
            Time derivative of the reference, units of y per s: the derivative term acts on
            ``reference_rate - ydot`` (derivative on measurement plus rate feed-forward, so a
            step in the reference gives no derivative kick).
        reference_accel:
            Second derivative of the reference, units of y per s^2, added to ``u`` as
            feed-forward (the plant is a double integrator in u).
        ydot:
            Measured rate of y, units of y per s; if omitted, the backward difference.

        Returns
        -------
        float
            ``u`` clipped to ``[u_min, u_max]``.
        """
        g = self.gains
        self._commit_integral()
        rate = (y - self._y_prev) / self.dt if ydot is None else ydot
        self._y_prev = y
        self._derivative = self._a * self._derivative - (1.0 - self._a) * rate
        error = reference - y
        self._error = error
        self._demand = (
            g.kp * error
            + self._integral
            + g.kd * (self._derivative + reference_rate)
            + reference_accel
        )
        self._u = min(max(self._demand, g.u_min), g.u_max)
        self._applied = self._u
        self._pending = g.ki * error * self.dt
        return self._u

    def apply(self, u_applied: float) -> None:
        """Record the output really delivered downstream this sample (for anti-windup)."""
        self._applied = float(u_applied)

    def internals(self) -> np.ndarray:
        """Values of :attr:`internal_names`, shape (4,)."""
        return np.array([self._error, self._integral, self.gains.kd * self._derivative, self._u])

    def _commit_integral(self) -> None:
        """Add last sample's integral increment unless the output was limited that way."""
        gap = self._demand - self._applied
        limited = abs(gap) > SATURATION_TOL * max(1.0, abs(self._demand))
        if not (limited and gap * self._pending > 0.0):
            self._integral += self._pending
        self._pending = 0.0
