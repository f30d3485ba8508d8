"""External disturbances: loads at the vehicle's centre of mass, and the wind.

Each disturbance is a frozen dataclass (the scenario entry itself, ``type:`` picks it from
:data:`DISTURBANCES`) with a time window [``start``, ``end``) and an onset: ``onset: 0``
switches sharply, ``onset: T`` fades in and out over T seconds with a raised-cosine
envelope (``quadsim.disturbances.base``). The simulator sums, over all listed
disturbances, the world-frame wrenches, the body-frame channel accelerations and the air
velocities into time tables (``quadsim.sim.tables``); before every physics step it converts
the accelerations with the current attitude and adds the aerodynamic force of the air
velocity (``quadsim.physics.kernels``) and writes the total to MuJoCo's ``xfrc_applied``
(force and torque in the world frame, at the vehicle COM).

Protocol (duck-typed)::

    bound = entry.bind(mass=m, inertia=(p1, p2, p3), rng=stream, duration=T, timestep=h,
                       aerodynamics=on)
        # once, before the run; returns a bound copy (the entry itself is not changed)
    bound.wrench(t) -> (6,) array
        # [Fx, Fy, Fz, Tx, Ty, Tz], N and N m, world frame; a pure function of t, called
        # on the physics grid in increasing t and again at controller steps. Built-in
        # entries also take an array of times (T,) and return (T, 6), which the loop's
        # time tables (quadsim.sim.tables) use.
    bound.channel_acceleration(t) -> (6,) array or None     (optional)
        # body-frame channel accelerations (x, y, z world m/s^2; roll, pitch, yaw about
        # the body axes, rad/s^2)
    bound.air_velocity(t) -> (3,) array or None             (optional)
        # world-frame air velocity, m/s, for the aerodynamic model

Random entries draw their whole noise table from ``rng`` in ``bind`` (stream
``quadsim.seeding.disturbance_stream(i)`` for the i-th entry). Entries given as channel
accelerations are converted with the vehicle's mass and inertia, angular ones about the
body axes (``frame: body``, the default) or the world axes (``frame: world``, the mapping
of runs before ``frame:`` existed).

=================  =======================================================================
``type``           what
=================  =======================================================================
``constant``       steady force/torque/channel acceleration (:class:`ConstantWrench`)
``step``           a step of the same (:class:`StepWrench`; paper case 3)
``one_minus_cos``  MIL-F-8785C discrete gust (:class:`OneMinusCosGust`)
``paper_gust``     Qiao et al. 2022, Eq. (38) (:class:`PaperGust`)
``white_noise``    band-limited Gaussian noise (:class:`WhiteNoise`; paper case 3)
``dryden``         MIL-F-8785C Dryden turbulence through the drag model
                   (:class:`DrydenTurbulence`)
``wind``           a steady wind velocity (:class:`SteadyWind`)
=================  =======================================================================

Imports: numpy, ``quadsim.config.schema`` (the key metadata), ``quadsim.errors`` and the
channel order of ``controllers.config``; nothing of MuJoCo or the loop.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike

from quadsim.disturbances.base import (
    CHANNELS,
    MAX_TABLE_SAMPLES,
    NOISE_BLOCK,
    acceleration_to_wrench,
    table_samples,
)
from quadsim.disturbances.deterministic import (
    ConstantWrench,
    OneMinusCosGust,
    PaperGust,
    SteadyWind,
    StepWrench,
    paper_gust_acceleration,
)
from quadsim.disturbances.dryden import DrydenTurbulence
from quadsim.disturbances.noise import WhiteNoise

__all__ = [
    "CHANNELS",
    "DISTURBANCES",
    "ConstantWrench",
    "DrydenTurbulence",
    "OneMinusCosGust",
    "PaperGust",
    "SteadyWind",
    "StepWrench",
    "WhiteNoise",
    "acceleration_to_wrench",
    "check_noise_budget",
    "paper_gust_acceleration",
    "total_air_velocity",
    "total_channel_acceleration",
    "total_wrench",
    "windows",
]

DISTURBANCES: dict[str, type] = {
    "constant": ConstantWrench,
    "step": StepWrench,
    "one_minus_cos": OneMinusCosGust,
    "paper_gust": PaperGust,
    "white_noise": WhiteNoise,
    "dryden": DrydenTurbulence,
    "wind": SteadyWind,
}
"""Disturbance types by the name used as ``type:`` in scenario files."""

_ARRAY_FORM = tuple(DISTURBANCES.values())
"""The built-in types, whose ``wrench`` takes an array of times (registered types, and
subclasses that override ``wrench``, may take one time only)."""


def total_wrench(disturbances: Iterable, t: ArrayLike) -> np.ndarray:
    """Sum of the wrenches of (bound) ``disturbances`` at time ``t`` (s), shape (6,).

    ``t`` may be an array of times, shape (T,); the result is then (T, 6). The built-in
    types evaluate it in their array form, any other type one time at a time. Entries are
    summed in order, so each row has the bits of a call at that time alone.
    """
    out = np.zeros((*np.shape(t), 6))
    for d in disturbances:
        if np.ndim(t) and type(d) not in _ARRAY_FORM:
            out += np.array([d.wrench(x) for x in np.asarray(t).tolist()]).reshape(out.shape)
        else:
            out += d.wrench(t)
    return out


def _total_part(disturbances: Iterable, t: ArrayLike, method: str, width: int) -> np.ndarray:
    """Sum over ``disturbances`` of ``getattr(d, method)(t)`` (entries without the method,
    or returning None, add nothing), shape (width,) or (T, width)."""
    out = np.zeros((*np.shape(t), width))
    for d in disturbances:
        part = getattr(d, method, lambda _: None)(t)
        if part is not None:
            out += part
    return out


def total_channel_acceleration(disturbances: Iterable, t: ArrayLike) -> np.ndarray:
    """Sum of the body-frame channel accelerations of (bound) ``disturbances`` at ``t``,
    (6,) or (T, 6): x, y, z (world, m/s^2), roll, pitch, yaw (body axes, rad/s^2)."""
    return _total_part(disturbances, t, "channel_acceleration", 6)


def total_air_velocity(disturbances: Iterable, t: ArrayLike) -> np.ndarray:
    """Sum of the air velocities of (bound) ``disturbances`` at ``t``, (3,) or (T, 3),
    world frame, m/s (zero unless bound with ``aerodynamics=True``)."""
    return _total_part(disturbances, t, "air_velocity", 3)


def windows(disturbances: Iterable, duration: float) -> tuple[tuple[float, float], ...]:
    """(start, end) of each entry's window, s, with ``end: null`` as ``duration``.

    What ``quadsim.analysis.metrics.compute_metrics`` takes as ``windows``.
    """
    return tuple(
        (d.start, duration if d.end is None else min(d.end, duration)) for d in disturbances
    )


RANDOM = (WhiteNoise, DrydenTurbulence)
"""The types that draw a noise table in ``bind`` (in whole blocks of ``NOISE_BLOCK``)."""


def check_noise_budget(disturbances: Iterable, duration: float, timestep: float) -> None:
    """ValueError if the noise tables of all random entries together would exceed
    ``MAX_TABLE_SAMPLES`` samples (each entry alone is also bounded when bound)."""
    total = 0
    for d in disturbances:
        if isinstance(d, RANDOM):
            samples = table_samples(d.start, d.end, duration, timestep)
            total += -(-samples // NOISE_BLOCK) * NOISE_BLOCK
    if total > MAX_TABLE_SAMPLES:
        raise ValueError(
            f"the random 'disturbances' entries need up to {total} noise samples together at "
            f"physics.timestep = {timestep:g} s, more than the {MAX_TABLE_SAMPLES} allowed; "
            "use fewer entries, shorter windows ('end') or a shorter run"
        )
