"""What the command line tells a newcomer: version, listings, examples, verdict criteria."""

from __future__ import annotations

import importlib.metadata

import pytest

import quadsim
from quadsim.cli import main as cli
from quadsim.cli.examples import EXAMPLES


def test_version_comes_from_the_package_metadata(capsys: pytest.CaptureFixture[str]) -> None:
    try:
        expected = importlib.metadata.version("quadsim")
    except importlib.metadata.PackageNotFoundError:
        expected = "0+unknown"
    assert quadsim.__version__ == expected
    with pytest.raises(SystemExit) as done:
        cli.main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"quadsim {expected}"


def test_list_shows_sweep_specs_and_cameras(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    assert "sweep specs (quadsim sweep " in out
    for name in ("gust_strength", "gust_robustness", "model_error_samples"):
        assert f"  {name} " in out
    assert "video cameras (--camera NAME):" in out
    for camera in ("track", "chase", "deck", "fixed", "free"):
        assert f"\n  {camera} " in out


@pytest.mark.parametrize("command", sorted(EXAMPLES))
def test_each_subcommand_help_shows_its_examples(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    out = capsys.readouterr().out
    assert "\nexamples:\n" in out
    for line, _comment in EXAMPLES[command]:
        assert line.split()[1] == command  # every example runs this subcommand
        assert f"  {line}" in out


def test_failed_takeoff_verdict_states_the_criteria() -> None:
    takeoff = {
        "liftoff_time_s": 1.0,
        "clean": False,
        "problems": "level 2.30 s after lift-off",
        "level_tolerance_rad": 0.03490658503988659,
        "hover_tolerance_m": 0.05,
        "hold_s": 0.5,
    }
    verdict = " ".join(cli._takeoff_verdict({"takeoff": takeoff}).split())  # wrapped
    assert verdict.startswith("not clean: level 2.30 s after lift-off")
    for words in ("slip on the deck < 20 mm", "< 2 deg for 0.5 s within 1.5 s of lift-off"):
        assert words in verdict
    assert "within 0.05 m of the hover point" in verdict
