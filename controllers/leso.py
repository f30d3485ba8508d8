"""Third-order linear extended state observer (LESO) for y'' = f + b0 u.

**Reference implementation.** LinearESO here is the slow, readable scalar form the compiled
kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``). :func:`observer_gains` is shared with the kernel.

The total disturbance f (everything in y'' that is not ``b0 u``: model error, coupling,
external forces) is treated as a third state and estimated together with y and y'
(Qiao et al. 2022, Eqs. 18-21). Bandwidth parameterisation (Gao 2003): all observer poles
at one place, -omega_o in continuous time, so the user tunes a single number.

Two discrete forms are offered:

``"zoh"`` (reference)
    Zero-order-hold "current" observer (Miklosovic, Radke & Gao 2006; Herbst 2013). The
    plant model x = (y, y', f), x' = A x + B u is discretised exactly for a held input::

        Phi = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]],   Gamma = b0 [T^2/2, T, 0]

    and each sample predicts, then corrects with the newest measurement::

        zbar = Phi z + Gamma u_prev                         (predict)
        z    = zbar + L (y - zbar_1)                        (correct)
        L    = [1 - q^3, (3 / (2T)) (1 - q)^2 (1 + q), (1 - q)^3 / T^2],  q = exp(-omega_o T)

    The estimation error obeys e <- (I - L C) Phi e, whose three eigenvalues all equal
    q = exp(-omega_o T): the discrete image of the continuous triple pole at -omega_o, for
    every omega_o T > 0 (unconditionally stable, exact for piecewise-constant f).

``"euler"``
    Forward Euler of the continuous observer (the discrete ESO form of Han 2009), with
    e = y - z1 taken at the newest sample and gains
    beta = [3 omega_o, 3 omega_o^2, omega_o^3] (Qiao Eq. 20)::

        z1 <- z1 + T (z2 + beta1 e)
        z2 <- z2 + T (z3 + beta2 e + b0 u_prev)
        z3 <- z3 + T beta3 e

    Its homogeneous matrix I + T (A - beta C) has the triple eigenvalue 1 - omega_o T
    (a Jordan block), so it is stable only for **0 < omega_o T < 2**. Its poles approximate
    exp(-omega_o T) only for omega_o T << 1 (at omega_o T = 0.1 the pole 0.9 stands for
    0.905, an effective bandwidth 5 % high); above 1 the error alternates in sign, and near 2
    it decays slowly after a large transient growth.

References
----------
J. Han, "From PID to active disturbance rejection control", IEEE Trans. Ind. Electron.
56(3), 900-906, 2009.
Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proc. ACC 2003.
R. Miklosovic, A. Radke, Z. Gao, "Discrete implementation and generalization of the
extended state observer", Proc. ACC 2006.
G. Herbst, "A simulative study on active disturbance rejection control (ADRC) as a control
tool for practitioners", Electronics 2(3), 246-279, 2013.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.settings import EULER_STABILITY_LIMIT, OBSERVER_FORMS, observer_gains

__all__ = ["LinearESO"]


class LinearESO:
    """Third-order LESO for ``y'' = f + b0 u`` (Qiao et al. 2022, Eqs. 18-21).

    Parameters
    ----------
    dt:
        Sample time T, s.
    b0:
        Nominal input gain, (units/s^2) per unit of u. Non-zero.
    omega_o:
        Observer bandwidth, rad/s, > 0.
    form:
        ``"zoh"`` (default, discrete-exact current observer) or ``"euler"``; see the module
        docstring for the equations and the Euler stability limit omega_o T < 2.

    Attributes
    ----------
    gains:
        (3,) observer gains. ``"zoh"``: the discrete L (1, 1/s, 1/s^2). ``"euler"``: the
        continuous beta = [3 w, 3 w^2, w^3] (1/s, 1/s^2, 1/s^3).
    z:
        (3,) read-only view of the estimate (z1 ~ y, z2 ~ y', z3 ~ f), overwritten in place
        by every :meth:`update`; copy it to keep a value.
    stable:
        Whether the discrete observer is asymptotically stable (always for ``"zoh"``,
        ``omega_o * dt < 2`` for ``"euler"``).
    """

    def __init__(self, dt: float, b0: float, omega_o: float, form: str = "zoh") -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"LinearESO: dt must be > 0 s, got {dt}")
        if not (math.isfinite(b0) and b0 != 0.0):
            raise ValueError(f"LinearESO: b0 must be finite and non-zero, got {b0}")
        if not (math.isfinite(omega_o) and omega_o > 0.0):
            raise ValueError(f"LinearESO: omega_o must be > 0 rad/s, got {omega_o}")
        if form not in OBSERVER_FORMS:
            raise ValueError(f"LinearESO: form must be one of {OBSERVER_FORMS}, got {form!r}")
        self.dt = float(dt)
        self.b0 = float(b0)
        self.omega_o = float(omega_o)
        self.form = form
        T = self.dt
        gains = observer_gains(T, self.omega_o, form)
        self.stable = form == "zoh" or self.omega_o * T < EULER_STABILITY_LIMIT
        self.gains = np.array(gains)
        self.gains.flags.writeable = False
        self._l1, self._l2, self._l3 = gains
        self._half_t2 = 0.5 * T * T
        self._b0_t = self.b0 * T
        self._b0_half_t2 = self.b0 * self._half_t2
        self._buffer = np.zeros(3)
        self.z = self._buffer.view()
        self.z.flags.writeable = False
        self._z1 = self._z2 = self._z3 = 0.0

    def reset(self, y0: float = 0.0, ydot0: float = 0.0, f0: float = 0.0) -> None:
        """Set the estimate to (y0, ydot0, f0); starting at the first measurement avoids the
        peaking an estimate far from y would cause."""
        self._z1, self._z2, self._z3 = float(y0), float(ydot0), float(f0)
        self._store()

    def update(self, y: float, u: float) -> np.ndarray:
        """Advance one sample (:meth:`advance`) and return the estimate as an array.

        Parameters
        ----------
        y:
            Output measured at the new sample, units.
        u:
            Control actually applied over the previous sample interval (after saturation,
            including any robust term), units of u.

        Returns
        -------
        numpy.ndarray
            (3,) read-only view :attr:`z` = (z1 ~ y, z2 ~ y', z3 ~ f).
        """
        self.advance(y, u)
        return self.z

    def advance(self, y: float, u: float) -> tuple[float, float, float]:
        """Advance one sample like :meth:`update`, returning (z1, z2, z3) as Python floats
        (the per-sample path of a channel, free of array indexing)."""
        z1, z2, z3, T = self._z1, self._z2, self._z3, self.dt
        if self.form == "zoh":
            p1 = z1 + T * z2 + self._half_t2 * z3 + self._b0_half_t2 * u
            p2 = z2 + T * z3 + self._b0_t * u
            e = y - p1
            self._z1 = p1 + self._l1 * e
            self._z2 = p2 + self._l2 * e
            self._z3 = z3 + self._l3 * e
        else:
            e = y - z1
            self._z1 = z1 + T * (z2 + self._l1 * e)
            self._z2 = z2 + T * (z3 + self._l2 * e) + self._b0_t * u
            self._z3 = z3 + T * self._l3 * e
        self._store()
        return self._z1, self._z2, self._z3

    def _store(self) -> None:
        buffer = self._buffer
        buffer[0] = self._z1
        buffer[1] = self._z2
        buffer[2] = self._z3
