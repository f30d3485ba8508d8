"""``python -m bench.envs`` in a tiny configuration writes the JSON it documents (structure
and finite positive rates only, no timing asserted)."""

import json
import math

import pytest

pytest.importorskip("gymnasium")

from bench.envs import main


def test_bench_envs_writes_its_json(tmp_path, capsys) -> None:
    path = tmp_path / "envs.json"
    argv = ["--steps", "20", "--sync", "2", "--vector", "3", "--vector-steps", "3"]
    assert main([*argv, "--repeat", "1", "--json", str(path)]) == 0
    r = json.loads(path.read_text())
    for key in ("raw_steps_per_s", "single_physics_steps_per_s", "single_over_raw",
                "sync_env_steps_per_s", "vector_env_steps_per_s", "vector_over_single",
                "vector_threads_over_single"):  # fmt: skip
        assert math.isfinite(r[key]) and r[key] > 0, key
    assert r["vector_worlds"] == 3 and len(r["load_before"]) == 3
    assert "x raw" in capsys.readouterr().out
