"""A bug raises; only the domain conditions become data.

The conditions a run folder, a sweep row or the command line report as data are named
exceptions: :class:`quadsim.errors.NotScorableError` (a run too short to score),
:class:`quadsim.errors.QuadsimError` for a refused sweep case, a lost worker of a sweep.
Any other exception (a bug in the metrics, the loop, a worker) propagates with its
traceback instead of becoming an ``{"error": ...}`` or an error row.
"""

from __future__ import annotations

import json
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import pytest
from cli_checks import run_cli

from quadsim.analysis import compare, sweep
from quadsim.cli.main import main
from quadsim.errors import ConfigError, NotScorableError

HOVER = ["scenario", "hover", "--duration", "0.05", "--quiet", "--no-plots"]


def _bug(*args, **kwargs):
    raise ZeroDivisionError("a bug in the metrics")


def test_a_bug_in_the_metrics_propagates_from_the_cli(tmp_path: Path, capsys, monkeypatch):
    monkeypatch.setattr(compare, "metrics_for", _bug)
    with pytest.raises(ZeroDivisionError, match="a bug in the metrics"):
        run_cli([*HOVER, "--out", str(tmp_path / "run")], capsys)
    assert not (tmp_path / "run" / "metrics.json").exists()


def test_a_run_too_short_to_score_says_so_and_fails(tmp_path: Path, capsys):
    out = tmp_path / "run"
    code = main([*HOVER, "--out", str(out), "--set", "envelope.max_distance=0.001"])
    printed = capsys.readouterr().out
    assert code == 1  # diverged
    assert "metrics    none: metrics need at least two telemetry rows" in printed
    assert "at least two telemetry rows" in json.loads((out / "metrics.json").read_text())["error"]


def test_the_summary_prints_the_metrics_it_wrote(tmp_path: Path, capsys):
    out = tmp_path / "run"
    assert main([*HOVER, "--out", str(out)]) == 0
    channels = json.loads((out / "metrics.json").read_text())["channels"]
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("final err"))
    expected = (
        f"final err  x {channels['x']['final_error']:+.4f} m, y {channels['y']['final_error']:+.4f}"
        f" m, z {channels['z']['final_error']:+.4f} m, yaw {channels['yaw']['final_error']:+.4f}"
        " rad"
    )
    assert line == expected


def test_run_metrics_records_only_a_run_too_short_to_score(monkeypatch):
    class Result:
        status, reason = "diverged", "left the envelope"

    def short(result):
        raise NotScorableError("metrics need at least two telemetry rows, got 1")

    monkeypatch.setattr(compare, "metrics_for", short)
    assert compare.run_metrics(Result()) == {
        "error": "metrics need at least two telemetry rows, got 1",
        "status": "diverged",
        "reason": "left the envelope",
    }
    monkeypatch.setattr(compare, "metrics_for", _bug)
    with pytest.raises(ZeroDivisionError):
        compare.run_metrics(Result())


CASE = sweep.Case(index=0, case_id="c0", overrides=(("controller.name", "ladrc"),))


def test_a_refused_sweep_case_is_an_error_row_with_its_message(monkeypatch):
    def refused(base, fixed, case):
        raise ConfigError("got 'x', expected a number", source="sweep.yaml", key="duration")

    monkeypatch.setattr(sweep, "_case_scenario", refused)
    (row,) = sweep.run_cases_vectorised("hover", (), [CASE])
    assert row["status"] == "error"
    assert row["reason"] == "ConfigError: sweep.yaml, key 'duration': got 'x', expected a number"


def test_a_bug_in_a_sweep_case_propagates(monkeypatch):
    monkeypatch.setattr(sweep, "_case_scenario", _bug)
    with pytest.raises(ZeroDivisionError):
        sweep.run_cases_vectorised("hover", (), [CASE])


def test_a_bug_in_the_sweep_metrics_propagates(monkeypatch):
    import quadsim.analysis.score

    monkeypatch.setattr(quadsim.analysis.score, "score", _bug)
    with pytest.raises(ZeroDivisionError):
        sweep._metric_columns(object())


class _Pool:
    """An executor whose every task ends with ``error``."""

    def __init__(self, error: BaseException):
        self.error = error

    def submit(self, fn, *args):
        future: Future = Future()
        future.set_exception(self.error)
        return future


def test_a_lost_worker_gives_error_rows_but_a_bug_in_one_raises():
    (row,) = sweep._execute(_Pool(BrokenProcessPool("a worker died")), "hover", (), [CASE])
    assert row["status"] == "error" and row["reason"] == "BrokenProcessPool: a worker died"
    with pytest.raises(ZeroDivisionError):
        list(sweep._execute(_Pool(ZeroDivisionError("bug")), "hover", (), [CASE]))


def test_kernel_cache_reads_fall_back_only_for_unreadable_caches():
    from controllers.kernel import jit

    class NoFileCache:  # numba's NullCache: no index to read
        _cache = object()

    assert jit._cached(NoFileCache(), ()) is True

    class Broken:
        @property
        def _cache(self):
            raise ZeroDivisionError("a bug")

    with pytest.raises(ZeroDivisionError):
        jit._cached(Broken(), ())
