"""The RBF-ADRC robust network, compiled: the 3-6-1 network of Qiao et al. 2022
(Eqs. 14-17) with an online training law.

Structure (the paper's "RBFNN" is a tansig perceptron, ``tansig(k) = tanh(k)``), no
biases::

    x        = [e1 / s1, e2 / s2, y1 / s3]      (Eq. 14, normalised inputs)
    h        = tanh(W_in x)                     (Eq. 15, W_in: (hidden, 3))
    O        = w_out . h                        (Eq. 17)
    u_robust = S tanh(O)                        (|u_robust| < S)

``u_robust`` is added to the LADRC control and is part of the control fed to the
observer, so the observer does not cancel it: it acts on the residual ``f - z3``.

Training (the paper gives none): gradient descent on 1/2 s^2 through the sign of the input
gain (Slotine & Li 1991, ch. 8; Lewis, Yesildirek & Liu 1996), s the filtered tracking
error ``e1 + (Kd / Kp) e2`` the channel passes in. ``y'' = ... + b0 u``, so s' depends on u
with the sign of b0. Per sample, with the activations of the previous forward pass (the
one whose output the error now shows)::

    g      = eta dt sign(b0) (s / s1) (1 - tanh(O)^2)
    w_out <- w_out + g h - eta dt lambda (w_out - w_out0)
    W_in  <- W_in + g (w_out * (1 - h^2)) x^T - eta dt lambda (W_in - W_in0)
    every weight clipped to [-B, B]

(eta = ``learning_rate`` 1/s, lambda = ``leakage``, B = ``weight_bound``; S is left out
of the gradient so the rate does not depend on the output scale). The leakage pulls
towards the initial weights, not towards zero (sigma-modification about a nominal value,
Ioannou & Kokotovic 1983): without biases, W_in = 0 gives h = 0 and, with w_out = 0, a zero
gradient for every weight, a network that can never learn again. The output is bounded
by S by construction, the weights by the clipping. The initial weights
(``controllers.settings.initial_weights``): W_in ~ U(-1, 1) from the seed and w_out = 0,
so an untrained network adds nothing, or a warm start from a ``.npz`` file.

Storage: one network of H hidden units per attitude channel k (0 roll, 1 pitch, 2 yaw).
``nets`` is the world's ``(P row, S row, H)`` (:func:`networks`): after the ``PARAMS``
record the initial weights W0 and the leakage pull (1 - decay) W0, (3, 2, 4 H); after the
``STATE`` record the weights (3, 4 H: ``W_in`` row by row, then ``w_out``) and the
activations h (3, H), each network's part a slice (``controllers.kernel.layout``); the
inputs x, t = tanh(O) and the primed flag are the channel's state (``net_x``, ``net_t``,
``net_primed``).

References: J.-J. E. Slotine, W. Li, "Applied Nonlinear Control", Prentice Hall, 1991;
F. L. Lewis, A. Yesildirek, K. Liu, IEEE Trans. Neural Netw. 7(2), 388-399, 1996; P.
Ioannou, P. Kokotovic, "Adaptive systems with reduced models", Springer, 1983.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.kernel.jit import kernel_inline, kernel_jit_internal
from controllers.kernel.layout import N_PARAMS, N_STATE

__all__ = [
    "network_hidden",
    "network_init",
    "network_reset",
    "network_update",
    "network_weights",
    "networks",
    "weight_norm",
]


@kernel_inline
def networks(p_row: np.ndarray, s_row: np.ndarray, hidden: int) -> tuple:
    """``nets`` of one world: its ``P`` and ``S`` rows and ``hidden`` (H)."""
    return p_row, s_row, hidden


@kernel_inline
def network_init(nets: tuple, k: int) -> tuple:
    """Network ``k``'s initial weights W0 (4 H) and leakage pull (1 - decay) W0 (4 H)."""
    p_row, _, hidden = nets
    start = N_PARAMS + 8 * hidden * k
    return p_row[start : start + 4 * hidden], p_row[start + 4 * hidden : start + 8 * hidden]


@kernel_inline
def network_weights(nets: tuple, k: int) -> np.ndarray:
    """Network ``k``'s weights (4 H, ordered as W0)."""
    _, s_row, hidden = nets
    start = N_STATE + 4 * hidden * k
    return s_row[start : start + 4 * hidden]


@kernel_inline
def network_hidden(nets: tuple, k: int) -> np.ndarray:
    """Network ``k``'s hidden activations h (H)."""
    _, s_row, hidden = nets
    start = N_STATE + 12 * hidden + hidden * k
    return s_row[start : start + hidden]


@kernel_inline
def weight_norm(nets: tuple, k: int) -> float:
    """sqrt(|W_in|_F^2 + |w_out|^2) of network ``k``."""
    w = network_weights(nets, k)
    total = 0.0
    for i in range(w.shape[0]):
        total += w[i] * w[i]
    return math.sqrt(total)


@kernel_inline
def network_reset(sc, nets: tuple, k: int) -> None:
    """Initial weights, cleared activations; ``sc``: the channel's state."""
    w0, _ = network_init(nets, k)
    w, h = network_weights(nets, k), network_hidden(nets, k)
    for i in range(w.shape[0]):
        w[i] = w0[i]
    for i in range(3):
        sc.net_x[i] = 0.0
    for j in range(h.shape[0]):
        h[j] = 0.0
    sc.net_t = 0.0
    sc.net_primed = 0.0


@kernel_jit_internal
def network_update(
    pc, sc, nets: tuple, k: int, e1: float, e2: float, y1: float, error: float
) -> float:
    """Train on ``error`` with the previous activations, then evaluate; returns u_robust
    (module docstring). ``pc``, ``sc``: the channel's parameters and state."""
    _, pull = network_init(nets, k)
    w, h = network_weights(nets, k), network_hidden(nets, k)
    hidden = h.shape[0]
    n_in = 3 * hidden
    x = sc.net_x
    net = pc.network
    if sc.net_primed > 0.0 and net.learning_rate > 0.0:
        t = sc.net_t
        g = pc.net_rate * error * pc.net_inv_scale[0] * (1.0 - t * t)
        leaks = net.leakage > 0.0
        decay = pc.net_decay
        bound = net.weight_bound
        for j in range(hidden):
            hj = h[j]
            w_out = w[n_in + j]
            grad = w_out * (1.0 - hj * hj) * g  # with w_out before this step's change
            if leaks:
                w_out = w_out * decay + pull[n_in + j]
            w_out = max(min(w_out + hj * g, bound), -bound)
            w[n_in + j] = w_out
            for i in range(3):
                wi = w[3 * j + i]
                if leaks:
                    wi = wi * decay + pull[3 * j + i]
                w[3 * j + i] = max(min(wi + grad * x[i], bound), -bound)
    x[0] = e1 * pc.net_inv_scale[0]
    x[1] = e2 * pc.net_inv_scale[1]
    x[2] = y1 * pc.net_inv_scale[2]
    out = 0.0
    for j in range(hidden):
        a = 0.0
        for i in range(3):
            a += w[3 * j + i] * x[i]
        hj = math.tanh(a)
        h[j] = hj
        out += w[n_in + j] * hj
    t = math.tanh(out)
    sc.net_t = t
    sc.net_primed = 1.0
    return net.output_scale * t
