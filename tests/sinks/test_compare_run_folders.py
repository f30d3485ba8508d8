"""``quadsim compare`` keeps each run's folder; render, view and export take it. (The runs'
plots: ``tests/repro/test_repro_compare_outputs.py``; a variant's run folder:
``tests/repro/test_compare_variants.py``.)"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from quadsim.cli.main import main
from quadsim.sinks.run_folder import read_run

COMPARE = ["compare", "hover", "--controllers", "ladrc,pid", "--duration", "0.3", "--quiet"]
SMALL = ["--width", "160", "--height", "120", "--no-shadows", "--quiet"]


@pytest.fixture(scope="module")
def compared(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("compare")
    assert main([*COMPARE, "--no-plots", "--out", str(out)]) == 0
    return out


def test_each_compared_run_is_a_complete_run_folder(compared: Path) -> None:
    for label in ("ladrc", "pid"):
        run = read_run(compared / "runs" / label)
        assert run.info["controller"] == label
        assert run.telemetry.rows == 300  # 0.3 s at 1 kHz
        metrics = json.loads((run.path / "metrics.json").read_text(encoding="utf-8"))
        assert metrics["run"]["controller"] == label


def test_export_and_render_take_a_compared_run(compared: Path) -> None:
    run = compared / "runs" / "pid"
    assert main(["export", str(run), "--quiet"]) == 0
    assert (run / "telemetry.csv").read_text().startswith("time,")
    assert main(["render", str(run), "--still", "0.2", *SMALL]) == 0
    assert (run / "still_track_0.2s.png").is_file()


def test_view_takes_a_compared_run(compared: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("rerun")
    assert main(["view", str(compared / "runs" / "ladrc"), "--quiet"]) == 0
    assert (compared / "runs" / "ladrc" / "run.rrd").is_file()


def test_compare_refuses_to_replace_runs_unasked(
    compared: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = (compared / "runs" / "ladrc" / "telemetry.npz").stat().st_mtime_ns
    assert main([*COMPARE, "--out", str(compared)]) == 2
    err = " ".join(capsys.readouterr().err.split())  # one paragraph, wrapped at 100 columns
    assert "already holds a run" in err and "--overwrite" in err
    assert (compared / "runs" / "ladrc" / "telemetry.npz").stat().st_mtime_ns == before
    assert main([*COMPARE, "--no-plots", "--overwrite", "--out", str(compared)]) == 0
    assert read_run(compared / "runs" / "ladrc").telemetry.rows == 300
