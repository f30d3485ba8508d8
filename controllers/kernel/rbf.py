"""The RBF-ADRC robust network, compiled (Qiao et al. 2022, Eqs. 14-17; online law of
``controllers.rbf``).

One network of H hidden units per attitude channel k (0 roll, 1 pitch, 2 yaw) lives in the
world's rows: parameters at ``P_NETWORKS + 8 H k`` (initial weights W0, then the leakage
pull (1 - decay) W0; weights are W_in row by row, then w_out) and state at
``S_NETWORKS + (5 H + 5) k`` (weights, x, h, t = tanh(O), primed).
"""

from __future__ import annotations

import math

import numpy as np

from controllers.kernel.jit import kernel_inline, kernel_jit_internal
from controllers.kernel.layout import (
    P_NETWORKS,
    PC_NET_BOUND,
    PC_NET_DECAY,
    PC_NET_INV_SCALE,
    PC_NET_LEAKAGE,
    PC_NET_LEARNING_RATE,
    PC_NET_RATE,
    PC_NET_SCALE,
    S_NETWORKS,
)

__all__ = ["network_reset", "network_update", "weight_norm"]


@kernel_inline
def _offsets(k: int, hidden: int) -> tuple:
    """(P, S) first columns of network ``k``."""
    return P_NETWORKS + 8 * hidden * k, S_NETWORKS + (5 * hidden + 5) * k


@kernel_inline
def weight_norm(s: np.ndarray, k: int, hidden: int) -> float:
    """sqrt(|W_in|_F^2 + |w_out|^2) of network ``k`` (``RbfNetwork.weight_norm``)."""
    _, sn = _offsets(k, hidden)
    total = 0.0
    for i in range(4 * hidden):
        total += s[sn + i] * s[sn + i]
    return math.sqrt(total)


@kernel_inline
def network_reset(p: np.ndarray, s: np.ndarray, k: int, hidden: int) -> None:
    """Initial weights, cleared activations (``RbfNetwork.reset``)."""
    pn, sn = _offsets(k, hidden)
    for i in range(4 * hidden):
        s[sn + i] = p[pn + i]
    for i in range(4 * hidden, 5 * hidden + 5):
        s[sn + i] = 0.0


@kernel_jit_internal
def network_update(
    p: np.ndarray,
    s: np.ndarray,
    pc: int,
    k: int,
    hidden: int,
    e1: float,
    e2: float,
    y1: float,
    error: float,
) -> float:
    """Train on ``error`` with the previous activations, then evaluate; returns u_robust
    (``RbfNetwork.update``). ``pc``: first ``P`` column of the channel's block."""
    pn, sn = _offsets(k, hidden)
    n_in = 3 * hidden
    sx = sn + 4 * hidden  # x (3,)
    sh = sx + 3  # h (H,)
    st = sh + hidden  # t
    primed = s[st + 1] > 0.0
    if primed and p[pc + PC_NET_LEARNING_RATE] > 0.0:
        t = s[st]
        g = p[pc + PC_NET_RATE] * error * p[pc + PC_NET_INV_SCALE] * (1.0 - t * t)
        leaks = p[pc + PC_NET_LEAKAGE] > 0.0
        decay = p[pc + PC_NET_DECAY]
        bound = p[pc + PC_NET_BOUND]
        pull = pn + 4 * hidden
        for j in range(hidden):
            h = s[sh + j]
            w_out = s[sn + n_in + j]
            grad = w_out * (1.0 - h * h) * g  # with w_out before this step's change
            if leaks:
                w_out = w_out * decay + p[pull + n_in + j]
            w_out = max(min(w_out + h * g, bound), -bound)
            s[sn + n_in + j] = w_out
            for i in range(3):
                w = s[sn + 3 * j + i]
                if leaks:
                    w = w * decay + p[pull + 3 * j + i]
                s[sn + 3 * j + i] = max(min(w + grad * s[sx + i], bound), -bound)
    s[sx] = e1 * p[pc + PC_NET_INV_SCALE]
    s[sx + 1] = e2 * p[pc + PC_NET_INV_SCALE + 1]
    s[sx + 2] = y1 * p[pc + PC_NET_INV_SCALE + 2]
    out = 0.0
    for j in range(hidden):
        a = 0.0
        for i in range(3):
            a += s[sn + 3 * j + i] * s[sx + i]
        h = math.tanh(a)
        s[sh + j] = h
        out += s[sn + n_in + j] * h
    t = math.tanh(out)
    s[st] = t
    s[st + 1] = 1.0
    return p[pc + PC_NET_SCALE] * t
