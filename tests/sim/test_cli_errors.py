"""User mistakes on the command line: one paragraph on stderr, exit status 2, no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from quadsim.cli.main import main


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(args)
    return code, capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["scenario", "tilted_dek"], ["did you mean 'tilted_deck'"]),
        (["scenario", "nope.yaml"], ["nope.yaml", "file not found"]),
        (["scenario", "hover", "--set", "deck.rol_deg=3"], ["deck.rol_deg", "did you mean"]),
        (["scenario", "hover", "--set", "duration=-2"], ["duration", "greater than 0"]),
        (["scenario", "hover", "--duration", "abc"], ["invalid float value"]),
        (["scenario", "hover", "--set", "duration"], ["KEY.PATH=VALUE"]),
        (["scenarioo"], ["invalid choice", "scenario"]),
        (["scenario", "hover", "--controller", "rbf"], ["did you mean 'rbf-adrc'"]),
        (["scenario", "hover", "--set", "physics.integrator=rk4"], ["did you mean 'RK4'"]),
        (["scenario", "s" * 5000], ["too long"]),
        (["scenario", "hover", "--parameters", "p" * 5000], ["controller.parameters", "long"]),
        (["scenario", "hover", "--set", "name=../up"], ["key 'name'"]),
        (["scenario", "hover", "--duration", "0.0001"], ["two control periods"]),
        (["export", "e" * 5000], ["too long"]),
    ],
)
def test_user_errors_exit_2_with_one_paragraph(args, fragments, capsys) -> None:
    code, err = _run(args, capsys)
    assert code == 2
    assert err.startswith("quadsim: error:")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in " ".join(err.split()), err


def test_bad_yaml_file(tmp_path: Path, capsys) -> None:
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nduration: [\n")
    code, err = _run(["scenario", str(path)], capsys)
    err = " ".join(err.split())  # one paragraph, wrapped at 100 columns after the path
    assert code == 2 and "broken.yaml" in err and "not valid YAML" in err


def test_console_script_exits_2_without_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "case.yaml"
    bad.write_text("duration: 5\nvehicle: {actuators: idael}\n")
    proc = subprocess.run(
        [sys.executable, "-m", "quadsim.cli", "scenario", str(bad)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    err = " ".join(proc.stderr.split())  # one paragraph, wrapped at 100 columns
    assert "vehicle.actuators" in err and "did you mean 'ideal'" in err
    assert "Traceback" not in proc.stderr


def test_help_lists_examples(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "quadsim scenario tilted_deck" in out and "--set" in out
