"""Telemetry: preallocated numpy columns, one row per controller update.

Row ``k`` holds the state at ``t_k = k * dt`` (the state the controller measured), the
reference and rotor commands computed at ``t_k`` (held until ``t_{k+1}``), and the
disturbance wrench, deck pose and contact force at ``t_k``. Controller internals are a
2-D column whose names the controller declares (``internal_names``).

Saved as ``telemetry.npz`` (one array per column, plus ``internal_names``), written to a
temporary name and moved into place, so a reader never sees half a file.
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["COLUMNS", "COMPACT", "FULL", "Recorder", "Telemetry", "TelemetryOptions", "run_file"]


@dataclass(frozen=True)
class Column:
    """One telemetry column: per-row shape, dtype, unit and meaning."""

    shape: tuple[int, ...]
    unit: str
    doc: str
    dtype: type = np.float64


COLUMNS: dict[str, Column] = {
    "time": Column((), "s", "simulated time t_k"),
    "position": Column((3,), "m", "true COM position, world frame (z up)"),
    "velocity": Column((3,), "m/s", "true COM velocity, world frame"),
    "quaternion": Column((4,), "", "true attitude, MuJoCo order (w, x, y, z)"),
    "euler": Column((3,), "rad", "true Z-Y-X Euler angles (roll phi, pitch theta, yaw psi)"),
    "euler_rates": Column((3,), "rad/s", "time derivatives of (phi, theta, psi)"),
    "body_rates": Column((3,), "rad/s", "angular velocity in the body frame (p, q, r)"),
    "measured_position": Column((3,), "m", "position the controller saw (with sensor noise)"),
    "measured_euler": Column((3,), "rad", "Euler angles the controller saw (with noise)"),
    "measured_velocity": Column((3,), "m/s", "velocity the controller saw (with noise)"),
    "measured_euler_rates": Column((3,), "rad/s", "Euler-angle rates the controller saw"),
    "measured_body_rates": Column((3,), "rad/s", "body rates the controller saw (gyro)"),
    "reference_position": Column((3,), "m", "reference COM position, world frame"),
    "reference_yaw": Column((), "rad", "reference yaw psi_d"),
    "rotor_command": Column((4,), "N", "rotor thrust commands, rotors 1..4"),
    "rotor_force": Column((4,), "N", "rotor thrust produced (after limits and motor lag)"),
    "disturbance_force": Column((3,), "N", "external force applied at the COM, world frame"),
    "disturbance_torque": Column((3,), "N m", "external torque applied, world frame"),
    "deck_pose": Column((3,), "m, rad, rad", "deck (heave, roll, pitch)"),
    "deck_contact_force": Column((), "N", "normal contact force between vehicle and deck"),
    "airborne": Column((), "", "lift-off detector state (True once lifted off)", np.bool_),
}
"""The telemetry schema: every column with its unit (``quadsim`` never stores degrees)."""


class Telemetry:
    """Preallocated telemetry columns for ``capacity`` rows.

    Attributes are numpy arrays named as in :data:`COLUMNS`, shape ``(capacity, *shape)``,
    plus ``internals`` of shape ``(capacity, len(internal_names))``. ``rows`` counts the
    rows written; :meth:`trimmed` returns the columns cut to ``rows``.
    """

    def __init__(self, capacity: int, internal_names: tuple[str, ...]):
        self.capacity = capacity
        self.rows = 0
        self.internal_names = tuple(internal_names)
        self.columns: dict[str, np.ndarray] = {
            name: np.zeros((capacity, *col.shape), dtype=col.dtype) for name, col in COLUMNS.items()
        }
        self.columns["internals"] = np.zeros((capacity, len(self.internal_names)))

    @classmethod
    def from_columns(
        cls, time: np.ndarray, internal_names: tuple[str, ...] = (), **columns: np.ndarray
    ) -> Telemetry:
        """Telemetry with the given ``time`` and columns (others zero), all rows written.

        For synthetic telemetry (tests, metric studies); ``columns`` are named as in
        :data:`COLUMNS` (or ``internals``) and broadcast to ``(len(time), *shape)``.
        """
        tel = cls(len(time), internal_names)
        tel.columns["time"][:] = time
        for name, value in columns.items():
            tel.columns[name][:] = value
        tel.rows = len(time)
        return tel

    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name`` cut to the rows written."""
        return self.columns[name][: self.rows]

    def internal(self, name: str) -> np.ndarray:
        """Controller internal ``name`` over the rows written, shape (rows,)."""
        try:
            index = self.internal_names.index(name)
        except ValueError:
            raise KeyError(
                f"no controller internal named {name!r}; recorded: {', '.join(self.internal_names)}"
            ) from None
        return self.columns["internals"][: self.rows, index]

    def head(self, rows: int) -> Telemetry:
        """The first ``rows`` rows written (at most :attr:`rows`), sharing these arrays."""
        view = copy.copy(self)
        view.rows = max(0, min(rows, self.rows))
        return view

    def trimmed(self) -> dict[str, np.ndarray]:
        """All columns cut to the rows written."""
        return {name: array[: self.rows] for name, array in self.columns.items()}

    def save(self, path: Path) -> None:
        """Write ``telemetry.npz`` atomically (temporary name, then rename)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".partial")
        with open(tmp, "wb") as fh:
            np.savez(fh, internal_names=np.array(self.internal_names, dtype=str), **self.trimmed())
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: Path) -> Telemetry:
        """Read a ``telemetry.npz`` written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            names = tuple(str(n) for n in data["internal_names"])
            rows = int(data["time"].shape[0])
            tel = cls(0, names)
            tel.columns = {k: data[k] for k in data.files if k != "internal_names"}
            tel.rows = rows
            tel.capacity = rows
        return tel


def run_file(run_dir: Path, name: str) -> Path:
    """``run_dir / name`` of a finished run folder, or a ConfigError saying what is missing."""
    from quadsim.errors import ConfigError

    path = Path(run_dir) / name
    if not path.is_file():
        raise ConfigError(
            f"{run_dir} is not a finished run folder (no {name}); give a folder written by "
            "'quadsim scenario NAME'",
            source="command line",
        )
    return path


@dataclass(frozen=True)
class TelemetryOptions:
    """What a run records: precision, rows and whether the controller internals.

    Attributes
    ----------
    dtype:
        ``"float64"`` or ``"float32"`` for every float column but ``time`` (always float64).
    every:
        Record every ``every``-th control period (1: all).
    internals:
        Record the controller internals (else the ``internals`` column has 0 columns).
    """

    dtype: str = "float64"
    every: int = 1
    internals: bool = True

    def __post_init__(self) -> None:
        if self.dtype not in ("float64", "float32"):
            raise ValueError(f"telemetry dtype must be float64 or float32, got {self.dtype!r}")
        if not (isinstance(self.every, int) and self.every >= 1):
            raise ValueError(f"telemetry 'every' must be an integer >= 1, got {self.every!r}")


FULL = TelemetryOptions()
"""Every period in float64 with the internals: single runs (and metrics exact to the run)."""
COMPACT = TelemetryOptions(dtype="float32", internals=False)
"""Float32 without internals: batches of many worlds (``run_many``'s default)."""


class Recorder:
    """Telemetry of N worlds: time-major (rows, N, ...) columns, so that row ``k`` of every
    world is one write, and each world's :class:`Telemetry` over its slice ``[:, i]``.

    Row ``r`` holds control period ``k = r * every`` (module docstring for its contents).
    The float columns but ``time`` are views of one (rows, N, :attr:`width`) buffer
    :attr:`floats`, in the order of :data:`COLUMNS` (what
    ``quadsim.physics.kernels.act`` writes); ``time``, ``airborne`` and ``internals`` are
    arrays of their own (:attr:`times`, :attr:`airborne`, :attr:`internals`).
    """

    def __init__(
        self, n_steps: np.ndarray, internal_names: tuple[str, ...], options: TelemetryOptions
    ):
        self.options = options
        self.every = options.every
        names = tuple(internal_names) if options.internals else ()
        self.record_internals = options.internals
        rows = (np.asarray(n_steps) + self.every - 1) // self.every
        n, capacity = len(rows), int(rows.max())
        packed = [name for name in COLUMNS if name not in ("time", "airborne")]
        self.width = sum(int(np.prod(COLUMNS[name].shape)) for name in packed)
        self.floats = np.zeros((capacity, n, self.width), dtype=options.dtype)
        self.times = np.zeros((capacity, n))
        self.airborne = np.zeros((capacity, n), dtype=np.bool_)
        self.internals = np.zeros((capacity, n, len(names)), dtype=options.dtype)
        self.columns = {"time": self.times}
        c = 0
        for name in packed:
            shape = COLUMNS[name].shape
            width = int(np.prod(shape))
            self.columns[name] = (
                self.floats[:, :, c] if not shape else self.floats[:, :, c : c + width]
            )
            c += width
        self.columns["airborne"] = self.airborne
        self.columns["internals"] = self.internals
        self.columns = {name: self.columns[name] for name in (*COLUMNS, "internals")}
        self.telemetry = []
        for i, r in enumerate(rows.tolist()):
            tel = Telemetry(0, names)
            tel.capacity = r
            tel.columns = {name: array[:r, i] for name, array in self.columns.items()}
            self.telemetry.append(tel)

    def row(self, k: int) -> int:
        """The row of control period ``k``, -1 if it is not recorded."""
        return k // self.every if k % self.every == 0 else -1

    def finish(self, periods: np.ndarray) -> list[Telemetry]:
        """Each world's telemetry cut to its ``periods`` (N,) recorded periods; rows past a
        world's end are zero, as in preallocated columns."""
        for tel, k in zip(self.telemetry, np.asarray(periods).tolist(), strict=True):
            rows = (k + self.every - 1) // self.every
            for array in tel.columns.values():
                array[rows:] = 0
            tel.rows = rows
        return self.telemetry
