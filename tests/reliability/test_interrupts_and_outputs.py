"""Fault injection end to end: an exploding gain, Ctrl-C mid-run and mid-sweep, outputs kept."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from cli_checks import start_cli, wait_for

from quadsim.cli.main import main
from quadsim.sim.telemetry import Telemetry


def test_exploding_gain_diverges_with_reason_and_outputs(tmp_path: Path, capsys) -> None:
    """Kp = 1e6 on z with unbounded outputs: the discrete loop is unstable (Kp T^2 = 1)."""
    code = main(
        [
            "scenario",
            "hover",
            "--controller",
            "ladrc",
            "--parameters",
            "paper",
            "--quiet",
            "--duration",
            "20",
            "--out",
            str(tmp_path),
            "--set",
            "controller.overrides.ladrc.z.kp=1e6",
            "--set",
            "reference.z=[{type: step, time: 0.5, value: 0.1}]",
            "--set",
            "envelope.max_distance=50",
        ]
    )
    assert code == 1
    summary = json.loads((tmp_path / "run.json").read_text())["summary"]
    assert summary["status"] == "diverged" and "max_distance = 50 m" in summary["reason"]
    tel = Telemetry.load(tmp_path / "telemetry.npz")
    assert tel.rows == summary["rows"] > 1000
    assert np.all(np.isfinite(tel["position"]))
    assert (tmp_path / "metrics.json").is_file()


SWEEP_SEEDS = 40
"""Cases of the interrupted sweep: enough that it is still running when the signal comes
(a 10 s hover case takes about 0.3 s)."""


@pytest.mark.slow
def test_sigint_mid_sweep_keeps_finished_cases_and_resumes(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "name: tiny\nbase: hover\noverrides: [duration=10]\ncontrollers: [ladrc]\n"
        f"seeds: {list(range(SWEEP_SEEDS))}\n"
    )
    out = tmp_path / "sweep"
    proc = start_cli(["sweep", str(spec), "--out", str(out), "--quiet"], tmp_path)
    log = out / "cases.jsonl"
    wait_for(lambda: log.exists() and log.read_text().count("\n") >= 2, 180)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert "resume" in stderr
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert 2 <= len(rows) < SWEEP_SEEDS and all(r["status"] == "ok" for r in rows)
    again = start_cli(["sweep", str(spec), "--out", str(out), "--quiet"], tmp_path)
    stdout, stderr = again.communicate(timeout=300)
    assert again.returncode == 0, stderr
    assert f"reused {len(rows)} finished cases" in stdout


def test_a_run_writes_only_into_the_folder_named(tmp_path: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["scenario", "hover", "--duration", "0.1", "--quiet", "--out", "mine"]) == 0
    assert sorted(os.listdir(tmp_path)) == ["mine"]


def test_corrupt_weights_file_is_a_user_error(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "weights.npz"
    bad.write_bytes(b"not a zip file")
    code = main(
        [
            "scenario",
            "hover",
            "--duration",
            "0.1",
            "--quiet",
            "--out",
            str(tmp_path / "o"),
            "--set",
            f"controller.overrides.network.roll.weights_file={bad}",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and "weights.npz" in " ".join(err.split())
    assert "Traceback" not in err


def test_broken_run_folders_are_user_errors(tmp_path: Path, capsys) -> None:
    (tmp_path / "run.json").write_text('{"document":')
    (tmp_path / "telemetry.npz").write_bytes(b"")
    assert main(["render", str(tmp_path)]) == 2
    assert "run folder is damaged or incomplete" in " ".join(capsys.readouterr().err.split())
    assert main(["export", str(tmp_path / "missing")]) == 2
    assert "no such run folder" in " ".join(capsys.readouterr().err.split())
