"""``analysis.compare.compare`` writes the table (a column per controller), CSV, metrics, plots."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from quadsim.analysis.compare import compare, run_outputs
from quadsim.analysis.plots import FIGURES


@pytest.mark.slow
def test_comparison_writes_table_csv_metrics_and_plots(tmp_path: Path) -> None:
    controllers = ["ladrc", "pid"]
    result = compare("hover_disturbance", controllers, overrides=["duration=2.5"], out_dir=tmp_path)
    table = (tmp_path / "comparison.md").read_text(encoding="utf-8")
    header = next(line for line in table.splitlines() if line.startswith("| metric"))
    assert header.count("|") == len(controllers) + 2  # metric column + one per controller
    for c in controllers:
        assert f"`{c}`" in header
        metrics = json.loads((tmp_path / "runs" / c / "metrics.json").read_text(encoding="utf-8"))
        assert metrics["schema"] == "quadsim.metrics/1"
        assert metrics["run"]["controller"] == c
        assert (tmp_path / "runs" / c / "plots" / "fig6_position.png").is_file()  # its own figures
    # the step window (2 s) opened inside the run: its rows are in the table
    assert "window 1 (2-2.5 s)" in table
    assert "**" in table  # some row has a best value marked
    csv_lines = (tmp_path / "comparison.csv").read_text(encoding="utf-8").splitlines()
    assert csv_lines[0] == "metric,ladrc,pid"
    for name in (
        "fig5_trajectory_3d.png",
        "fig6_position.png",
        "fig7_attitude.png",
        "tracking_error.png",
        "observer_z3.png",
        "rotor_forces.png",
    ):
        png = tmp_path / name
        assert png.is_file() and png.read_bytes()[:4] == b"\x89PNG", name
    assert set(p.name for p in result.files) <= {*FIGURES, "comparison.md", "comparison.csv"}
    assert {c: p.name for c, p in result.run_dirs.items()} == {c: c for c in controllers}


def test_single_run_outputs(tmp_path: Path) -> None:
    from quadsim.analysis.compare import run_controller

    result = run_controller("hover_disturbance", "rbf-adrc", ["duration=0.5"])
    written = run_outputs(result, tmp_path)
    assert "metrics.json" in written
    metrics = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["takeoff"] is None  # free flight: no take-off metrics
    assert (tmp_path / "plots" / "network_output.png").is_file()  # rbf-adrc has a network
