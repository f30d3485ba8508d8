"""Settings of one SISO channel: ADRC gains (Qiao et al. 2022, Table 2), AP-ADRC adaptation
(Eqs. 24-28), the RBF network (Eqs. 14-17) and PID gains, with their validation, and the
numbers derived from them once (observer gains, derivative pole, initial weights)."""

from __future__ import annotations

import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controllers.settings.finite import check_finite

__all__ = [
    "EULER_STABILITY_LIMIT",
    "N_INPUTS",
    "OBSERVER_FORMS",
    "AdaptiveGainConfig",
    "AdrcGains",
    "PidGains",
    "RbfConfig",
    "check_adaptation",
    "check_channel",
    "check_network",
    "check_pid",
    "derivative_pole",
    "initial_weights",
    "load_weights",
    "observer_gains",
]

OBSERVER_FORMS = ("zoh", "euler")
"""Discrete LESO forms (``controllers.kernel.blocks.leso_step``): ``zoh``, ``euler``."""


EULER_STABILITY_LIMIT = 2.0
"""The forward-Euler observer is stable only for omega_o * T below this value."""


def observer_gains(dt: float, omega_o: float, form: str) -> tuple[float, float, float]:
    """The three observer gains of the ``form`` LESO (Qiao et al. 2022, Eqs. 19-20).

    ``"zoh"``: the discrete L (1, 1/s, 1/s^2) placing all poles at ``exp(-omega_o dt)``;
    ``"euler"``: the continuous beta = [3 w, 3 w^2, w^3] (1/s, 1/s^2, 1/s^3). The one
    definition, packed once for the compiled kernel (``controllers.kernel.pack``).
    """
    if form == "zoh":
        q = math.exp(-omega_o * dt)
        return (
            1.0 - q**3,
            1.5 / dt * (1.0 - q) ** 2 * (1.0 + q),
            (1.0 - q) ** 3 / dt**2,
        )
    w = omega_o
    return (3.0 * w, 3.0 * w**2, w**3)


@dataclass(frozen=True)
class AdrcGains:
    """Parameters of one ADRC channel (Qiao et al. 2022, Table 2 columns and limits)."""

    kp: float
    """1/s^2, proportional gain (Kp = wc^2 for a double pole at -wc), >= 0."""
    kd: float
    """1/s, derivative gain (Kd = 2 wc), >= 0."""
    b0: float
    """(units/s^2) per unit of u, nominal input gain; non-zero."""
    omega_o: float
    """rad/s, observer bandwidth, > 0."""
    r: float
    """units/s^2, TD speed factor (acceleration bound); > 0 when ``td`` is on."""
    h0: float
    """s, TD filter factor; > 0 when ``td`` is on."""
    u_min: float = -math.inf
    """Units of u, lower output limit."""
    u_max: float = math.inf
    """Units of u, upper output limit (> u_min)."""
    td: bool = True
    """Tracking differentiator on; off means v1 = reference and v2 = 0."""
    observer: str = "zoh"
    """Discrete LESO form, ``"zoh"`` or ``"euler"`` (:data:`OBSERVER_FORMS`)."""

    def __post_init__(self) -> None:
        for label in ("kp", "kd"):
            value = getattr(self, label)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"AdrcGains: {label} must be >= 0, got {value}")
        if not (math.isfinite(self.b0) and self.b0 != 0.0):
            raise ValueError(f"AdrcGains: b0 must be finite and non-zero, got {self.b0}")
        if not (math.isfinite(self.omega_o) and self.omega_o > 0.0):
            raise ValueError(f"AdrcGains: omega_o must be > 0 rad/s, got {self.omega_o}")
        if self.td:
            for label in ("r", "h0"):
                value = getattr(self, label)
                if not (math.isfinite(value) and value > 0.0):
                    raise ValueError(
                        f"AdrcGains: {label} must be > 0 with the tracking differentiator on "
                        f"(td=True), got {value}"
                    )
        if not self.u_min < self.u_max:
            raise ValueError(f"AdrcGains: need u_min < u_max, got [{self.u_min}, {self.u_max}]")
        if self.observer not in OBSERVER_FORMS:
            raise ValueError(
                f"AdrcGains: observer must be one of {OBSERVER_FORMS}, got {self.observer!r}"
            )
        check_finite(self, unused=() if self.td else ("r", "h0"))


def check_channel(gains: AdrcGains, *, dt: float, name: str = "") -> None:
    """Raise ``ValueError`` for an invalid ``dt`` (s) or an unstable Euler observer
    (omega_o dt >= 2) of the channel ``name``."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"ADRC channel {name!r}: dt must be > 0 s, got {dt}")
    if gains.observer == "euler" and gains.omega_o * dt >= EULER_STABILITY_LIMIT:
        raise ValueError(
            f"ADRC channel {name!r}: Euler observer unstable, omega_o * dt = "
            f"{gains.omega_o} * {dt} = {gains.omega_o * dt:g} >= {EULER_STABILITY_LIMIT}; "
            f'use observer="zoh" or a smaller dt'
        )


@dataclass(frozen=True)
class AdaptiveGainConfig:
    """Rates, leakage and bounds of the AP-ADRC gain adaptation (module docstring).

    The initial values Kp0, Kd0 are the channel's designed kp, kd.
    """

    gamma_p: float
    """1/s, learning rate of Kp (the forcing raises Kp by at most gamma_p Kp0 per second)."""
    gamma_d: float
    """1/s, learning rate of Kd, >= 0."""
    sigma_p: float
    """1/s, leakage of Kp towards Kp0, >= 0 (sigma_p dt < 1)."""
    sigma_d: float
    """1/s, leakage of Kd towards Kd0, >= 0 (sigma_d dt < 1)."""
    kp_min: float
    """1/s^2, lower projection bound of Kp, > 0, <= Kp0."""
    kp_max: float
    """1/s^2, upper projection bound of Kp, >= Kp0."""
    kd_min: float
    """1/s, lower projection bound of Kd, >= 0, <= Kd0."""
    kd_max: float
    """1/s, upper projection bound of Kd, >= Kd0."""
    e_deadzone: float = 0.0
    """Units of the channel output; |e1| below it (|e2| below wn times it) adapts nothing."""
    e_scale: float = 1.0
    """Units of the channel output; the error at which adaptation runs at half its peak rate."""

    def __post_init__(self) -> None:
        for label in ("gamma_p", "gamma_d", "sigma_p", "sigma_d", "kd_min", "e_deadzone"):
            value = getattr(self, label)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"AdaptiveGainConfig: {label} must be >= 0, got {value}")
        for label in ("kp_min", "e_scale"):
            value = getattr(self, label)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"AdaptiveGainConfig: {label} must be > 0, got {value}")
        if not (self.kp_min <= self.kp_max and math.isfinite(self.kp_max)):
            raise ValueError(
                f"AdaptiveGainConfig: need kp_min <= kp_max < inf, "
                f"got [{self.kp_min}, {self.kp_max}]"
            )
        if not (self.kd_min <= self.kd_max and math.isfinite(self.kd_max)):
            raise ValueError(
                f"AdaptiveGainConfig: need kd_min <= kd_max < inf, "
                f"got [{self.kd_min}, {self.kd_max}]"
            )
        check_finite(self)


def check_adaptation(config: AdaptiveGainConfig, *, kp0: float, kd0: float, dt: float) -> None:
    """Raise ``ValueError`` unless ``config`` can adapt gains designed at (kp0, kd0) at the
    sample time ``dt`` (designed gains inside the projection bounds, stable leakage)."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"adaptation: dt must be > 0 s, got {dt}")
    if not config.kp_min <= kp0 <= config.kp_max:
        raise ValueError(
            f"adaptation: kp0 = {kp0} outside [kp_min, kp_max] = [{config.kp_min}, {config.kp_max}]"
        )
    if not config.kd_min <= kd0 <= config.kd_max:
        raise ValueError(
            f"adaptation: kd0 = {kd0} outside [kd_min, kd_max] = [{config.kd_min}, {config.kd_max}]"
        )
    for label in ("sigma_p", "sigma_d"):
        if getattr(config, label) * dt >= 1.0:
            raise ValueError(
                f"adaptation: {label} * dt = {getattr(config, label) * dt:g} must be < 1 "
                f"(leakage recursion unstable); lower {label} or dt"
            )


N_INPUTS = 3
"""Inputs of the network: e1, e2, y1 (Qiao et al. 2022, Eq. 14)."""


@dataclass(frozen=True)
class RbfConfig:
    """Size, output scale and online-learning parameters of the robust network."""

    hidden: int = 6
    """Number of hidden tansig units (the paper: 6)."""
    output_scale: float = 1.0
    """S, units of u; |u_robust| < S."""
    learning_rate: float = 1.0
    """eta, 1/s; 0 freezes the weights."""
    weight_bound: float = 10.0
    """B, every weight is clipped to [-B, B]."""
    leakage: float = 0.0
    """lambda, >= 0; the weights decay towards their initial values at eta lambda (1/s)."""
    input_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """(s1, s2, s3): typical sizes of e1 (units), e2 (units/s), y1 (units)."""
    seed: int = 0
    """Seed of ``numpy.random.default_rng`` for the initial input weights."""
    weights_file: str | None = None
    """Optional ``.npz`` warm start (arrays ``w_in``, ``w_out``); overrides the seed."""

    def __post_init__(self) -> None:
        if not (isinstance(self.hidden, int) and self.hidden >= 1):
            raise ValueError(f"RbfConfig: hidden must be an integer >= 1, got {self.hidden!r}")
        for label in ("output_scale", "weight_bound"):
            value = getattr(self, label)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"RbfConfig: {label} must be > 0, got {value}")
        for label in ("learning_rate", "leakage"):
            value = getattr(self, label)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"RbfConfig: {label} must be >= 0, got {value}")
        scales = tuple(self.input_scale)
        if len(scales) != N_INPUTS or not all(math.isfinite(s) and s > 0.0 for s in scales):
            raise ValueError(
                f"RbfConfig: input_scale must be three positive numbers (e1, e2, y1), "
                f"got {self.input_scale!r}"
            )
        check_finite(self)


def load_weights(path: str | Path, hidden: int) -> tuple[np.ndarray, np.ndarray]:
    """Read and validate network weights saved by ``numpy.savez(path, w_in=..., w_out=...)``.

    Parameters
    ----------
    path:
        ``.npz`` file with arrays ``w_in`` (hidden, 3) and ``w_out`` (hidden,).
    hidden:
        Expected number of hidden units.

    Returns
    -------
    tuple of numpy.ndarray
        (w_in (hidden, 3), w_out (hidden,)), float64 copies.

    Raises
    ------
    ValueError
        If the file is missing, unreadable, lacks an array, or has the wrong shape or
        non-finite values; the message names the file and the expected shapes.
    """
    expected = (
        f"expected arrays w_in of shape ({hidden}, {N_INPUTS}) and w_out of shape ({hidden},)"
    )
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {key: np.array(archive[key], dtype=float) for key in archive.files}
    except FileNotFoundError as exc:
        raise ValueError(f"RBF weights file {path}: does not exist; {expected}") from exc
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, AttributeError, TypeError) as exc:
        raise ValueError(
            f"RBF weights file {path}: not a readable .npz ({exc}); {expected}"
        ) from exc
    missing = [key for key in ("w_in", "w_out") if key not in arrays]
    if missing:
        raise ValueError(f"RBF weights file {path}: missing {missing}; {expected}")
    w_in, w_out = arrays["w_in"], arrays["w_out"]
    if w_in.shape != (hidden, N_INPUTS) or w_out.shape != (hidden,):
        raise ValueError(
            f"RBF weights file {path}: found w_in {w_in.shape} and w_out {w_out.shape}; {expected}"
        )
    if not (np.all(np.isfinite(w_in)) and np.all(np.isfinite(w_out))):
        raise ValueError(f"RBF weights file {path}: non-finite weights; {expected}")
    return w_in, w_out


def _bounded_weights(path: str | Path, config: RbfConfig) -> tuple[np.ndarray, np.ndarray]:
    """:func:`load_weights`, also refusing weights outside [-weight_bound, weight_bound]."""
    w_in, w_out = load_weights(path, config.hidden)
    bound = config.weight_bound
    if max(np.max(np.abs(w_in)), np.max(np.abs(w_out))) > bound:
        raise ValueError(
            f"RBF weights file {path}: weights exceed weight_bound = {bound}; "
            f"raise weight_bound or retrain"
        )
    return w_in, w_out


def initial_weights(config: RbfConfig) -> tuple[np.ndarray, np.ndarray]:
    """The initial weights (w_in (hidden, 3), w_out (hidden,)) of a network (module
    docstring): the warm start of ``weights_file`` if given, else W_in ~ U(-1, 1) from
    ``numpy.random.default_rng(seed)`` and w_out = 0."""
    if config.weights_file is not None:
        return _bounded_weights(config.weights_file, config)
    rng = np.random.default_rng(config.seed)
    return rng.uniform(-1.0, 1.0, size=(config.hidden, N_INPUTS)), np.zeros(config.hidden)


def check_network(config: RbfConfig, *, dt: float, b0: float) -> None:
    """Raise ``ValueError`` unless ``config`` can train at the sample time ``dt`` (s) in a
    channel of input gain ``b0`` (the leakage step must not overshoot)."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"network: dt must be > 0 s, got {dt}")
    if not (math.isfinite(b0) and b0 != 0.0):
        raise ValueError(f"network: b0 must be finite and non-zero, got {b0}")
    if config.learning_rate * dt * config.leakage >= 1.0:
        raise ValueError(
            f"network: learning_rate * dt * leakage = "
            f"{config.learning_rate * dt * config.leakage:g} must be < 1 (weight decay "
            f"would overshoot zero); lower leakage or learning_rate"
        )


@dataclass(frozen=True)
class PidGains:
    """Gains and limits of one PID channel (units of the channel's u per unit y)."""

    kp: float
    """Proportional gain, u / y."""
    ki: float
    """Integral gain, u / (y s)."""
    kd: float
    """Derivative gain, u s / y."""
    derivative_tau: float
    """Time constant of the derivative low-pass, s (0: unfiltered)."""
    u_min: float = -math.inf
    """Lower output limit, units of u."""
    u_max: float = math.inf
    """Upper output limit, units of u."""

    def __post_init__(self) -> None:
        check_finite(self)


def check_pid(gains: PidGains, *, dt: float, name: str = "") -> None:
    """Raise ``ValueError`` for an invalid sample time ``dt`` (s), filter or limits."""
    if not dt > 0.0:
        raise ValueError(f"PID channel '{name}': dt must be > 0 s, got {dt}")
    if gains.derivative_tau < 0.0:
        raise ValueError(
            f"PID channel '{name}': derivative_tau must be >= 0 s, got {gains.derivative_tau}"
        )
    if not gains.u_min < gains.u_max:
        raise ValueError(
            f"PID channel '{name}': u_min ({gains.u_min}) must be below u_max ({gains.u_max})"
        )


def derivative_pole(dt: float, derivative_tau: float) -> float:
    """``a = exp(-dt / derivative_tau)`` of the derivative low-pass (0: no filter)."""
    return math.exp(-dt / derivative_tau) if derivative_tau > 0.0 else 0.0
