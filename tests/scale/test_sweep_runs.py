"""Sweeps: failures recorded, 1 vs 2 workers identical, resume, shards, spec validation."""

import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from quadsim.analysis.metrics import compute_metrics
from quadsim.analysis.sweep import load_sweep_spec, merge_shards, run_sweep
from quadsim.errors import ConfigError
from quadsim.sim.telemetry import Telemetry

SPEC = """\
name: mini
base: hover
overrides: [duration=0.3, sensors.position_std=0.002]
controllers: [ladrc, pid]
seeds: [0, 1]
grid:
  - {key: envelope.max_distance, values: [0.5, 100.0]}
"""
N_CASES = 2 * 2 * 2


@pytest.fixture
def spec(tmp_path: Path) -> Path:
    path = tmp_path / "mini.yaml"
    path.write_text(SPEC)
    return path


@pytest.mark.slow
def test_two_workers_give_the_same_table_and_failures_are_recorded(spec, tmp_path):
    one = run_sweep(spec, tmp_path / "w1", workers=1, progress=False)
    two = run_sweep(spec, tmp_path / "w2", workers=2, progress=False)
    table1 = (tmp_path / "w1" / "results.csv").read_text()
    assert table1 == (tmp_path / "w2" / "results.csv").read_text()
    assert one["runs"] == two["runs"] == N_CASES
    # Hover at 2 m is 2 m from the origin: max_distance 0.5 m must diverge, 100 m must not.
    rows = [json.loads(x) for x in (tmp_path / "w1" / "cases.jsonl").read_text().splitlines()]
    for row in rows:
        expected = "diverged" if row["param.envelope.max_distance"] == 0.5 else "ok"
        assert row["status"] == expected, row["reason"]
    assert one["status_counts"] == {"diverged": 4, "ok": 4}
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(isinstance(r["metric.channels.z.rmse"], float) for r in ok)
    assert one["controllers"]["pid"]["success_rate"] == 0.5
    # Worst cases first are the failures, each with a command that names its overrides.
    assert all(w["status"] == "diverged" for w in one["worst"][:4])
    words = shlex.split(one["worst"][0]["command"])
    assert words[:3] == ["quadsim", "scenario", "hover"]
    assert "envelope.max_distance=0.5" in words


def test_an_interrupted_sweep_resumes_without_redoing_cases(spec, tmp_path):
    full = run_sweep(spec, tmp_path / "full", workers=1, progress=False)
    out = tmp_path / "resumed"
    out.mkdir()
    lines = (tmp_path / "full" / "cases.jsonl").read_text().splitlines()
    # Interrupted after three cases, the fourth torn mid-write.
    (out / "cases.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])
    again = run_sweep(spec, out, workers=1, progress=False)
    assert (again["reused"], again["ran"]) == (3, N_CASES - 3)
    assert full["ran"] == N_CASES
    table = (out / "results.csv").read_text()
    assert table == (tmp_path / "full" / "results.csv").read_text()
    done = run_sweep(spec, out, workers=1, progress=False)
    assert (done["reused"], done["ran"]) == (N_CASES, 0)


def test_a_resume_reuses_no_row_that_other_code_or_parameters_computed(tmp_path, monkeypatch):
    """Rows are reused only for the same code and data: a parameter set file edited between
    the runs, or another code fingerprint, runs every case again."""
    from controllers.config import params_dir
    from quadsim.analysis import sweep

    params = tmp_path / "mine.yaml"
    params.write_text((params_dir() / "tuned.yaml").read_text())
    path = tmp_path / "p.yaml"
    path.write_text(SPEC.replace("overrides: [", f"overrides: [controller.parameters={params}, "))
    out = tmp_path / "out"
    assert run_sweep(path, out, workers=1, progress=False)["ran"] == N_CASES
    assert run_sweep(path, out, workers=1, progress=False)["reused"] == N_CASES
    params.write_text(params.read_text() + "\n# edited\n")
    assert (run_sweep(path, out, workers=1, progress=False)["ran"]) == N_CASES
    monkeypatch.setattr(sweep, "code_fingerprint", lambda: "another version")
    again = run_sweep(path, out, workers=1, progress=False)
    assert (again["reused"], again["ran"]) == (0, N_CASES)


def test_shards_merge_into_the_full_table(spec, tmp_path):
    run_sweep(spec, tmp_path / "full", workers=1, progress=False)
    shards = [tmp_path / f"s{i}" for i in range(3)]
    counts = [
        run_sweep(spec, d, shard=(i, 3), progress=False)["runs"] for i, d in enumerate(shards)
    ]
    assert sum(counts) == N_CASES and min(counts) >= 2
    merge_shards(spec, shards, tmp_path / "merged")
    merged = (tmp_path / "merged" / "results.csv").read_text()
    assert merged == (tmp_path / "full" / "results.csv").read_text()


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("base: hover\nseeds: []\n", "at least one seed"),
        ("base: hover\ngird: []\n", "did you mean"),
        ("base: hover\nsamples: {count: 2, parameters: [{type: gauss, key: a}]}\n", "gauss"),
        ("base: hover\ngrid: [{key: deck.rol_deg, values: [1.0]}]\n", "rol_deg"),
    ],
)
def test_a_bad_spec_is_a_config_error(tmp_path, text, needle):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=needle):
        run_sweep(path, tmp_path / "out", progress=False)
    assert not (tmp_path / "out" / "cases.jsonl").exists()


def test_samples_are_seeded_and_packaged_specs_load():
    root = Path(__file__).resolve().parents[2] / "scenarios" / "sweeps"
    specs = sorted(root.glob("*.yaml"))
    assert specs
    for path in specs:
        spec, base = load_sweep_spec(path)
        assert spec.seeds and str(base)


def test_rerun_command_reproduces_the_case(spec, tmp_path):
    summary = run_sweep(spec, tmp_path / "w", progress=False)
    ok = next(w for w in summary["worst"] if w["status"] == "ok")
    words = shlex.split(ok["command"])[1:]
    cli = Path(sys.executable).with_name("quadsim")
    run = subprocess.run(
        [str(cli), *words, "--out", str(tmp_path / "rerun"), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    rows = [json.loads(x) for x in (tmp_path / "w" / "cases.jsonl").read_text().splitlines()]
    row = next(r for r in rows if r["index"] == ok["index"])
    tel = Telemetry.load(tmp_path / "rerun" / "telemetry.npz")
    assert tel.rows == 300
    # Same run: the same metric to the last bit (rmse needs no windows or limits).
    assert compute_metrics(tel)["channels"]["z"]["rmse"] == row["metric.channels.z.rmse"]


def test_vectorised_batches_give_the_one_by_one_table_to_round_off(spec, tmp_path, monkeypatch):
    import csv
    import math

    import quadsim.analysis.sweep

    spec.write_text(SPEC.replace("seeds: [0, 1]", "seeds: [0, 1, 2]"))
    one = run_sweep(spec, tmp_path / "single", workers=1, progress=False)

    def no_fallback(*args):
        raise AssertionError("a batch fell back to one-by-one runs")

    monkeypatch.setattr(quadsim.analysis.sweep, "run_case", no_fallback)  # premise: batched
    batched = run_sweep(spec, tmp_path / "batched", workers=1, progress=False, batch=4)
    assert batched["status_counts"] == one["status_counts"] == {"diverged": 6, "ok": 6}
    tables = [tmp_path / d / "results.csv" for d in ("single", "batched")]
    rows = [list(csv.DictReader(t.open())) for t in tables]
    assert [r.keys() for r in rows[0]] == [r.keys() for r in rows[1]]
    compared = 0
    for a, b in zip(*rows, strict=True):
        for key, x in a.items():
            try:
                xf, yf = float(x), float(b[key])
            except ValueError:  # text columns (ids, status, reason) are equal exactly
                assert x == b[key], key
                continue
            if math.isfinite(xf):
                assert yf == pytest.approx(xf, rel=1e-9, abs=1e-9), key
                compared += 1
    assert compared > 100  # premise: the metrics were really compared
