"""Sweep figures: the success rates and medians they draw, counted by hand; CLI errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from quadsim.cli.main import main
from quadsim.sinks.sweep_plots import BINS, series, succeeded, swept_parameters
from tests.sweep_folder import write_sweep_folder


def _rows() -> list[dict[str, str]]:
    # gust 0/3/6 N x 2 controllers x 2 seeds; pid fails at 6 N on both seeds and at 3 N on
    # seed 1; ladrc never fails. slip = gust / 100 + seed / 1000.
    rows = []
    for controller in ("ladrc", "pid"):
        for gust in (0.0, 3.0, 6.0):
            for seed in (0, 1):
                fails = controller == "pid" and (gust == 6.0 or (gust == 3.0 and seed == 1))
                rows.append(
                    {
                        "controller": controller,
                        "status": "diverged" if fails else "ok",
                        "param.controller.name": controller,
                        "param.seed": str(seed),
                        "param.disturbances.0.force.1": str(gust),
                        "param.deck.roll_deg": "15.0",
                        "metric.takeoff.slip_m": "" if fails else str(gust / 100 + seed / 1000),
                    }
                )
    return rows


def test_success_rate_and_median_per_level() -> None:
    rows = _rows()
    assert swept_parameters(rows) == ["param.disturbances.0.force.1"]  # roll, seed: fixed/aside
    s = series(rows, "param.disturbances.0.force.1", "takeoff.slip_m")
    np.testing.assert_array_equal(s["ladrc"].x, [0.0, 3.0, 6.0])
    np.testing.assert_array_equal(s["ladrc"].success_rate, [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(s["pid"].success_rate, [1.0, 0.5, 0.0])
    np.testing.assert_array_equal(s["pid"].runs, [2, 2, 2])
    np.testing.assert_allclose(s["ladrc"].metric_median, [0.0005, 0.0305, 0.0605])
    np.testing.assert_allclose(s["pid"].metric_median[:2], [0.0005, 0.030])
    assert np.isnan(s["pid"].metric_median[2])  # no run with a value at 6 N


def test_sampled_parameter_is_binned_by_count() -> None:
    values = np.linspace(0.0, 19.0, 20)
    rows = [
        {"controller": "ladrc", "status": "ok" if v < 10 else "crashed", "param.mass": str(v)}
        for v in values
    ]
    s = series(rows, "param.mass", None)["ladrc"]
    assert len(s.x) == BINS and s.runs.tolist() == [4] * BINS
    np.testing.assert_allclose(s.x, [1.5, 5.5, 9.5, 13.5, 17.5])  # bin medians
    np.testing.assert_allclose(s.success_rate, [1.0, 1.0, 0.5, 0.0, 0.0])


def test_cli_writes_one_png_per_parameter_and_rejects_typos(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rows = [{"case_id": f"c{i}", "index": str(i), **row} for i, row in enumerate(_rows())]
    write_sweep_folder(tmp_path, rows)
    assert main(["plot-sweep", str(tmp_path), "--metric", "takeoff.slip_m"]) == 0
    png = tmp_path / "sweep_disturbances.0.force.1.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["plot-sweep", str(tmp_path), "--metric", "takeoff.slipm"]) == 2
    err = " ".join(capsys.readouterr().err.split())  # one paragraph, wrapped at 100 columns
    assert "did you mean 'takeoff.slip_m'" in err
    assert main(["plot-sweep", str(tmp_path / "missing")]) == 2


def test_a_take_off_succeeds_only_when_ok_and_clean() -> None:
    assert succeeded({"status": "ok"})  # no take-off in this scenario
    assert succeeded({"status": "ok", "metric.takeoff.clean": "True"})
    assert not succeeded({"status": "ok", "metric.takeoff.clean": "False"})
    assert not succeeded({"status": "crashed", "metric.takeoff.clean": "True"})
    assert succeeded({"status": "ok", "metric.landing.clean": "True"})
    assert not succeeded({"status": "ok", "metric.landing.clean": "False"})
    assert not succeeded(
        {"status": "ok", "metric.takeoff.clean": "True", "metric.landing.clean": False}
    )
