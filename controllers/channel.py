"""One SISO ADRC channel: TD + LESO + PD law, optionally with adaptive gains and a network.

**Reference implementation.** AdrcChannel here is the slow, readable scalar form the
compiled kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``). :class:`AdrcGains` is production configuration.

Classic LADRC, AP-ADRC and RBF-ADRC of Qiao et al. 2022 (section 3) are one class with
optional parts:

============  =======================  ====================
form          ``adaptation``           ``network``
============  =======================  ====================
LADRC         None                     None
AP-ADRC       AdaptiveGainConfig       None
RBF-ADRC      optional                 RbfConfig
============  =======================  ====================

Per sample (:meth:`AdrcChannel.update`), for a plant y'' = f + b0 u:

1. LESO with the new measurement y and the control applied over the last interval
   (Eqs. 18-21) -> z1, z2, z3;
2. tracking differentiator on the reference (Eq. 13) -> v1, v2 (off: v1 = reference,
   v2 = 0);
3. errors e1 = v1 - z1, e2 = v2 - z2; adaptive gains (Eqs. 24-28) -> Kp, Kd;
4. network (Eqs. 14-17) trained on s = e1 + (Kd / Kp) e2 -> u_robust;
5. law (Eqs. 22-23): u = (Kp e1 + Kd e2 - z3) / b0 + u_robust, clipped to [u_min, u_max].

The control fed to the observer at the next sample is this u, unless :meth:`apply` reports
what was really applied after downstream saturation (e.g. the rotor limits in the mixer).
"""

from __future__ import annotations

import numpy as np

from controllers.adaptive import AdaptiveGains
from controllers.ladrc import LadrcLaw
from controllers.leso import LinearESO
from controllers.rbf import RbfNetwork
from controllers.settings import AdaptiveGainConfig, AdrcGains, RbfConfig, check_channel
from controllers.td import TrackingDifferentiator

__all__ = ["AdrcChannel"]

_BASE_NAMES = ("v1", "v2", "z1", "z2", "z3", "kp", "kd", "u", "u_applied")
_NETWORK_NAMES = ("u_robust", "w_norm")


class AdrcChannel:
    """A SISO LADRC / AP-ADRC / RBF-ADRC channel (module docstring).

    Parameters
    ----------
    gains:
        Channel parameters.
    dt:
        Sample time, s.
    adaptation:
        AP-ADRC gain adaptation; None keeps Kp, Kd fixed.
    network:
        RBF-ADRC robust network; None for none.
    name:
        Channel name (e.g. ``"x"``, ``"theta"``), used by callers to prefix
        :attr:`internal_names`.

    Attributes
    ----------
    internal_names:
        Names of :meth:`internals`: v1, v2 (reference, its rate), z1, z2, z3 (observer),
        kp, kd (current gains), u (channel output), u_applied (control fed to the
        observer next), and with a network u_robust, w_norm.

    Raises
    ------
    ValueError
        For an invalid ``dt`` or an unstable Euler observer (omega_o dt >= 2).
    """

    def __init__(
        self,
        gains: AdrcGains,
        *,
        dt: float,
        adaptation: AdaptiveGainConfig | None = None,
        network: RbfConfig | None = None,
        name: str = "",
    ) -> None:
        check_channel(gains, dt=dt, name=name)
        self.gains = gains
        self.dt = float(dt)
        self.name = name
        self._leso = LinearESO(dt, gains.b0, gains.omega_o, form=gains.observer)
        self._td = TrackingDifferentiator(dt, gains.r, gains.h0) if gains.td else None
        self._law = LadrcLaw(gains.b0, u_min=gains.u_min, u_max=gains.u_max)
        self._adaptive = (
            AdaptiveGains(adaptation, kp0=gains.kp, kd0=gains.kd, dt=dt)
            if adaptation is not None
            else None
        )
        self._network = RbfNetwork(network, dt=dt, b0=gains.b0) if network is not None else None
        self.internal_names = _BASE_NAMES + (_NETWORK_NAMES if network is not None else ())
        self.reset(0.0, 0.0)

    def reset(self, y0: float, reference0: float, ydot0: float = 0.0) -> None:
        """Return to the initial state at the sample of the next :meth:`update`.

        The TD starts at the measured output ``y0`` (so a distant reference is approached
        smoothly, not stepped), the LESO at (y0, ydot0, 0) with ``ydot0`` the measured rate
        (units/s; a vehicle already moving when a loop takes over); with the TD off v1 starts
        at ``reference0``. Gains return to their designed values, the network to its initial
        weights.
        """
        self._ydot0 = float(ydot0)
        self._leso.reset(y0, self._ydot0)
        if self._td is not None:
            self._td.reset(y0)
            self._v1, self._v2 = float(y0), 0.0
        else:
            self._v1, self._v2 = float(reference0), 0.0
        self._law.reset()
        if self._adaptive is not None:
            self._adaptive.reset()
        if self._network is not None:
            self._network.reset()
        self._kp, self._kd = self.gains.kp, self.gains.kd
        self._u = 0.0
        self._u_applied = 0.0
        self._u_robust = 0.0
        self._first = True

    def update(
        self,
        reference: float,
        y: float,
        reference_rate: float = 0.0,
        reference_accel: float = 0.0,
    ) -> float:
        """Compute the control for one sample.

        The first call after :meth:`reset` initialises the observer on ``y`` instead of
        predicting across an interval (reset and first update describe the same sample).

        Parameters
        ----------
        reference:
            Desired output at this sample, units.
        y:
            Measured output at this sample, units.
        reference_rate:
            Time derivative of the reference, units/s. Used as ``v2`` when the tracking
            differentiator is off (with the TD on, ``v2`` is the TD's own estimate, Eq. 13),
            so a ramp is tracked without the lag of a pure velocity-damping term.
        reference_accel:
            Second time derivative of the reference, units/s^2: acceleration feed-forward
            in the law when the TD is off (``controllers.ladrc.LadrcLaw``), else ignored.

        Returns
        -------
        float
            Control in [u_min, u_max], units of u.
        """
        if self._first:
            # No interval has elapsed since reset: initialise on this measurement instead of
            # predicting across a sample that did not happen.
            self._leso.reset(y, self._ydot0)
            self._first = False
            z1, z2, z3 = self._leso.z.tolist()
        else:
            z1, z2, z3 = self._leso.advance(y, self._u_applied)
        if self._td is not None:
            self._v1, self._v2 = self._td.update(reference)
            accel = 0.0
        else:
            self._v1, self._v2 = reference, reference_rate
            accel = reference_accel
        e1 = self._v1 - z1
        e2 = self._v2 - z2
        if self._adaptive is not None:
            self._kp, self._kd = self._adaptive.update(e1, e2)
        if self._network is not None:
            s = e1 + (self._kd / self._kp) * e2 if self._kp > 0.0 else e1
            self._u_robust = self._network.update(e1, e2, y, s)
        self._u = self._law.update(
            self._v1, self._v2, z1, z2, z3, self._kp, self._kd, self._u_robust, accel
        )
        self._u_applied = self._u
        return self._u

    def apply(self, u_applied: float) -> None:
        """Report the control really applied over the coming interval (after downstream
        saturation), units of u; the observer uses it at the next :meth:`update`. If never
        called, the channel's own output is assumed applied."""
        self._u_applied = float(u_applied)

    def internals(self) -> np.ndarray:
        """Current values of :attr:`internal_names`, shape (len(internal_names),)."""
        z1, z2, z3 = self._leso.z.tolist()
        values = [
            self._v1,
            self._v2,
            z1,
            z2,
            z3,
            self._kp,
            self._kd,
            self._u,
            self._u_applied,
        ]
        if self._network is not None:
            values += [self._u_robust, self._network.weight_norm]
        return np.array(values)
