"""The scenario summary's take-off line states the issue's clean-take-off verdict."""

from __future__ import annotations

import json

import pytest

from quadsim.cli.main import main


@pytest.mark.slow
def test_takeoff_line_names_what_a_short_run_misses(tmp_path, capsys):
    # 2.5 s: the pivot lifts off at ~2 s but the climb reference settles at 3.5 s, so
    # "hover within 0.05 m" cannot hold yet: the verdict must say so, as metrics.json does.
    out = tmp_path / "run"
    code = main(["scenario", "tilted_deck", "--set", "duration=2.5", "--out", str(out), "--quiet"])
    assert code == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("take-off"))
    takeoff = json.loads((out / "metrics.json").read_text())["takeoff"]
    assert takeoff["liftoff_time_s"] is not None and not takeoff["clean"]
    assert "not within the hover tolerance" in takeoff["problems"]
    assert line == f"take-off   not clean: {takeoff['problems']}"


def test_no_plots_writes_the_run_without_figures(tmp_path, capsys):
    """``--no-plots``: telemetry, run.json and metrics.json as usual, no plots folder, and
    the summary's outputs line lists what was written."""
    out = tmp_path / "run"
    args = ["scenario", "hover", "--duration", "0.3", "--out", str(out), "--quiet", "--no-plots"]
    assert main(args) == 0
    assert {p.name for p in out.iterdir()} >= {"telemetry.npz", "run.json", "metrics.json"}
    assert not (out / "plots").exists()
    outputs = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("outputs"))
    assert outputs.endswith("(telemetry.npz, run.json, metrics.json)")


def test_a_take_off_refused_on_the_deck_names_its_abort(tmp_path, capsys):
    """30 deg is beyond the pivot's friction limit (20.3 deg at the design friction): the
    summary says the take-off ended on the deck and why, as metrics.json records it."""
    out = tmp_path / "run"
    args = ["scenario", "slope_deck", "--duration", "1.5", "--out", str(out), "--quiet"]
    args += ["--no-plots", "--set", "deck.roll_deg=30"]
    args += ["--set", "controller.overrides.takeoff.mode=pivot"]
    assert main(args) == 0
    takeoff = json.loads((out / "metrics.json").read_text())["takeoff"]
    assert takeoff["abort"] == "cannot_level" and takeoff["liftoff_time_s"] is None
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("take-off"))
    assert line.startswith("take-off   aborted on the deck: cannot_level")
