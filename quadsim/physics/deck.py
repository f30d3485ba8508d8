"""Motion of the take-off deck: static tilt, sea-state sinusoids and platform jitter.

The deck pose is (heave z in m, roll phi in rad, pitch theta in rad); the deck's attitude is
``Ry(pitch) @ Rx(roll)`` (the Z-Y-X convention of ``physics.conventions`` with zero yaw), its
heave a world-z offset of the deck's top-surface centre. :meth:`DeckMotion.state` returns the
pose and its exact time derivative, which ``quadsim.physics.world.World.set_deck_state`` writes into
the deck joints' qpos and qvel before every physics step.

Qiao et al. 2022 motivate take-off from a "non-horizontal or moving" offshore deck (abstract,
sections 1 and 5) but give no numbers; the motion model here is ours.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from quadsim.errors import ConfigError

__all__ = ["JITTER_COMPONENTS", "DeckMotion", "Sinusoid"]

JITTER_COMPONENTS = 8
"""Number of sinusoids summed to make the jitter of each deck coordinate."""


@dataclass(frozen=True)
class Sinusoid:
    """``amplitude * sin(2 pi t / period + phase)``.

    Attributes
    ----------
    amplitude:
        m for heave, rad for roll and pitch.
    period:
        s, > 0.
    phase:
        rad.
    """

    amplitude: float
    period: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period) and self.period > 0.0):
            raise ConfigError(
                f"sinusoid period must be a positive number of seconds, got {self.period}"
            )
        if not (math.isfinite(self.amplitude) and math.isfinite(self.phase)):
            raise ConfigError(
                f"sinusoid amplitude and phase must be finite, got {self.amplitude}, {self.phase}"
            )


def _jitter(
    rms: float, band: tuple[float, float], rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Amplitudes, angular frequencies (rad/s) and phases of one coordinate's jitter.

    ``JITTER_COMPONENTS`` equal sinusoids, frequencies uniform in ``band`` (Hz), phases
    uniform in [0, 2 pi). With distinct frequencies the long-run mean square of the sum is
    ``n a^2 / 2``, so ``a = rms * sqrt(2 / n)`` gives the stated RMS.
    """
    n = JITTER_COMPONENTS
    freqs = rng.uniform(band[0], band[1], size=n)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=n)
    return np.full(n, rms * np.sqrt(2.0 / n)), 2.0 * np.pi * freqs, phases


class DeckMotion:
    """Deck pose as a smooth function of time.

    Each coordinate is its static value plus a sum of sinusoids plus jitter:
    ``heave(t) = sum(heave) + jitter``, ``roll(t) = roll + sum(roll_waves) + jitter``,
    ``pitch(t) = pitch + sum(pitch_waves) + jitter``.

    Parameters
    ----------
    roll, pitch:
        Static tilt, rad.
    heave, roll_waves, pitch_waves:
        Sea-state sinusoids on each coordinate (amplitudes in m for heave, rad otherwise).
    jitter_amplitude:
        RMS of the heave jitter, m.
    jitter_angle:
        RMS of the roll jitter and of the pitch jitter (each), rad.
    jitter_band:
        (low, high) frequency band of the jitter components, Hz.
    rng:
        Draws the jitter frequencies and phases, once, here (heave, then roll, then pitch).
        Required when any jitter amplitude is non-zero.
    """

    def __init__(
        self,
        *,
        roll: float = 0.0,
        pitch: float = 0.0,
        heave: Sequence[Sinusoid] = (),
        roll_waves: Sequence[Sinusoid] = (),
        pitch_waves: Sequence[Sinusoid] = (),
        jitter_amplitude: float = 0.0,
        jitter_angle: float = 0.0,
        jitter_band: tuple[float, float] = (5.0, 15.0),
        rng: np.random.Generator | None = None,
    ):
        lo, hi = jitter_band
        if not (0.0 < lo <= hi and math.isfinite(hi)):
            raise ConfigError(
                f"jitter_band must be (low, high) Hz with 0 < low <= high, got {jitter_band}"
            )
        if jitter_amplitude < 0.0 or jitter_angle < 0.0:
            raise ConfigError(
                "jitter_amplitude and jitter_angle are RMS values and must be >= 0, got "
                f"{jitter_amplitude} and {jitter_angle}"
            )
        self._static = np.array([0.0, roll, pitch])
        # One row per coordinate (heave, roll, pitch), zero-padded to a common length.
        rows = [
            [(w.amplitude, 2.0 * np.pi / w.period, w.phase) for w in waves]
            for waves in (heave, roll_waves, pitch_waves)
        ]
        parts = [np.array(r, dtype=float).reshape(-1, 3).T for r in rows]
        if jitter_amplitude > 0.0 or jitter_angle > 0.0:
            if rng is None:
                raise ConfigError("deck jitter needs a numpy.random.Generator: pass rng=")
            rms = (jitter_amplitude, jitter_angle, jitter_angle)
            parts = [
                np.hstack([part, np.array(_jitter(a, (lo, hi), rng))])
                for part, a in zip(parts, rms, strict=True)
            ]
        width = max(1, *(part.shape[1] for part in parts))
        table = np.zeros((3, 3, width))  # (amplitude | omega | phase, coordinate, term)
        for i, part in enumerate(parts):
            table[:, i, : part.shape[1]] = part
        self._amp, self._omega, self._phase = table
        self._rate_amp = self._amp * self._omega
        self._accel_amp = self._rate_amp * self._omega
        self._grid_key: tuple[float, int] | None = None
        self._grid = np.empty((0, 0))

    def derivatives(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose, rates and accelerations at time ``t`` (s), in one evaluation.

        ``t`` is a float or an array of times, shape (T,); each result is (3,) or (T, 3)
        (heave m, roll rad, pitch rad and their first and second time derivatives). Every
        time gives the same bits as a call with that time alone: the terms of a coordinate
        are summed along the last axis in both cases.
        """
        arg = self._omega * np.asarray(t, dtype=float)[..., None, None] + self._phase
        sin, cos = np.sin(arg), np.cos(arg)
        total = np.add.reduce  # np.sum without its Python wrapper: the same reduction
        return (
            self._static + total(self._amp * sin, axis=-1),
            total(self._rate_amp * cos, axis=-1),
            -total(self._accel_amp * sin, axis=-1),
        )

    def on_grid(
        self, t0: float, step: float, count: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`derivatives` at the ``count`` times ``t0 + i step``, each (count, 3).

        By angle addition, ``sin(omega (t0 + i step) + phase) = sin(omega i step) cos(a) +
        cos(omega i step) sin(a)`` with ``a = omega t0 + phase``: the sines and cosines of
        ``omega i step`` are tabulated once per ``(step, count)``, and each call is one sine
        and cosine per term and one matrix product. The values agree with
        :meth:`derivatives` at those times to a few units of round-off.
        """
        if self._grid_key != (step, count):
            angle = self._omega * (np.arange(count) * step)[:, None, None]
            self._grid = np.stack([np.sin(angle), np.cos(angle)], axis=1).reshape(count, -1)
            self._grid_key = (step, count)
        arg = self._omega * t0 + self._phase
        sin, cos = np.sin(arg), np.cos(arg)
        # (grid sin | grid cos, pose | rate | accel, coordinate, term)
        weights = np.array(
            [
                [self._amp * cos, self._rate_amp * -sin, self._accel_amp * -cos],
                [self._amp * sin, self._rate_amp * cos, self._accel_amp * -sin],
            ]
        )
        block = np.einsum("bqcw,cd->bcwqd", weights, np.eye(3)).reshape(self._grid.shape[1], 9)
        values = (self._grid @ block).reshape(count, 3, 3)
        return self._static + values[:, 0], values[:, 1], values[:, 2]

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Deck pose and its time derivative at time ``t`` (s).

        Returns
        -------
        pose:
            (3,) (heave m, roll rad, pitch rad).
        rates:
            (3,) (m/s, rad/s, rad/s), the exact derivative of ``pose``.
        """
        pose, rates, _ = self.derivatives(t)
        return pose, rates

    def acceleration(self, t: float) -> np.ndarray:
        """Exact second derivative of the pose at time ``t`` (s), shape (3,), (m/s^2, rad/s^2,
        rad/s^2). ``quadsim.physics.world.World.drive_deck`` feeds it forward so that the deck
        accelerates correctly within each physics step."""
        return self.derivatives(t)[2]
