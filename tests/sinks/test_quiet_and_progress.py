"""``--quiet`` on every subcommand; progress bars of compare, reproduce and run_many."""

from __future__ import annotations

import argparse
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import quadsim
from quadsim.analysis import reproduce
from quadsim.cli import main as cli
from quadsim.sinks import progress

POSITIONAL = {
    "scenario": ["hover"],
    "list": [],
    "crosscheck": [],
    "render": ["RUN"],
    "view": ["RUN"],
    "export": ["RUN"],
    "compare": ["hover"],
    "reproduce": [],
    "sweep": ["spec.yaml"],
    "plot-sweep": ["DIR"],
}
"""Each subcommand with the positional arguments it needs."""


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = cli._parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_every_subcommand_is_listed_here() -> None:
    assert set(_subcommands()) == set(POSITIONAL)


@pytest.mark.parametrize("command", sorted(POSITIONAL))
def test_every_subcommand_accepts_quiet(command: str) -> None:
    parser = cli._parser()
    assert parser.parse_args([command, *POSITIONAL[command], "--quiet"]).quiet is True
    assert parser.parse_args([command, *POSITIONAL[command]]).quiet is False
    assert "--quiet" in _subcommands()[command].format_help()


def test_quiet_keeps_results_and_errors(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["list", "--quiet"]) == 0
    assert "scenarios (quadsim scenario NAME):" in capsys.readouterr().out
    assert cli.main(["export", "no/such/run", "--quiet"]) == 2
    assert "no such run folder" in capsys.readouterr().err


def test_compare_bar_and_quiet(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["compare", "hover", "--controllers", "ladrc", "--duration", "0.2", "--no-plots"]
    assert cli.main([*argv, "--out", str(tmp_path / "log")]) == 0
    assert "\r" not in capsys.readouterr().err  # stderr is no terminal: no bar fragments
    monkeypatch.setattr(progress, "shown_by_default", lambda: True)  # as on a terminal
    assert cli.main([*argv, "--out", str(tmp_path / "a")]) == 0
    assert "compare:   0%|" in capsys.readouterr().err  # a bar over the runs
    assert cli.main([*argv, "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_scenario_writes_no_bar_into_a_log(tmp_path: Path) -> None:
    """Redirected stderr gets no carriage-return fragments of a bar."""
    log = tmp_path / "err.log"
    argv = ["scenario", "hover", "--duration", "3.5", "--no-plots", "--out", str(tmp_path / "r")]
    with log.open("w") as err:
        subprocess.run(
            [sys.executable, "-m", "quadsim.cli", *argv],
            stderr=err,
            stdout=subprocess.DEVNULL,
            check=True,
        )
    assert "\r" not in log.read_text()


def test_reproduce_bar_counts_the_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(reproduce, "ProcessPoolExecutor", ThreadPoolExecutor)
    monkeypatch.setattr(reproduce, "_one", lambda job: job)
    monkeypatch.setattr(reproduce, "_rows", lambda results: [])
    reproduce.reproduce(tmp_path, progress=True)
    assert f"| 0/{len(reproduce._RUNS)} [" in capsys.readouterr().err  # a bar over the runs
    assert cli.main(["reproduce", "--out", str(tmp_path), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("progress", [True, False, None])
def test_run_many_progress(progress: bool | None, capsys: pytest.CaptureFixture[str]) -> None:
    quadsim.run_many("hover", seeds=[0], duration=3.1, progress=progress)
    shown = "s simulated" in capsys.readouterr().err
    assert shown is bool(progress)  # None: stderr is no terminal under pytest


def test_the_bar_says_when_it_compiles(capsys: pytest.CaptureFixture[str]) -> None:
    from numba.core import event

    from controllers.kernel.jit import WAIT_EVENT

    with progress.progress_bar(5.0, enabled=True) as update:
        update(0.0)
        assert progress.COMPILING not in capsys.readouterr().err
        with event.trigger_event(WAIT_EVENT):  # as while the second process compiles
            assert progress.COMPILING in capsys.readouterr().err
        update(1.0)
        after = [s for s in capsys.readouterr().err.split("\r") if "1.0/5.0" in s]
    assert after and progress.COMPILING not in after[-1]  # the name goes with the compile


def test_the_compile_note_only_when_something_compiles(tmp_path: Path) -> None:
    """With the kernel in its cache (the session fixture compiled it), a new process that
    builds a controller and runs prints no compile note."""
    from controllers.kernel.jit import COMPILE_MESSAGE

    argv = ["compare", "hover", "--controllers", "ladrc,pid", "--duration", "0.2", "--no-plots"]
    done = subprocess.run(
        [sys.executable, "-m", "quadsim.cli", *argv, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert COMPILE_MESSAGE not in done.stderr
