"""A run folder: ``telemetry.npz`` and ``run.json`` (scenario, seed, versions, status, summary).

Every file is written under a temporary name and renamed into place. The folder is
complete only once :func:`quadsim.sinks.run_folder.seal` has written ``complete.json``
after every other output (metrics, plots, recording, video).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import platform
from collections.abc import Iterator
from importlib import metadata
from pathlib import Path
from typing import IO, Any

import numpy as np

from quadsim.sim.result import RunResult

__all__ = [
    "atomic_file",
    "check_target",
    "default_run_dir",
    "partial_name",
    "summarise",
    "versions",
    "write_json",
    "write_run",
]


def partial_name(path: Path) -> Path:
    """The temporary name ``path`` is written under: ``t.partial.csv`` for ``t.csv`` (the
    suffix kept, for writers that choose the format by it)."""
    return path.with_name(f"{path.stem}.partial{path.suffix}")


def _cannot_write(path: Path, why: str, source: str):
    from quadsim.errors import ConfigError

    return ConfigError(
        f"cannot write {path} ({why}); nothing was written under that name: choose a "
        "writable place with enough free space",
        source=source,
    )


def check_target(path: Path, source: str = "--out") -> None:
    """Refuse (ConfigError, exit status 2) an output file that cannot be one: a folder, a
    device, under a missing folder or a file, or a run folder's own file (its telemetry,
    ``run.json``, marker, metrics, recording or lock), which it would destroy."""
    from quadsim.config.schema import check_path_text
    from quadsim.errors import ConfigError
    from quadsim.sinks.run_folder import LOCK_NAME, OUTPUT_NAMES

    check_path_text(str(path), source=source)
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path} is a folder; expected a file name", source=source)
    if path.exists() and not path.is_file():
        raise ConfigError(f"{path} is a device or special file; expected a file", source=source)
    parent = path.parent
    if not parent.exists():
        raise ConfigError(
            f"cannot write {path}: the folder {parent} does not exist; create it or choose "
            "another --out",
            source=source,
        )
    if not parent.is_dir():
        raise ConfigError(
            f"cannot write {path}: {parent} is a file, not a folder; choose another --out",
            source=source,
        )
    own = (*OUTPUT_NAMES, LOCK_NAME, "metrics.json")
    for place in (path, path.resolve()):  # a link to a run's file is refused as the file
        folder = place.parent
        if place.name in own and any((folder / n).exists() for n in ("complete.json", "run.json")):
            raise ConfigError(
                f"{path} is a file of the run folder {folder} (which holds a run: "
                f"{', '.join(n for n in own if (folder / n).exists())}); writing it would "
                "destroy the run: choose another --out",
                source=source,
            )


@contextlib.contextmanager
def atomic_file(path: Path, source: str = "--out") -> Iterator[IO[bytes]]:
    """A file opened for writing under :func:`partial_name`, flushed to disk and renamed to
    ``path`` when the block ends; removed if the block fails or is interrupted, so ``path``
    is written whole or not at all. An ``OSError`` (full disk, read-only, no permission)
    becomes one ConfigError naming ``path``."""
    path = Path(path)
    tmp = partial_name(path)
    try:
        try:
            fh = open(tmp, "wb")  # noqa: SIM115 (closed below, before the rename)
        except OSError as exc:
            raise _cannot_write(path, exc.strerror or str(exc), source) from None
        try:
            with fh:
                yield fh
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except OSError as exc:
            raise _cannot_write(path, exc.strerror or str(exc), source) from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()


def versions() -> dict[str, str]:
    """Versions of quadsim and of every package a run's numbers depend on."""
    out = {"python": platform.python_version()}
    for dist in ("quadsim", "mujoco", "numpy", "dm-control", "rerun-sdk", "pyyaml"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def default_run_dir(scenario_name: str, root: Path = Path("runs")) -> Path:
    """``runs/<scenario>/<UTC timestamp>``, made unique if it already exists."""
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    base = root / scenario_name / stamp
    candidate, i = base, 1
    while candidate.exists():
        candidate = base.with_name(f"{stamp}-{i}")
        i += 1
    return candidate


def summarise(result: RunResult) -> dict[str, Any]:
    """Headline facts of a run for ``run.json``: status, length, the lift-off detector's
    result and the peak rotor force. The tracking errors are the metrics'
    (``metrics.json``, :mod:`quadsim.analysis.metrics`)."""
    tel = result.telemetry
    summary: dict[str, Any] = {
        "status": str(result.status),
        "reason": result.reason,
        "end_time": result.end_time,
        "rows": tel.rows,
        "liftoff_time": result.liftoff_time,
        "deck_recontacts": result.recontacts,
    }
    if tel.rows:
        summary["peak_rotor_force_N"] = float(np.max(np.abs(tel["rotor_force"])))
    return summary


def write_json(path: Path, payload: dict[str, Any]) -> None:
    """Write ``payload`` as indented JSON atomically."""
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(json.dumps(payload, indent=2, default=_jsonable) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def write_run(
    result: RunResult, document: dict[str, Any], out_dir: Path, *, complete: bool = True
) -> Path:
    """Write ``telemetry.npz`` and ``run.json`` into ``out_dir``; returns its path.

    ``complete``: then seal the folder (:func:`quadsim.sinks.run_folder.seal`) as holding
    just these two files; a caller that writes more outputs passes False and seals after
    its last one.
    """
    from quadsim.sinks.run_folder import seal

    out_dir.mkdir(parents=True, exist_ok=True)
    result.telemetry.save(out_dir / "telemetry.npz")
    write_json(
        out_dir / "run.json",
        {
            "scenario": result.scenario.name,
            "seed": result.scenario.seed,
            "controller": result.controller_name,
            "summary": summarise(result),
            "versions": versions(),
            "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "document": document,
        },
    )
    if complete:
        seal(out_dir, str(result.status))
    return out_dir
