"""The RBF-ADRC robust network, compiled (Qiao et al. 2022, Eqs. 14-17; online law of
``controllers.rbf``).

One network of H hidden units per attitude channel k (0 roll, 1 pitch, 2 yaw). ``nets`` is
the world's ``(P row, S row, H)`` (:func:`networks`): after the ``PARAMS`` record the
initial weights W0 and the leakage pull (1 - decay) W0, (3, 2, 4 H); after the ``STATE``
record the weights (3, 4 H: ``W_in`` row by row, then ``w_out``) and the activations h
(3, H), each network's part a slice (``controllers.kernel.layout``); the inputs x,
t = tanh(O) and the primed flag are the channel's state (``net_x``, ``net_t``,
``net_primed``).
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
    """sqrt(|W_in|_F^2 + |w_out|^2) of network ``k`` (``RbfNetwork.weight_norm``)."""
    w = network_weights(nets, k)
    total = 0.0
    for i in range(w.shape[0]):
        total += w[i] * w[i]
    return math.sqrt(total)


@kernel_inline
def network_reset(sc, nets: tuple, k: int) -> None:
    """Initial weights, cleared activations (``RbfNetwork.reset``); ``sc``: the channel's
    state."""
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
    (``RbfNetwork.update``). ``pc``, ``sc``: the channel's parameters and state."""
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
