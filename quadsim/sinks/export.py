"""Export a run's telemetry to CSV, MATLAB ``.mat`` or Parquet (``quadsim export RUN_DIR``).

All three carry the schema of :data:`quadsim.sim.telemetry.COLUMNS` (one row per controller
update, SI units, radians):

CSV (``telemetry.csv``)
    Two header rows, then one row per sample: the flat column names, then their units
    (empty for dimensionless columns). Vector columns are flattened with named components
    (:data:`COMPONENTS`: ``position_x``, ``quaternion_w``, ``euler_roll``, ``rotor_force_1``,
    ``deck_pose_heave``, ...); controller internals become ``internal.<name>`` (e.g.
    ``internal.x.z3``, unit ``m/s^2``: :func:`quadsim.units.internal_unit`);
    ``airborne`` is 0/1. Numbers are written with 17 significant digits,
    so they read back bit for bit. Read with ``numpy.loadtxt(path, delimiter=",",
    skiprows=2)`` or ``pandas.read_csv(path, header=[0, 1])``.
MATLAB (``telemetry.mat``, needs SciPy)
    One variable per telemetry column with the telemetry's own name and shape
    (``position`` is N x 3, ``time`` N x 1, ``airborne`` logical), ``internals`` (N x k) with
    ``internal_names`` and ``internal_units`` (cell arrays, one entry per column), a struct
    ``units`` (``units.position = 'm'``) and a struct ``run`` (scenario, seed, controller).
Parquet (``telemetry.parquet``, needs pyarrow)
    The CSV's flat columns; each field's metadata holds its ``unit`` (the internals' too),
    the schema metadata the run's ``scenario``, ``seed`` and ``controller``.

The telemetry records everything the controller measured (``measured_position``,
``measured_velocity``, ``measured_euler``, ``measured_euler_rates``,
``measured_body_rates``); the controllers' observer estimates of the rates are the
internals ``<channel>.z2``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from quadsim.config.schema import check_path_text
from quadsim.errors import ConfigError, QuadsimError
from quadsim.sim.telemetry import COLUMNS, Telemetry
from quadsim.units import internal_unit

__all__ = [
    "COMPONENTS",
    "FORMATS",
    "add_export_command",
    "export_run",
    "export_telemetry",
    "flat_columns",
    "run_export",
]

FORMATS: dict[str, str] = {"csv": ".csv", "mat": ".mat", "parquet": ".parquet"}
"""Export formats and their file suffixes."""

_XYZ = ("x", "y", "z")
_EULER = ("roll", "pitch", "yaw")
_ROTORS = ("1", "2", "3", "4")

COMPONENTS: dict[str, tuple[str, ...]] = {
    "position": _XYZ,
    "velocity": _XYZ,
    "quaternion": ("w", "x", "y", "z"),
    "euler": _EULER,
    "euler_rates": _EULER,
    "body_rates": ("p", "q", "r"),
    "measured_position": _XYZ,
    "measured_euler": _EULER,
    "measured_velocity": _XYZ,
    "measured_euler_rates": _EULER,
    "measured_body_rates": ("p", "q", "r"),
    "reference_position": _XYZ,
    "rotor_command": _ROTORS,
    "rotor_force": _ROTORS,
    "disturbance_force": _XYZ,
    "disturbance_torque": _XYZ,
    "deck_pose": ("heave", "roll", "pitch"),
}
"""Names of the components of each vector column, suffixed as ``<column>_<component>``
(a vector column missing here is numbered from 0)."""

INTERNAL_PREFIX = "internal."


class ExportError(QuadsimError):
    """An export that cannot be written (missing optional package, unreadable run)."""


def flat_columns(telemetry: Telemetry) -> dict[str, tuple[np.ndarray, str]]:
    """Every telemetry value as a 1-D column: flat name -> (values (rows,), unit).

    Order: :data:`quadsim.sim.telemetry.COLUMNS`, then the internals. Booleans stay boolean.
    """
    out: dict[str, tuple[np.ndarray, str]] = {}
    for name, col in COLUMNS.items():
        values = telemetry[name]
        if not col.shape:
            out[name] = (values, col.unit)
            continue
        (n,) = col.shape
        parts = COMPONENTS.get(name, tuple(str(i) for i in range(n)))
        units = [u.strip() for u in col.unit.split(",")]
        units = units if len(units) == n else [col.unit] * n
        for i, (part, unit) in enumerate(zip(parts, units, strict=True)):
            out[f"{name}_{part}"] = (values[:, i], unit)
    for name in telemetry.internal_names:
        out[INTERNAL_PREFIX + name] = (telemetry.internal(name), internal_unit(name))
    return out


def export_telemetry(
    telemetry: Telemetry,
    path: Path | str,
    fmt: str = "csv",
    *,
    run: dict[str, Any] | None = None,
) -> Path:
    """Write ``telemetry`` to ``path`` in format ``fmt`` (``csv``, ``mat``, ``parquet``),
    under a temporary name renamed when whole (a signal, full disk or error leaves nothing
    under ``path``); ConfigError naming ``path`` for a place that cannot take the file.

    ``run`` (scenario, seed, controller) is stored where the format has room for it.
    Returns the path written.
    """
    if fmt not in FORMATS:
        raise ConfigError(
            f"unknown export format {fmt!r}; expected one of: {', '.join(FORMATS)}",
            key="--format",
        )
    from quadsim.sinks.outputs import atomic_file, check_target

    path = Path(path)
    check_target(path)
    run = {k: v for k, v in (run or {}).items() if v is not None}
    writer = {"csv": _write_csv, "mat": _write_mat, "parquet": _write_parquet}[fmt]
    _check_optional(fmt)
    with atomic_file(path) as fh:
        writer(telemetry, fh, run)
    return path


def _check_optional(fmt: str) -> None:
    """ExportError before anything is written if the format's package is missing."""
    import importlib.util

    package = {"mat": ("scipy", "SciPy"), "parquet": ("pyarrow", "pyarrow")}.get(fmt)
    if package is not None and importlib.util.find_spec(package[0]) is None:
        raise ExportError(
            f"writing .{fmt} files needs {package[1]}: pip install 'quadsim[export]' "
            f"(or {package[0]})"
        )


def export_run(run_dir: Path | str, format: str = "csv", *, out: Path | str | None = None) -> Path:
    """Export a run folder's ``telemetry.npz``; returns the file written.

    Parameters
    ----------
    run_dir:
        A complete run folder written by ``quadsim scenario`` (``telemetry.npz``,
        ``run.json``, ``complete.json``); ConfigError for one that is incomplete or damaged.
    format:
        ``csv``, ``mat`` or ``parquet``.
    out:
        File to write; default ``run_dir / "telemetry.<suffix>"``.
    """
    from quadsim.sinks.run_folder import read_run

    folder = read_run(run_dir)
    run = {k: folder.info.get(k) for k in ("scenario", "seed", "controller")}
    suffix = FORMATS.get(format, "")
    target = Path(out) if out is not None else folder.path / f"telemetry{suffix}"
    check_path_text(str(target), source="--out")
    return export_telemetry(folder.telemetry, target, format, run=run)


def _write_csv(telemetry: Telemetry, path: Any, run: dict[str, Any]) -> None:
    flat = flat_columns(telemetry)
    table = np.column_stack([values.astype(float) for values, _ in flat.values()])
    header = ",".join(flat) + "\n" + ",".join(unit for _, unit in flat.values())
    np.savetxt(path, table, fmt="%.17g", delimiter=",", header=header, comments="")


def _write_mat(telemetry: Telemetry, path: Any, run: dict[str, Any]) -> None:
    try:
        from scipy.io import savemat
    except ImportError:
        raise ExportError(
            "writing .mat files needs SciPy: pip install 'quadsim[export]' (or scipy)"
        ) from None
    variables: dict[str, Any] = {name: telemetry[name] for name in COLUMNS}
    variables["internals"] = telemetry["internals"]
    variables["internal_names"] = np.array(telemetry.internal_names, dtype=object)
    variables["internal_units"] = np.array(
        [internal_unit(n) for n in telemetry.internal_names], dtype=object
    )
    variables["units"] = {name: col.unit for name, col in COLUMNS.items()}
    variables["run"] = run
    savemat(path, variables, oned_as="column", do_compression=True)


def _write_parquet(telemetry: Telemetry, path: Any, run: dict[str, Any]) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ExportError(
            "writing Parquet files needs pyarrow: pip install 'quadsim[export]' (or pyarrow)"
        ) from None
    flat = flat_columns(telemetry)
    fields = [
        pa.field(name, pa.from_numpy_dtype(values.dtype), metadata={"unit": unit})
        for name, (values, unit) in flat.items()
    ]
    schema = pa.schema(fields, metadata={k: json.dumps(v) for k, v in run.items()})
    table = pa.table([pa.array(values) for values, _ in flat.values()], schema=schema)
    pq.write_table(table, path)


def add_export_command(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``quadsim export RUN_DIR [--format csv|mat|parquet] [--out FILE]``."""
    p = subparsers.add_parser(
        "export", help="export a run's telemetry to CSV, MATLAB .mat or Parquet"
    )
    p.add_argument("run_dir", metavar="RUN_DIR", type=Path, help="run folder (telemetry.npz)")
    p.add_argument("--format", choices=tuple(FORMATS), default="csv", help="default csv")
    p.add_argument("--out", type=Path, help="file to write (default RUN_DIR/telemetry.<fmt>)")
    return p


def run_export(args: argparse.Namespace) -> int:
    """Run ``quadsim export``; prints the file written and returns exit status 0."""
    path = export_run(args.run_dir, args.format, out=args.out)
    print(f"wrote {path}")
    return 0
