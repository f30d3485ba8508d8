"""SIGTERM acts as Ctrl-C: a run keeps its rows (status ``interrupted``, folder complete), a
sweep keeps its finished cases and leaves no worker process behind."""

from __future__ import annotations

import contextlib
import json
import signal
import time
from pathlib import Path

import pytest
from cli_checks import start_cli, wait_for

from quadsim.sinks.run_folder import read_run

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/task").is_dir(), reason="finds child processes through Linux's /proc"
)


def _descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (from /proc/<pid>/task/*/children)."""
    found: set[int] = set()
    todo = [pid]
    while todo:
        parent = todo.pop()
        for task in Path(f"/proc/{parent}/task").glob("*"):
            with contextlib.suppress(OSError):
                children = {int(c) for c in (task / "children").read_text().split()}
                todo += sorted(children - found)
                found |= children
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_run_keeps_rows_and_seals_the_folder(tmp_path: Path, signum: int) -> None:
    out = tmp_path / "run"
    proc = start_cli(
        ["scenario", "hover", "--duration", "600", "--quiet", "--out", str(out)], tmp_path
    )
    wait_for(lambda: (out / ".lock").exists(), 120)  # the folder is claimed: the run starts
    time.sleep(1.5)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    run = read_run(out)  # complete: sealed after the interrupted run's outputs
    summary = run.info["summary"]
    assert (
        summary["status"] == "interrupted" and "rows recorded so far are kept" in summary["reason"]
    )
    assert 0 < run.telemetry.rows == summary["rows"] < 600_000
    assert signal.Signals(signum).name in summary["reason"]
    assert summary["end_time"] == pytest.approx(float(run.telemetry["time"][-1]), abs=1e-9)
    assert json.loads((out / "complete.json").read_text())["status"] == "interrupted"
    assert not list(out.glob("*.partial"))


@pytest.mark.slow
def test_sigterm_mid_sweep_stops_its_workers_and_keeps_finished_cases(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "name: tiny\nbase: hover\ncontrollers: [ladrc]\nseeds: [0, 1, 2, 3, 4, 5, 6, 7]\n"
        "overrides: [duration=1]\ngrid: [{key: duration, values: [0.3, 120]}]\n"
    )  # cases alternate (seed 0 0.3 s, seed 0 120 s, ...): a 120 s one runs at the signal
    out = tmp_path / "sweep"
    proc = start_cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "2"], tmp_path)
    log = out / "cases.jsonl"
    wait_for(lambda: log.exists() and log.read_text().count("\n") >= 1, 180)
    workers = _descendants(proc.pid)
    assert workers, "the sweep runs its cases in worker processes"
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "resume" in stderr and "Traceback" not in stderr
    wait_for(lambda: not any(_alive(p) for p in workers), 30)
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert 1 <= len(rows) < 16 and all(r["status"] == "ok" for r in rows)
    # The 120 s case that ran at the signal was stopped, not waited for: no row has it.
    assert all(r["param.duration"] == 0.3 for r in rows), "waited for a 120 s case"


LONG_SPEC = (
    "name: long\nbase: hover\ncontrollers: [ladrc]\nseeds: [0, 1, 2, 3, 4, 5]\n"
    "overrides: [duration=120]\n"
)
"""Six 120 s cases: two workers are running cases when the sweep is stopped."""


def _start_long_sweep(tmp_path: Path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(LONG_SPEC)
    out = tmp_path / "sweep"
    proc = start_cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "2"], tmp_path)
    # two workers (and the resource tracker) started: more than two children of the sweep
    wait_for(lambda: len(_descendants(proc.pid)) >= 3 or proc.poll() is not None, 180)
    time.sleep(1.0)  # the workers have imported quadsim and are running their cases
    return proc, _descendants(proc.pid)


@pytest.mark.slow
def test_kill_9_of_a_sweep_leaves_no_worker_or_resource_tracker(tmp_path: Path) -> None:
    proc, children = _start_long_sweep(tmp_path)
    assert len(children) >= 3, children
    proc.kill()  # SIGKILL: the sweep cannot stop its workers itself
    proc.wait(timeout=30)
    wait_for(lambda: not any(_alive(p) for p in children), 60)
    # and nothing holds the sweep's output pipes any more
    _, stderr = proc.communicate(timeout=30)
    assert "Traceback" not in stderr


@pytest.mark.slow
@pytest.mark.parametrize(
    "signals_sent",
    [(signal.SIGTERM, signal.SIGTERM), (signal.SIGINT, signal.SIGTERM), (signal.SIGTERM,) * 3],
    ids=["SIGTERM twice", "SIGINT then SIGTERM", "SIGTERM thrice"],
)
def test_signals_in_quick_succession_still_exit_130(
    tmp_path: Path, signals_sent: tuple[int, ...]
) -> None:
    proc, children = _start_long_sweep(tmp_path)
    for signum in signals_sent:
        proc.send_signal(signum)
        time.sleep(0.15)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "resume" in stderr
    wait_for(lambda: not any(_alive(p) for p in children), 30)


def test_the_worker_initializer_ends_a_worker_whose_parent_is_gone() -> None:
    """A worker started after its parent died exits at once (no parent to serve)."""
    import subprocess
    import sys

    code = (
        "import os\nfrom quadsim.analysis.sweep import _worker_init\n"
        "_worker_init(os.getppid() + 100000)\nprint('survived')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and "survived" not in done.stdout
