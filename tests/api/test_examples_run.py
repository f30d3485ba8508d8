"""Every script in examples/ runs to completion on a short duration and says what it checked."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = {
    "custom_controller.py": (["--duration", "2"], "my PD cascade  status ok"),
    "custom_disturbance.py": (["--duration", "2.5"], "peak side force 2.00 N"),
    "monte_carlo_takeoffs.py": (["--seeds", "4"], "clean take-offs 4 of 4"),
    "parameter_study.py": (["--duration", "1.5", "--tilts", "0", "10"], "10.0  ok"),
    "read_recording.py": (["--duration", "0.5"], "match the telemetry: True"),
}


def test_every_example_is_exercised() -> None:
    assert sorted(p.name for p in (ROOT / "examples").glob("*.py")) == sorted(EXAMPLES)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example_runs(name: str, tmp_path: Path) -> None:
    args, expected = EXAMPLES[name]
    if name == "read_recording.py":
        args = [*args, "--out", str(tmp_path)]
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / name), *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert expected in done.stdout, done.stdout


def test_read_recording_leaves_no_temporary_folder(tmp_path: Path) -> None:
    """Without --out the recording goes to a temporary folder, removed at the end."""
    import os

    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "read_recording.py"), "--duration", "0.3"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        env=os.environ | {"TMPDIR": str(tmp_path)},
    )
    assert done.returncode == 0, done.stderr
    assert "match the telemetry: True" in done.stdout
    assert list(tmp_path.iterdir()) == []
