"""The RBF-ADRC robust network (Qiao et al. 2022, Eqs. 14-17) and its online law: the
kernel's ``controllers.kernel.rbf`` on a roll channel packed from its settings."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from controllers.kernel.rbf import network_reset, weight_norm
from controllers.settings import AdrcGains, RbfConfig, initial_weights, load_weights
from tests.one_channel import ROLL, OneChannel

DT = 1e-3
CONFIG = RbfConfig(
    output_scale=3.0, learning_rate=5.0, weight_bound=4.0, input_scale=(0.1, 1.0, 2.0), seed=11
)
GAINS = AdrcGains(kp=25.0, kd=10.0, b0=1.0, omega_o=30.0, r=0.0, h0=0.0, td=False)


class Network:
    """The roll channel's network of a one-world kernel, input gain sign from ``b0``."""

    def __init__(self, config: RbfConfig, b0: float = 1.0) -> None:
        self.channel = OneChannel(dataclasses.replace(GAINS, b0=b0), DT, network=config)
        self.reset()

    @property
    def w_in(self) -> np.ndarray:
        return self.channel.weights()[0]

    @property
    def w_out(self) -> np.ndarray:
        return self.channel.weights()[1]

    def reset(self) -> None:
        network_reset(self.channel.s.ch[ROLL], self.channel.nets, 0)

    def update(self, e1: float, e2: float, y1: float, error: float) -> float:
        """Train on ``error`` with the previous activations, then u_robust for the inputs."""
        return self.channel.train(e1, e2, y1, error)

    @property
    def weight_norm(self) -> float:
        return weight_norm(self.channel.nets, 0)


def _reference_output(w_in: np.ndarray, w_out: np.ndarray, x: np.ndarray) -> float:
    """Second implementation of Eqs. 14-17: tansig(k) = 2 / (1 + exp(-2k)) - 1."""

    def tansig(k):
        return 2.0 / (1.0 + np.exp(-2.0 * k)) - 1.0

    return float(tansig(w_out @ tansig(w_in @ x)))


def test_untrained_network_adds_nothing_and_seed_fixes_weights() -> None:
    a, b = Network(CONFIG), Network(CONFIG)
    other = Network(dataclasses.replace(CONFIG, seed=12))
    assert a.update(0.3, -0.2, 1.0, 0.0) == 0.0
    np.testing.assert_array_equal(a.w_in, b.w_in)
    np.testing.assert_array_equal(a.w_in, np.random.default_rng(11).uniform(-1, 1, (6, 3)))
    assert not np.array_equal(a.w_in, other.w_in)
    assert a.w_in.shape == (6, 3) and a.w_out.shape == (6,)
    assert np.all(a.w_out == 0.0)


def test_output_matches_tansig_formula() -> None:
    net = Network(dataclasses.replace(CONFIG, learning_rate=0.0))
    rng = np.random.default_rng(0)
    net.w_out[...] = rng.uniform(-2, 2, 6)
    for e1, e2, y1 in rng.normal(size=(20, 3)):
        x = np.array([e1, e2, y1]) / np.array(CONFIG.input_scale)
        expected = CONFIG.output_scale * _reference_output(net.w_in, net.w_out, x)
        assert net.update(e1, e2, y1, 0.0) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    norm = np.sqrt(np.sum(net.w_in**2) + np.sum(net.w_out**2))
    assert net.weight_norm == pytest.approx(norm)


def _numeric_gradient(f, w: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """Central finite differences of the scalar function ``f`` at ``w``."""
    grad = np.zeros_like(w)
    for idx in np.ndindex(w.shape):
        plus, minus = w.copy(), w.copy()
        plus[idx] += eps
        minus[idx] -= eps
        grad[idx] = (f(plus) - f(minus)) / (2 * eps)
    return grad


@pytest.mark.parametrize("b0", [2.0, -0.5])
def test_update_is_gradient_step_on_filtered_error(b0: float) -> None:
    # Delta w = eta dt sign(b0) (s / s1) d tanh(O)/dw at the previous inputs; the gradient is
    # checked against central finite differences of the reference forward pass.
    config = dataclasses.replace(CONFIG, learning_rate=1e-3, leakage=0.0)
    net = Network(config, b0=b0)
    rng = np.random.default_rng(5)
    net.w_out[...] = rng.uniform(-1, 1, 6)
    e1, e2, y1, s = 0.05, -0.3, 1.2, 0.08
    net.update(e1, e2, y1, 0.0)
    x = np.array([e1, e2, y1]) / np.array(config.input_scale)
    w_in, w_out = net.w_in.copy(), net.w_out.copy()
    net.update(0.0, 0.0, 0.0, s)
    step = config.learning_rate * DT * np.sign(b0) * s / config.input_scale[0]
    grad_in = _numeric_gradient(lambda w: _reference_output(w, w_out, x), w_in)
    grad_out = _numeric_gradient(lambda w: _reference_output(w_in, w, x), w_out)
    np.testing.assert_allclose(net.w_in - w_in, step * grad_in, rtol=1e-5, atol=1e-14)
    np.testing.assert_allclose(net.w_out - w_out, step * grad_out, rtol=1e-5, atol=1e-14)
    assert np.max(np.abs(net.w_out - w_out)) > 0, "premise: the weights moved"


def test_leakage_pulls_towards_the_initial_weights() -> None:
    """With no error to train on, each weight moves to W0 by the factor 1 - eta dt lambda
    per sample (sigma-modification about the initial weights, not about zero)."""
    config = dataclasses.replace(CONFIG, learning_rate=100.0, leakage=0.5)
    net = Network(config)
    initial = net.w_in.copy()
    net.w_in[...] = 2.0
    net.update(0.1, 0.2, 0.3, 0.0)  # primes the activations, no training yet
    for _ in range(10):
        net.update(0.1, 0.2, 0.3, 0.0)
    decay = (1.0 - config.learning_rate * DT * config.leakage) ** 10
    np.testing.assert_allclose(net.w_in, initial + (2.0 - initial) * decay, rtol=1e-12)


def test_weights_and_output_bounded_under_60_s_of_white_noise() -> None:
    rng = np.random.default_rng(2)
    config = dataclasses.replace(CONFIG, learning_rate=200.0, leakage=0.01)
    net = Network(config)
    signals = rng.normal(scale=[0.5, 5.0, 3.0, 0.5], size=(60_000, 4))
    peak_output = peak_weight = 0.0
    for e1, e2, y1, s in signals:
        peak_output = max(peak_output, abs(net.update(e1, e2, y1, s)))
        peak_weight = max(peak_weight, np.max(np.abs(net.w_in)), np.max(np.abs(net.w_out)))
    assert peak_output < config.output_scale
    assert peak_weight <= config.weight_bound
    assert peak_weight == config.weight_bound, "premise: clipping was exercised"
    assert np.all(np.isfinite(net.w_in)) and np.isfinite(net.weight_norm)


def test_reset_restores_initial_weights() -> None:
    net = Network(CONFIG)
    initial = net.w_in.copy()
    for k in range(100):
        net.update(0.1, 0.0, 0.0, 0.1 * k)
    assert not np.array_equal(net.w_in, initial), "premise: training changed the weights"
    net.channel.reset(0.0)
    np.testing.assert_array_equal(net.w_in, initial)
    np.testing.assert_array_equal(net.w_out, 0.0)
    assert net.update(0.3, -0.2, 1.0, 0.0) == 0.0


def test_a_weights_file_is_the_warm_start(tmp_path: Path) -> None:
    trained = Network(CONFIG)
    for k in range(500):
        trained.update(0.1 * np.sin(0.01 * k), 0.2, 0.5, 0.1)
    assert np.any(trained.w_out != 0.0), "premise: trained weights are not the defaults"
    path = tmp_path / "weights.npz"
    np.savez(path, w_in=trained.w_in, w_out=trained.w_out)
    warm = Network(dataclasses.replace(CONFIG, weights_file=str(path), seed=99))
    np.testing.assert_array_equal(warm.w_in, trained.w_in)
    np.testing.assert_array_equal(warm.w_out, trained.w_out)
    for _ in range(50):
        warm.update(0.1, 0.2, 0.3, 0.1)
    warm.channel.reset(0.0)
    np.testing.assert_array_equal(warm.w_in, trained.w_in)


def test_corrupt_weights_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "broken.npz"
    path.write_bytes(b"not a zip archive")
    with pytest.raises(ValueError, match=r"broken\.npz.*w_in of shape \(6, 3\)"):
        initial_weights(dataclasses.replace(CONFIG, weights_file=str(path)))


def test_misshaped_weights_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "wrong.npz"
    np.savez(path, w_in=np.zeros((5, 3)), w_out=np.zeros(5))
    with pytest.raises(ValueError, match=r"wrong\.npz.*\(5, 3\).*expected.*\(6, 3\).*\(6,\)"):
        initial_weights(dataclasses.replace(CONFIG, weights_file=str(path)))
    np.savez(path, w_in=np.zeros((6, 3)))
    with pytest.raises(ValueError, match=r"wrong\.npz: missing \['w_out'\]"):
        load_weights(path, 6)
    np.savez(path, w_in=np.full((6, 3), 100.0), w_out=np.zeros(6))
    with pytest.raises(ValueError, match="weight_bound"):
        initial_weights(dataclasses.replace(CONFIG, weights_file=str(path)))
    with pytest.raises(ValueError, match="does not exist"):
        load_weights(tmp_path / "missing.npz", 6)


@pytest.mark.parametrize(
    "changes",
    [{"hidden": 0}, {"output_scale": 0.0}, {"learning_rate": -1.0}, {"input_scale": (1.0, 1.0)}],
)
def test_config_rejects_invalid_values(changes: dict) -> None:
    with pytest.raises(ValueError):
        dataclasses.replace(CONFIG, **changes)
