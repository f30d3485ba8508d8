"""Summaries say why: crosscheck verdicts, sweep failures by reason, the advice after Ctrl-C."""

from __future__ import annotations

from pathlib import Path

import pytest

from quadsim.analysis.sweep import format_summary
from quadsim.cli import main as cli
from quadsim.physics import analytic
from quadsim.sinks.sweep_plots import failure_reasons

REPORT = {
    "settings.duration_s": 3.0,
    "settings.control_dt_s": 0.01,
    "settings.physics_timestep_s": 0.001,
    "settings.analytic_substeps": 20.0,
    "small_angle.max_tilt_rad": 0.0672,
    "small_angle.newton_euler_position_gap_m": 3e-13,
    "small_angle.newton_euler_attitude_gap_rad": 7e-16,
    "small_angle.paper_position_gap_m": 0.0039,
    "small_angle.paper_attitude_gap_rad": 0.0018,
    "large_angle.max_tilt_rad": 3.1,
    "large_angle.newton_euler_position_gap_m": 6e-13,
    "large_angle.newton_euler_attitude_gap_rad": 3e-14,
    "large_angle.paper_position_gap_m": 8.70076152031088,
    "large_angle.paper_attitude_gap_rad": 2.67,
}


def test_every_crosscheck_row_has_a_verdict_with_its_tolerance() -> None:
    rows = analytic.crosscheck_verdicts(REPORT)
    assert [r.key for r in rows] == list(REPORT)
    for r in rows:
        assert r.why
        if r.key.startswith("settings."):
            assert r.verdict == ""
        else:
            assert r.verdict == "pass" and r.criterion[0] in "<>"
    broken = analytic.crosscheck_verdicts(
        REPORT | {"small_angle.newton_euler_position_gap_m": 1e-3}
    )
    assert [r.key for r in broken if r.verdict == "FAIL"] == [
        "small_angle.newton_euler_position_gap_m"
    ]


def test_crosscheck_prints_rounded_values_and_verdicts(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(analytic, "crosscheck_report", lambda: dict(REPORT))
    assert cli.main(["crosscheck"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if "large_angle.paper_position_gap_m" in ln)
    assert "8.701 m" in line and "pass" in line and "> 1 m" in line
    assert "8.70076152031088" not in out
    monkeypatch.setattr(
        analytic, "crosscheck_report", lambda: REPORT | {"large_angle.paper_position_gap_m": 0.1}
    )
    assert cli.main(["crosscheck"]) == 1
    assert "FAIL" in capsys.readouterr().out


def _row(status="ok", reason="", problems=""):
    return {
        "status": status,
        "reason": reason,
        "metric.takeoff.clean": not problems,
        "metric.takeoff.problems": problems,
    }


def test_sweep_summary_counts_failures_by_reason() -> None:
    rows = [
        _row(problems="not within the hover tolerance at the end"),
        _row(problems="not within the hover tolerance at the end; deck re-contact"),
        _row(status="diverged", reason="position beyond 50 m"),
        _row(),
    ]
    reasons = failure_reasons(rows)
    assert reasons == {
        "take-off: not within the hover tolerance at the end": 2,
        "diverged: position beyond 50 m": 1,
        "take-off: deck re-contact": 1,
    }
    summary = {
        "sweep": "s",
        "base": "tilted_deck",
        "runs": 4,
        "status_counts": {"diverged": 1, "ok": 3},
        "controllers": {"ladrc": {"runs": 4, "success_rate": 0.25, "failures": reasons}},
        "worst": [],
    }
    text = format_summary(summary, Path("out"))
    assert "2 x take-off: not within the hover tolerance at the end" in text


def test_interrupted_run_advice_names_overwrite() -> None:
    import inspect

    source = inspect.getsource(cli._cmd_scenario)
    assert "run the same command again to start over" not in source
    assert "--overwrite" in source
