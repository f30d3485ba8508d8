"""``quadsim.evaluate(result)``, the run folder's ``metrics.json`` and a sweep's row are the
same numbers for the same deck-scenario run (all from ``quadsim.analysis.score.score``)."""

from __future__ import annotations

import json
import math

import quadsim
from quadsim.analysis import compare, sweep
from quadsim.sinks.outputs import write_run


def _flat(metrics: dict) -> dict:
    out: dict = {}
    sweep._flatten(metrics, "", out)
    return {k: v for k, v in out.items() if k != "schema"}


def _assert_same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key, x in a.items():
        y = b[key]
        if isinstance(x, float) and isinstance(y, float):
            assert math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-12), key
        else:
            assert x == y, key


def test_evaluate_metrics_json_and_sweep_row_agree(tmp_path) -> None:
    overrides = ["duration=2.5", "seed=4"]  # the pivot lifts off at ~1.7 s
    result = quadsim.run("tilted_deck", overrides=overrides)
    evaluated = _flat(quadsim.evaluate(result))
    assert evaluated["takeoff.liftoff_time_s"] is not None  # premise: the deck metrics ran
    _, document = quadsim.api._load("tilted_deck", overrides, None, None)
    write_run(result, document, tmp_path)
    compare.run_outputs(result, tmp_path)
    written = json.loads((tmp_path / "metrics.json").read_text())
    written.pop("run")
    _assert_same(evaluated, _flat(written))
    case = sweep.Case(index=0, case_id="c0", overrides=(("seed", 4),))
    row = sweep.run_case("tilted_deck", ["duration=2.5"], case)
    assert row["status"] == "ok"
    _assert_same(
        evaluated, {k[len("metric.") :]: v for k, v in row.items() if k.startswith("metric.")}
    )
