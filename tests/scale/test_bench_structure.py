"""The benchmark runs in a tiny configuration and writes the JSON it documents (no timing
is asserted, only structure and that rates are positive and finite)."""

import json
import math

import pytest

from bench.run import CONTROLLERS, main


@pytest.mark.slow
def test_bench_writes_its_json(tmp_path, capsys):
    path = tmp_path / "bench.json"
    assert (
        main(
            [
                "--base",
                "hover",
                "--duration",
                "0.05",
                "--memory-duration",
                "0.05",
                "--batch",
                "2",
                "--workers",
                "1",
                "--repeat",
                "1",
                "--vector-batch",
                "3",
                "--vector-duration",
                "0.05",
                "--no-cold",
                "--single-duration",
                "0.05",
                "--json",
                str(path),
            ]
        )
        == 0
    )
    r = json.loads(path.read_text())
    assert set(r["raw_steps_per_s"]) == {"nstep_call", "python_loop"}
    assert set(r["closed_loop"]) == set(CONTROLLERS)
    for v in r["closed_loop"].values():
        assert v["status"] == "ok"
        assert math.isfinite(v["steps_per_s"]) and v["steps_per_s"] > 0
        # ratio is what it says: closed-loop over raw
        assert math.isclose(
            v["ratio_to_raw"], v["steps_per_s"] / r["raw_steps_per_s"]["nstep_call"]
        )
    assert r["memory"]["peak_rss_mib"] > 0
    assert r["batch"]["worlds"] == 2 and r["batch"]["one_loop_env_steps_per_s"] > 0
    assert set(r["single"]) == {"hover", "tilted_deck"}
    for x in r["single"].values():
        assert x["duration_s"] == 0.05
        assert math.isclose(x["ratio_to_raw"], x["steps_per_s"] / x["raw_steps_per_s"])
    v = r["vectorised"]
    assert v["worlds"] == 3 and v["statuses"] == ["ok"] and v["env_steps_per_s"] > 0
    assert math.isclose(v["ratio_to_goal"], v["env_steps_per_s"] / v["goal_env_steps_per_s"])
    assert math.isclose(
        v["loop_overhead"], v["batch_step_in_run_env_steps_per_s"] / v["env_steps_per_s"] - 1
    )
    assert r["startup"]["cold"] is None  # --no-cold
    warm = r["startup"]["warm"]
    assert 0 < warm["import_s"] + warm["first_run_s"] < warm["process_s"]
    assert "ratio/raw" in capsys.readouterr().out
