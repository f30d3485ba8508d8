"""What every reliability test checks of a CLI outcome (imported by the test modules)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from quadsim.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
"""The checkout whose ``quadsim`` the subprocesses run."""


def _default_signals() -> None:
    """In the child before it runs Python: Ctrl-C and SIGTERM delivered and at their default
    disposition, whatever the test process inherited (a process that ignores or blocks
    SIGINT passes that on to its children, and Python then never raises KeyboardInterrupt)."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def start_cli(argv: list[str], cwd: Path) -> subprocess.Popen:
    """``python -m quadsim.cli ARGV`` as a subprocess of this checkout (text pipes), with
    the signals of :func:`_default_signals`."""
    return subprocess.Popen(
        [sys.executable, "-m", "quadsim.cli", *argv],
        cwd=cwd,
        preexec_fn=_default_signals,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """``quadsim ARGV`` in-process: (exit status, stderr); ``-h`` counts as status 0."""
    try:
        code = main(argv)
    except SystemExit as exc:  # --help prints usage and exits
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


def assert_user_error(code: int, err: str, *fragments: str) -> str:
    """Exit status 2 and one ``quadsim: error:`` paragraph naming every fragment; returns
    the paragraph on one line."""
    assert code == 2, err
    assert "Traceback" not in err, err
    assert err.startswith("quadsim: error: ") and err.count("quadsim: error:") == 1, err
    assert "\n\n" not in err.strip(), err
    text = " ".join(err.split())
    for fragment in fragments:
        assert fragment in text, (fragment, text)
    return text


def wait_for(predicate: Callable[[], bool], timeout: float) -> None:
    """Poll ``predicate`` every 50 ms until it holds; AssertionError after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError("timed out waiting for the subprocess")
