"""A run folder: ``telemetry.npz`` and ``run.json`` (scenario, seed, versions, status, summary).

Every file is written under a temporary name and renamed into place. The folder is
complete only once :func:`quadsim.sinks.run_folder.seal` has written ``complete.json``
after every other output (metrics, plots, recording, video).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from quadsim.sim.result import RunResult

__all__ = ["default_run_dir", "summarise", "versions", "write_json", "write_run"]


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
