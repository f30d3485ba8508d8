"""Clean-rate maps (quadsim.sinks.sweep_maps) on a tiny synthetic sweep table: the rates
and abort labels of each cell, counted by hand; the figure; the CLI; linked grid axes."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from quadsim.analysis.sweep import expand_cases, load_sweep_spec
from quadsim.cli.main import main
from quadsim.errors import ConfigError
from quadsim.sinks.sweep_maps import MapSpec, map_panels
from tests.sweep_folder import write_sweep_folder

ROLL, GUST, MODE = "deck.roll_deg", "disturbances.0.force.1", "controller.overrides.takeoff.mode"


def _outcome(controller: str, mode: str, roll: float, gust: float, seed: int) -> tuple:
    """(status, goal met, abort, re-contacts) of the synthetic table.

    pivot: meets the goal at roll 0; at 20 deg aborts ``slid`` on every seed with the -3 N
    gust (pid: after a lift-off, re-contacting the deck), and with +3 N aborts
    ``cannot_level`` on seed 0 only (seed 1 meets the goal).
    normal: never meets it at 20 deg (no abort); at 0 deg ladrc meets it, pid diverges on
    seed 1 with +3 N.
    """
    if mode == "pivot":
        if roll == 0.0:
            return "ok", True, None, 0
        if gust < 0.0:
            return "ok", False, "slid", 3 if controller == "pid" else 0
        return ("ok", False, "cannot_level", 0) if seed == 0 else ("ok", True, None, 0)
    if roll == 20.0:
        return "ok", False, None, 1
    if controller == "pid" and gust > 0.0 and seed == 1:
        return "diverged", True, None, 0  # a verdict without status ok does not count
    return "ok", True, None, 0


def _rows() -> list[dict[str, str]]:
    rows = []
    grid = itertools.product(
        ("ladrc", "pid"), (0, 1), (0.0, 20.0), (3.0, -3.0), ("normal", "pivot")
    )
    for i, (controller, seed, roll, gust, mode) in enumerate(grid):
        status, met, abort, recontacts = _outcome(controller, mode, roll, gust, seed)
        rows.append(
            {
                "case_id": f"c{i}",
                "index": str(i),
                "controller": controller,
                "status": status,
                "param.controller.name": controller,
                "param.seed": str(seed),
                f"param.{ROLL}": str(roll),
                f"param.{GUST}": str(gust),
                f"param.{MODE}": mode,
                "metric.takeoff.slope_goal": str(met),
                "metric.takeoff.abort": abort or "",
                "metric.takeoff.recontacts": str(recontacts),
            }
        )
    return rows


def test_cells_count_the_runs_meeting_the_goal_and_the_dominant_abort() -> None:
    xs, ys, panels = map_panels(_rows(), MapSpec(x=(ROLL,), y=GUST))
    assert xs == ["0.0", "20.0"] and ys == ["-3.0", "3.0"]  # numeric order, not table order
    assert sorted(panels) == [
        (c, f"mode: {m}") for c in ("ladrc", "pid") for m in ("normal", "pivot")
    ]
    pivot = panels[("ladrc", "mode: pivot")]
    np.testing.assert_array_equal(pivot.runs, [[2, 2], [2, 2]])  # two seeds per cell
    np.testing.assert_array_equal(pivot.rate, [[1.0, 0.0], [1.0, 0.5]])  # rows: gust -3, +3
    assert pivot.abort.tolist() == [["", "slid 2/2"], ["", "cannot_level 1/2"]]  # half: named
    normal = panels[("pid", "mode: normal")]
    np.testing.assert_array_equal(normal.rate, [[1.0, 0.0], [0.5, 0.0]])  # diverged: not met
    assert not normal.abort.any()  # re-contacts without an abort are no abort
    assert panels[("pid", "mode: pivot")].abort[0, 1] == "slid, bounced 2/2"


def test_linked_x_keys_make_one_column_per_combination_in_table_order() -> None:
    rows = [
        {"controller": "ladrc", "status": "ok", "param.seed": "0", "param.a": a, "param.b": b,
         "param.g": "0.0", "metric.v": v}
        for a, b, v in (("5", "0", "True"), ("0", "5", "False"), ("5", "5", "True"))
    ]  # fmt: skip
    xs, ys, panels = map_panels(rows, MapSpec(x=("a", "b"), y="g", verdict="v"))
    assert xs == ["5 / 0", "0 / 5", "5 / 5"] and ys == ["0.0"]
    np.testing.assert_array_equal(panels[("ladrc", "")].rate, [[1.0, 0.0, 1.0]])


def test_a_cell_without_runs_stays_blank() -> None:
    rows = [r for r in _rows() if not (r[f"param.{ROLL}"] == "20.0" and r["controller"] == "pid")]
    rows = [r for r in rows if r["controller"] == "pid" or r[f"param.{GUST}"] != "3.0"]
    _, _, panels = map_panels(rows, MapSpec(x=(ROLL,), y=GUST))
    pid = panels[("pid", "mode: pivot")]
    assert math.isnan(pid.rate[0, 1]) and pid.runs[0, 1] == 0


def test_plot_sweep_map_writes_the_png_and_refuses_unknown_keys(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = write_sweep_folder(tmp_path, _rows())
    assert main(["plot-sweep", str(folder), "--map", ROLL, GUST, "--map-name", "m"]) == 0
    assert (folder / "m.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["plot-sweep", str(folder), "--map", "deck.rol_deg", GUST]) == 2
    assert "did you mean 'deck.roll_deg'" in capsys.readouterr().err
    assert main(["plot-sweep", str(folder), "--map", ROLL, GUST, "--verdict", "takeoff.x"]) == 2
    assert main(["plot-sweep", str(folder), "--map", ROLL, GUST, "--map-name", "../m"]) == 2


def test_a_linked_grid_axis_sets_its_keys_together(tmp_path: Path) -> None:
    spec_file = tmp_path / "s.yaml"
    spec_file.write_text(
        "base: slope_deck\n"
        "grid:\n"
        "  - {keys: [deck.roll_deg, deck.pitch_deg], values: [[10, 0], [0, 10]]}\n"
        "  - {key: disturbances.0.force.1, values: [0.0, 3.0]}\n"
        "maps: [{x: [deck.roll_deg, deck.pitch_deg], y: disturbances.0.force.1}]\n"
    )
    spec, _ = load_sweep_spec(spec_file)
    cases = expand_cases(spec, {})
    assert [c.overrides[1:] for c in cases] == [
        (("deck.roll_deg", r), ("deck.pitch_deg", p), ("disturbances.0.force.1", g))
        for (r, p), g in itertools.product(((10, 0), (0, 10)), (0.0, 3.0))
    ]
    assert spec.maps[0].x == ("deck.roll_deg", "deck.pitch_deg")
    spec_file.write_text(
        "base: slope_deck\ngrid:\n  - {keys: [deck.roll_deg, deck.pitch_deg], values: [[10]]}\n"
    )
    with pytest.raises(ConfigError, match="one per key"):
        load_sweep_spec(spec_file)
