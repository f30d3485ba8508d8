"""RBF-ADRC: the 3-6-1 robust network of Qiao et al. 2022 (Eqs. 14-17) with an online law.

**Reference implementation.** RbfNetwork here is the slow, readable scalar form the
compiled kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``). :class:`RbfConfig`, :func:`initial_weights` and
:func:`load_weights` are shared with the kernel.

Structure (the paper's "RBFNN" is a tansig perceptron; tansig(k) = 2 / (1 + e^(-2k)) - 1
= tanh(k))::

    x        = [e1 / s1, e2 / s2, y1 / s3]              (Eq. 14, normalised inputs)
    h        = tanh(W_in x)                               (Eq. 15, W_in: (hidden, 3))
    O        = w_out . h                                  (Eq. 17, w_out: (hidden,))
    u_robust = S tanh(O)                                  (|u_robust| < S)

with e1 = v1 - z1, e2 = v2 - z2 and y1 the measured output; there are no biases, as in
the paper. ``u_robust`` is added to the LADRC control and is part of the control fed to the
observer, so the observer does not cancel it (it acts on the residual f - z3 the observer
has not yet caught up with).

Online law (the paper gives none; "the weights need training in the early stage")
-------------------------------------------------------------------------------
Gradient descent on 1/2 s^2 through the sign of the input gain (Slotine & Li 1991, ch. 8;
Lewis, Yesildirek & Liu 1996), where the training error is the filtered tracking error the
channel passes in, s = e1 + (Kd / Kp) e2 = u0 / Kp (units of e1): the plant's response to
u is y'' = ... + b0 u, so s' depends on u with the sign of b0, and the gradient of 1/2 s^2
with respect to a weight w is -sign(b0) s du/dw up to a positive factor. Per sample, using
the activations of the previous forward pass (the one whose output the error now shows)::

    g      = eta dt sign(b0) (s / s1) (1 - tanh(O)^2)
    w_out <- w_out + g h - eta dt lambda (w_out - w_out0)
    W_in  <- W_in + g (w_out * (1 - h^2)) x^T - eta dt lambda (W_in - W_in0)
    all weights clipped to [-B, B]

(eta = learning_rate in 1/s, lambda = leakage, B = weight_bound, W_in0 and w_out0 the
initial weights: seeded, or the warm start). The factor S is left out of the gradient so
the learning rate does not depend on the output scale.

Leakage towards the initial weights, not towards zero (sigma-modification about a nominal
value, Ioannou & Kokotovic 1983): this network has no biases, so W_in = 0 gives h = 0 and,
with w_out = 0, a zero gradient for every weight -- a dead network that can never learn
again. Leaking W_in to zero drives it there whenever the error is small for a while
(measured: eta = 1000 1/s, lambda = 0.01 zeroes the roll network of case 3 in the quiet
5 s before the step, so it then adds nothing). Pulled towards W_in0 instead, the hidden
layer keeps its seeded random features; w_out0 = 0 (no warm start) keeps "an idle network
adds nothing".

Boundedness: the output is bounded by S by construction; clipping keeps every weight in
[-B, B] (and the leakage pulls weights back to their initial values when the error carries
no information).

Initialisation is deterministic: W_in ~ U(-1, 1) from ``numpy.random.default_rng(seed)``,
w_out = 0, so an untrained network adds nothing and RBF-ADRC starts as LADRC. A warm
start loads W_in, w_out from a ``.npz`` file written by :meth:`RbfNetwork.save`.

References
----------
J.-J. E. Slotine, W. Li, "Applied Nonlinear Control", Prentice Hall, 1991.
P. Ioannou, P. Kokotovic, "Adaptive systems with reduced models", Springer, 1983
(sigma-modification).
F. L. Lewis, A. Yesildirek, K. Liu, "Multilayer neural-net robot controller with
guaranteed tracking performance", IEEE Trans. Neural Netw. 7(2), 388-399, 1996.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers.settings import N_INPUTS, RbfConfig, check_network, initial_weights
from controllers.settings.channels import _bounded_weights

__all__ = ["RbfNetwork"]


class RbfNetwork:
    """The 3-6-1 robust network with online training (module docstring; Qiao Eqs. 14-17).

    Parameters
    ----------
    config:
        Network size and learning parameters.
    dt:
        Sample time, s.
    b0:
        Nominal input gain of the channel; only its sign enters the training law.

    Attributes
    ----------
    output:
        Last u_robust, units of u.
    w_in, w_out:
        Current weights, (hidden, 3) and (hidden,).
    """

    def __init__(self, config: RbfConfig, *, dt: float, b0: float) -> None:
        check_network(config, dt=dt, b0=b0)
        self.config = config
        self.dt = float(dt)
        self._sign = math.copysign(1.0, b0)
        n = config.hidden
        w_in0, w_out0 = initial_weights(config)
        # One buffer holds every weight (W_in row by row, then w_out), so the leakage and
        # the clipping act on all of them in one operation each; w_in and w_out are views.
        self._weights0 = np.concatenate([w_in0.ravel(), w_out0])
        self._weights = self._weights0.copy()
        self.w_in = self._weights[: n * N_INPUTS].reshape(n, N_INPUTS)
        self.w_out = self._weights[n * N_INPUTS :]
        # Leakage towards the initial weights: w <- decay w + (1 - decay) w0 (module docstring).
        self._decay = 1.0 - config.learning_rate * self.dt * config.leakage
        self._pull = (1.0 - self._decay) * self._weights0
        self._rate = config.learning_rate * self.dt * self._sign  # eta dt sign(b0)
        self._inv_scale = 1.0 / np.asarray(config.input_scale, dtype=float)
        self._inv_s1 = float(self._inv_scale[0])
        self._x = np.zeros(N_INPUTS)
        self._h = np.zeros(n)
        self._hidden_grad = np.zeros(n)
        self._outer = np.zeros((n, N_INPUTS))
        self._t = 0.0
        self._primed = False
        self.output = 0.0

    @property
    def weight_norm(self) -> float:
        """Euclidean norm of all weights, sqrt(|W_in|_F^2 + |w_out|^2)."""
        return math.sqrt(float(np.vdot(self.w_in, self.w_in) + np.dot(self.w_out, self.w_out)))

    def reset(self) -> None:
        """Restore the initial weights (seeded, or from ``weights_file``) and clear the output."""
        self._weights[...] = self._weights0
        self._x[...] = 0.0
        self._h[...] = 0.0
        self._t = 0.0
        self._primed = False
        self.output = 0.0

    def update(self, e1: float, e2: float, y1: float, error: float) -> float:
        """Train on ``error`` with the previous activations, then evaluate the network.

        Parameters
        ----------
        e1, e2:
            v1 - z1 (units) and v2 - z2 (units/s).
        y1:
            Measured output, units.
        error:
            Training error s in units of e1 (the channel passes e1 + (Kd / Kp) e2).

        Returns
        -------
        float
            u_robust, units of u, |u_robust| < output_scale.
        """
        c = self.config
        if self._primed and c.learning_rate > 0.0:
            g = self._rate * error * self._inv_s1 * (1.0 - self._t * self._t)
            # Backpropagated factor uses the output weights before this step's change.
            np.multiply(self.w_out, 1.0 - self._h * self._h, out=self._hidden_grad)
            self._hidden_grad *= g
            np.multiply.outer(self._hidden_grad, self._x, out=self._outer)
            weights = self._weights
            if c.leakage > 0.0:
                weights *= self._decay
                weights += self._pull
            self._h *= g
            self.w_out += self._h
            self.w_in += self._outer
            np.minimum(weights, c.weight_bound, out=weights)
            np.maximum(weights, -c.weight_bound, out=weights)
        x = self._x
        np.multiply((e1, e2, y1), self._inv_scale, out=x)
        np.dot(self.w_in, x, out=self._h)
        np.tanh(self._h, out=self._h)
        self._t = math.tanh(float(np.dot(self.w_out, self._h)))
        self._primed = True
        self.output = c.output_scale * self._t
        return self.output

    def save(self, path: str | Path) -> None:
        """Write the current weights to ``path`` as ``.npz`` (arrays ``w_in``, ``w_out``);
        the file name is used exactly as given."""
        with open(path, "wb") as handle:
            np.savez(handle, w_in=self.w_in, w_out=self.w_out)

    def load(self, path: str | Path) -> None:
        """Replace the current weights by those in ``path`` (validated by
        :func:`load_weights`); :meth:`reset` still restores the configured initial weights."""
        w_in, w_out = _bounded_weights(path, self.config)
        self.w_in[...] = w_in
        self.w_out[...] = w_out
