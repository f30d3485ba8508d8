"""A signal in any stage after the loop (metrics, figures, recording, video) leaves a folder
that says what it holds: the telemetry sealed and readable, the stages done listed, the
stage interrupted named with its signal, no partial file; exit 130 without a traceback."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from cli_checks import ROOT, _default_signals, run_cli, wait_for

from quadsim.sinks.run_folder import read_run

HERE = Path(__file__).resolve().parent
ARGV = [
    "scenario", "hover", "--duration", "0.6", "--quiet", "--rerun", "--video",
    "--width", "160", "--height", "120", "--fps", "10",
]  # fmt: skip

POINTS = [
    ("metrics", signal.SIGTERM, "metrics", []),
    ("figure:1", signal.SIGTERM, "figures", ["metrics.json"]),
    ("figure-save:2", signal.SIGINT, "figures", ["metrics.json"]),
    ("figure:4", signal.SIGHUP, "figures", ["metrics.json"]),
    ("figure-save:6", signal.SIGTERM, "figures", ["metrics.json"]),
    ("figure:8", signal.SIGINT, "figures", ["metrics.json"]),
    ("recording", signal.SIGTERM, "recording", ["metrics.json", "plots"]),
    ("video-frame:0", signal.SIGINT, "video", ["metrics.json", "plots", "run.rrd"]),
    ("video-frame:3", signal.SIGTERM, "video", ["metrics.json", "plots", "run.rrd"]),
    ("video-end", signal.SIGHUP, "video", ["metrics.json", "plots", "run.rrd"]),
]
"""(where the stage waits, the signal sent, the stage it interrupts, what is written by then)"""


def _start(point: str, flag: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(HERE / "pause_at.py"), point, str(flag), *ARGV, "--out", str(out)],
        cwd=out.parent,
        preexec_fn=_default_signals,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.mark.slow
@pytest.mark.parametrize(("point", "signum", "stage", "before"), POINTS, ids=[p[0] for p in POINTS])
def test_a_signal_in_a_stage_after_the_loop_leaves_a_folder_that_says_what_it_holds(
    tmp_path: Path, capsys, point: str, signum: int, stage: str, before: list[str]
) -> None:
    out, flag = tmp_path / "run", tmp_path / "paused"
    proc = _start(point, flag, out)
    wait_for(lambda: flag.exists() or proc.poll() is not None, 240)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    name = signal.Signals(signum).name
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and f"while writing the {stage}" in stderr, stderr
    marker = json.loads((out / "complete.json").read_text())
    assert marker["interrupted"] == {"stage": stage, "signal": name}
    assert marker["complete"] is False and marker["status"] == "ok"
    assert marker["stages"][stage] == f"interrupted by {name}"
    assert marker["files"] == ["telemetry.npz", "run.json", *before]
    after = list(marker["stages"])[list(marker["stages"]).index(stage) + 1 :]
    assert all(marker["stages"][s].startswith("skipped") for s in after)
    left = sorted(p.name for p in out.iterdir())
    assert left == sorted(["complete.json", "telemetry.npz", "run.json", *before])
    run = read_run(out)  # the telemetry is complete: readers take it
    assert run.telemetry.rows == run.info["summary"]["rows"] == 600
    assert run_cli(["export", str(out), "--out", str(tmp_path / "t.csv")], capsys)[0] == 0


def test_an_error_a_signal_causes_in_a_stage_is_an_interruption(
    tmp_path: Path, capsys, monkeypatch
) -> None:
    """A figure library left half way by the signal raises its own error afterwards
    (matplotlib: "Invalid bounding box"): still an interruption, exit 130."""
    from quadsim.cli import signals

    def broken(*args, **kwargs):
        signals._received.append(signal.SIGTERM)
        raise ValueError("Invalid bounding box")

    monkeypatch.setattr("quadsim.analysis.compare.plot_run", broken)
    out = tmp_path / "run"
    code, err = run_cli(
        ["scenario", "hover", "--duration", "0.1", "--quiet", "--out", str(out)], capsys
    )
    assert code == 130 and "Traceback" not in err and "SIGTERM" in err
    marker = json.loads((out / "complete.json").read_text())
    assert marker["interrupted"] == {"stage": "figures", "signal": "SIGTERM"}
    assert not (out / "plots").exists() and not (out / "plots.partial").exists()
    read_run(out)


def test_an_error_in_a_stage_without_a_signal_is_recorded_and_reported(
    tmp_path: Path, capsys, monkeypatch
) -> None:
    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "run" / "plots.partial"))

    monkeypatch.setattr("quadsim.analysis.compare.plot_run", broken)
    out = tmp_path / "run"
    code, err = run_cli(
        ["scenario", "hover", "--duration", "0.1", "--quiet", "--out", str(out)], capsys
    )
    text = " ".join(err.split())
    assert code == 2 and "No space left on device" in text and "plots.partial" in text
    marker = json.loads((out / "complete.json").read_text())
    assert marker["stages"]["figures"].startswith("failed: OSError")
    assert marker["files"] == ["telemetry.npz", "run.json", "metrics.json"]
