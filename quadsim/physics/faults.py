"""Actuator and sensor faults as scenario events: what the plant and the controller get wrong.

Each fault is a frozen dataclass (the scenario entry itself; ``type:`` picks it from
:data:`FAULTS`) acting in its window ``start <= t < end`` (``end: null`` = to the end of the
run). The simulator calls two functions every controller period ``t_k``, so a fault switches
on and off on the control grid and is zero-order held with the rotor commands:

* :func:`apply_actuator_faults` between the controller and MuJoCo: the controller's rotor
  commands become the forces written to the actuators. The telemetry keeps both
  (``rotor_command`` = what the controller asked, ``rotor_force`` = what MuJoCo produced).
* :func:`apply_sensor_faults` between the sensor model (``quadsim.physics.sensors``) and the
  controller: the measurement becomes what the controller sees (``measured_*``).

The controller is never told: its observers see the fault only through the plant's response
(an LADRC observer's ``z3`` takes it up as part of the total disturbance).

=================  =======================================================================
``type``           what
=================  =======================================================================
``rotor_loss``     rotor ``rotor`` delivers ``1 - fraction`` of its thrust (``fraction: 1``:
                   the rotor fails) (:class:`RotorLoss`)
``rotor_stuck``    rotor ``rotor`` holds the force it produced at ``start``
                   (:class:`RotorStuck`)
``sensor_dropout`` the listed channels freeze at the last value the controller saw
                   (:class:`SensorDropout`)
``sensor_bias``    constant offset on the measured position and attitude
                   (:class:`SensorBias`)
=================  =======================================================================

Faults are deterministic; the "last value" memory lives in a :class:`FaultState` made
fresh for every run. The two functions are the definitions (and the tests' reference); the
simulator runs them compiled on packed arrays, :mod:`quadsim.physics.fault_kernels`, through
:class:`FaultBank`, the same floats on the loop's Python and compiled paths.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from controllers.interface import Measurement
from quadsim.config.schema import meta
from quadsim.physics import fault_kernels as fk
from quadsim.physics.conventions import wrap_angle

__all__ = [
    "FAULTS",
    "FaultBank",
    "FaultState",
    "RotorLoss",
    "RotorStuck",
    "SensorBias",
    "SensorChannel",
    "SensorDropout",
    "apply_actuator_faults",
    "apply_sensor_faults",
]

SensorChannel = Literal["position", "velocity", "attitude", "rates"]
"""Measurement channels: ``attitude`` is the Euler angles, ``rates`` both the Euler-angle
rates and the body rates."""

_SENSOR_CHANNELS: tuple[SensorChannel, ...] = ("position", "velocity", "attitude", "rates")
_MAX_BIAS_POSITION = 1000.0
"""m, largest allowed position bias per axis."""
_MAX_BIAS_ANGLE_DEG = 180.0
"""deg, largest allowed attitude bias per axis."""


class _Window:
    """The time window ``start <= t < end`` (``end`` None: to the end of the run) every
    fault entry has: its check and :meth:`active`. A method-only base of the dataclasses
    below (each declares ``start`` and ``end`` as fields in its own order)."""

    start: float
    end: float | None

    def __post_init__(self) -> None:
        if self.end is not None and self.end <= self.start:
            raise ValueError(f"'end' ({self.end} s) must be after 'start' ({self.start} s)")

    def active(self, t: float) -> bool:
        """Whether the fault acts at time ``t`` (s)."""
        return self.start <= t and (self.end is None or t < self.end)


@dataclass(frozen=True)
class RotorLoss(_Window):
    """Rotor ``rotor`` (1..4, numbering of ``controllers.vehicle``) loses a share of thrust.

    In the window the rotor delivers ``(1 - fraction)`` times its command after the
    actuator limits (realistic mode: clipped to ``[0, thrust_max]`` first), so a 25 % loss
    of a saturated rotor still costs 25 % of its largest thrust. ``fraction: 1`` is a
    total failure. With a motor lag the loss acts on the motor's input and sets in with the
    motor time constant. The reaction yaw moment scales with the thrust (it is the same
    MuJoCo actuator), so it is lost in the same proportion.
    """

    rotor: int = field(metadata=meta("", ge=1, le=4))
    start: float = field(metadata=meta("s", ge=0))
    end: float | None = field(default=None, metadata=meta("s", ge=0))
    fraction: float = field(default=1.0, metadata=meta("", ge=0.0, le=1.0))
    """Share of the thrust lost, 0..1."""


@dataclass(frozen=True)
class RotorStuck(_Window):
    """Rotor ``rotor`` (1..4) holds the force it produced at ``start`` until ``end``.

    "Produced" is MuJoCo's actuator force at the first control step of the window (after
    limits and motor lag); commanding exactly that force keeps a lagged motor where it is.
    At ``start: 0`` that is the force before the first command, 0 N: the rotor never spins
    up. After ``end`` the rotor follows its commands again.
    """

    rotor: int = field(metadata=meta("", ge=1, le=4))
    start: float = field(metadata=meta("s", ge=0))
    end: float | None = field(default=None, metadata=meta("s", ge=0))


@dataclass(frozen=True)
class SensorDropout(_Window):
    """The listed measurement channels freeze at the last value the controller saw.

    During ``start <= t < end`` the controller keeps receiving the value of its last sample
    before ``start`` (a dropout from ``t = 0`` freezes the first sample). ``end: null``
    is a sensor lost for good.
    """

    start: float = field(metadata=meta("s", ge=0))
    end: float | None = field(metadata=meta("s", ge=0))
    channels: tuple[SensorChannel, ...] = field(
        default=_SENSOR_CHANNELS, metadata=meta(max_items=4)
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.channels or len(set(self.channels)) != len(self.channels):
            raise ValueError(
                f"'channels' must list distinct channels out of {', '.join(_SENSOR_CHANNELS)}, "
                f"got {list(self.channels)}"
            )


@dataclass(frozen=True)
class SensorBias(_Window):
    """A constant offset added to the measured position and Euler angles from ``start``.

    Velocities and rates are unaffected (a constant offset has no derivative). The biased
    yaw is wrapped back to (-pi, pi].
    """

    start: float = field(metadata=meta("s", ge=0))
    end: float | None = field(default=None, metadata=meta("s", ge=0))
    position: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0), metadata=meta("m"))
    """(3,) m, world frame."""
    attitude_deg: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0), metadata=meta("deg"))
    """(3,) deg, added to (roll, pitch, yaw)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if max(abs(v) for v in self.position) > _MAX_BIAS_POSITION:
            raise ValueError(
                f"'position' bias must be within +-{_MAX_BIAS_POSITION:g} m per axis, "
                f"got {list(self.position)}"
            )
        if max(abs(v) for v in self.attitude_deg) > _MAX_BIAS_ANGLE_DEG:
            raise ValueError(
                f"'attitude_deg' bias must be within +-{_MAX_BIAS_ANGLE_DEG:g} deg per axis, "
                f"got {list(self.attitude_deg)}"
            )


FAULTS: dict[str, type] = {
    "rotor_loss": RotorLoss,
    "rotor_stuck": RotorStuck,
    "sensor_dropout": SensorDropout,
    "sensor_bias": SensorBias,
}
"""Fault types by the name used as ``type:`` in scenario files."""


@dataclass
class FaultState:
    """What the faults of one run remember; make a fresh one for every run.

    Attributes
    ----------
    thrust_limits:
        (low, high) per-rotor thrust, N, of the actuators
        (``quadsim.physics.from_scenario.thrust_limits``); ``(-inf, inf)`` for ideal actuators.
    held:
        Force (N) held by each active :class:`RotorStuck`, keyed by its index in the list.
    last:
        The last measurement handed to the controller (None before the first).
    """

    thrust_limits: tuple[float, float] = (-math.inf, math.inf)
    held: dict[int, float] = field(default_factory=dict)
    last: Measurement | None = None


def apply_actuator_faults(
    faults: tuple[object, ...],
    t: float,
    commanded_forces: ArrayLike,
    state: FaultState,
    *,
    produced: ArrayLike | None = None,
) -> np.ndarray:
    """The rotor forces to write to MuJoCo when the controller commands ``commanded_forces``.

    Parameters
    ----------
    faults:
        The scenario's fault entries (entries other than rotor faults are ignored).
    t:
        s, time of this control step.
    commanded_forces:
        (4,) N, the controller's rotor commands, rotor order 1..4.
    state:
        The run's :class:`FaultState`; updated in place (held forces).
    produced:
        (4,) N, the forces the rotors produced in the last physics step
        (``World.rotor_forces()``); a stuck rotor holds this value. Without it, the
        command clipped to the thrust limits is held.

    Returns
    -------
    (4,) N, rotor order 1..4: the commands clipped to ``state.thrust_limits``, with the
    faulted rotors replaced. Without any active rotor fault, the commands unchanged.
    """
    commanded = np.asarray(commanded_forces, dtype=float)
    if not faults:
        return commanded
    rotor_faults = [(i, f) for i, f in enumerate(faults) if isinstance(f, RotorLoss | RotorStuck)]
    if not rotor_faults:
        return commanded
    lo, hi = state.thrust_limits
    out = np.clip(commanded, lo, hi)
    base = out.copy() if produced is None else np.asarray(produced, dtype=float)
    for _, f in rotor_faults:
        if isinstance(f, RotorLoss) and f.active(t):
            out[f.rotor - 1] *= 1.0 - f.fraction
    for i, f in rotor_faults:  # stuck after loss: a stuck rotor holds whatever it produced
        if not isinstance(f, RotorStuck):
            continue
        if not f.active(t):
            state.held.pop(i, None)
            continue
        if i not in state.held:
            state.held[i] = float(base[f.rotor - 1])
        out[f.rotor - 1] = state.held[i]
    return out


def apply_sensor_faults(
    faults: tuple[object, ...], t: float, measurement: Measurement, state: FaultState
) -> Measurement:
    """The measurement the controller sees at ``t`` when the sensors report ``measurement``.

    Active biases are added first (they are part of the sensor's output), then the channels
    of active dropouts are replaced by those of ``state.last``. The result is stored in
    ``state.last``; without any fault entry the measurement is returned as it is. The input
    is never modified.

    Parameters
    ----------
    faults:
        The scenario's fault entries (entries other than sensor faults are ignored).
    t:
        s, time of this control step.
    measurement:
        The sensor model's output (``quadsim.physics.sensors.Sensors.measure``).
    state:
        The run's :class:`FaultState`; ``last`` is updated.
    """
    if not faults:
        return measurement
    out = measurement
    biases = [f for f in faults if isinstance(f, SensorBias) and f.active(t)]
    if biases:
        position = measurement.position + sum(np.array(f.position) for f in biases)
        euler = measurement.euler + sum(np.radians(f.attitude_deg) for f in biases)
        euler[2] = wrap_angle(euler[2])
        out = Measurement(
            position=position,
            velocity=measurement.velocity,
            euler=euler,
            euler_rates=measurement.euler_rates,
            body_rates=measurement.body_rates,
        )
    frozen = {c for f in faults if isinstance(f, SensorDropout) and f.active(t) for c in f.channels}
    last = state.last
    if frozen and last is not None:
        out = Measurement(
            position=last.position if "position" in frozen else out.position,
            velocity=last.velocity if "velocity" in frozen else out.velocity,
            euler=last.euler if "attitude" in frozen else out.euler,
            euler_rates=last.euler_rates if "rates" in frozen else out.euler_rates,
            body_rates=last.body_rates if "rates" in frozen else out.body_rates,
        )
    state.last = out
    return out


class FaultBank:
    """The faults of N worlds as the arrays of :mod:`quadsim.physics.fault_kernels`, and
    the two compiled kernels applied to the packed rows of the controller contract (the
    worlds without faults pass through untouched). The same arrays serve the loop's
    Python path (:meth:`sense`, :meth:`actuate`) and its compiled path (:attr:`arrays`).

    Parameters
    ----------
    faults:
        Each world's scenario fault entries.
    thrust_limits:
        Each world's (low, high) per-rotor thrust, N.
    actuators:
        (4,) the actuator ids of rotors 1..4 (columns of ``data.actuator_force``).
    """

    def __init__(
        self,
        faults: Sequence[tuple[object, ...]],
        thrust_limits: Sequence[tuple[float, float]],
        actuators: np.ndarray,
    ):
        self.faults = tuple(faults)
        self.worlds = [i for i, f in enumerate(self.faults) if f]
        """Indices of the worlds with any fault."""
        n = len(self.faults)
        width = max([1, *(len(f) for f in self.faults)])
        self.table = np.zeros((n, width, fk.FAULT_WIDTH))
        """(N, M, FAULT_WIDTH) the entries (``fault_kernels.K_*`` columns)."""
        for i, entries in enumerate(self.faults):
            for m, f in enumerate(entries):
                self.table[i, m] = _row(f)
        self.held = np.zeros((n, width, 2))
        self.last = np.zeros((n, fk.LAST_WIDTH))
        self.limits = np.array(thrust_limits, dtype=float).reshape(n, 2)
        self.actuators = np.ascontiguousarray(actuators, dtype=np.int64)
        self.forces = np.zeros((n, 4))
        self._forces_view = self.forces.view()
        self._forces_view.flags.writeable = False

    @property
    def arrays(self) -> fk.FaultArrays:
        """What :func:`quadsim.sim.compiled_loop.run_periods` passes to the two kernels
        (``forces`` the buffer :func:`fault_kernels.actuate` writes)."""
        return fk.FaultArrays(
            self.table, self.last, self.held, self.limits, self.forces, self.actuators
        )

    def sense(self, t: float, measured: np.ndarray) -> None:
        """Sensor faults at ``t`` on the (N, 15) rows, in place (:func:`fault_kernels.sense`)."""
        fk.sense(t, measured, self.table, self.last)

    def actuate(self, t: float, command: np.ndarray, actuator_force: np.ndarray) -> np.ndarray:
        """The (N, 4) forces to write for the commands (N, 4) at ``t``
        (:func:`fault_kernels.actuate`); ``actuator_force`` (N, nu) is the plant's
        ``data.actuator_force`` after the last physics step (what a stuck rotor holds).
        A read-only view of one buffer, overwritten by the next call."""
        fk.actuate(
            t, command, self.forces, actuator_force, self.actuators, self.table, self.held,
            self.limits,
        )  # fmt: skip
        return self._forces_view


def _row(fault: object) -> np.ndarray:
    """One entry as its (FAULT_WIDTH,) ``fault_kernels`` row."""
    row = np.zeros(fk.FAULT_WIDTH)
    row[fk.K_START] = fault.start
    row[fk.K_END] = math.inf if fault.end is None else fault.end
    if isinstance(fault, RotorLoss | RotorStuck):
        row[fk.K_KIND] = fk.LOSS if isinstance(fault, RotorLoss) else fk.STUCK
        row[fk.K_ROTOR] = fault.rotor - 1
        row[fk.K_FRACTION] = fault.fraction if isinstance(fault, RotorLoss) else 0.0
    elif isinstance(fault, SensorDropout):
        row[fk.K_KIND] = fk.DROPOUT
        for c, name in enumerate(_SENSOR_CHANNELS):
            row[fk.K_CHANNELS + c] = name in fault.channels
    elif isinstance(fault, SensorBias):
        row[fk.K_KIND] = fk.BIAS
        row[fk.K_POSITION : fk.K_POSITION + 3] = fault.position
        row[fk.K_ATTITUDE : fk.K_ATTITUDE + 3] = np.radians(fault.attitude_deg)
    else:
        raise TypeError(f"not a fault entry: {fault!r}")
    return row
