"""Sweeps on a Dask cluster: the local run's table, failures recorded, resume, bad schedulers."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from quadsim.analysis.sweep import run_sweep
from quadsim.cli.main import main
from quadsim.errors import ConfigError

SPEC = """\
name: mini_dask
base: hover
overrides: [duration=0.3, sensors.position_std=0.002]
controllers: [ladrc, pid]
seeds: [0, 1, 2]
grid:
  - {key: envelope.max_distance, values: [0.5, 100.0]}
"""
N_CASES = 2 * 3 * 2
CLI = str(Path(sys.executable).with_name("quadsim"))


@pytest.fixture(scope="module")
def scheduler():
    """The address of a local Dask cluster of two single-threaded worker processes."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def spec(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("spec") / "mini_dask.yaml"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def local(spec, tmp_path_factory) -> Path:
    """The same sweep run here, in this process: the expected table."""
    out = tmp_path_factory.mktemp("local")
    run_sweep(spec, out, workers=1, progress=False)
    return out


def test_without_distributed_the_scheduler_asks_for_the_extra(spec, tmp_path, monkeypatch):
    # First in the file: no cluster of this module is running yet to miss its package.
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    with pytest.raises(ConfigError, match=r"install quadsim\[cluster\]"):
        run_sweep(spec, tmp_path / "o", scheduler="local:2", progress=False)
    assert not (tmp_path / "o").exists()


def test_help_documents_the_scheduler(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["sweep", "--help"])
    assert stop.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--scheduler ADDRESS" in text and "tcp://HOST:PORT" in text and "local:N" in text


@pytest.mark.parametrize(
    ("value", "needle"),
    [
        ("foo", "got 'foo', expected the address of a running Dask scheduler"),
        ("local:0", "got 'local:0'"),
        ("tcp://127.0.0.1", "missing port number"),
        ("xyz://host:1", "unknown address scheme 'xyz'"),
    ],
)
def test_a_badly_spelled_scheduler_is_a_config_error(spec, tmp_path, capsys, value, needle):
    pytest.importorskip("distributed")
    code = main(["sweep", str(spec), "--scheduler", value, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2
    assert needle in " ".join(err.split()) and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_an_unreachable_scheduler_is_a_config_error_not_a_hang(spec, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "o"
    command = [CLI, "sweep", str(spec), "--scheduler", "tcp://127.0.0.1:1", "--out", str(out)]
    run = subprocess.run(
        [*command, "--scheduler-timeout", "1"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert run.returncode == 2
    paragraph = " ".join(run.stderr.split())
    assert paragraph.startswith("quadsim: error: --scheduler: cannot reach a Dask scheduler")
    assert "'tcp://127.0.0.1:1' within 1 s" in paragraph
    assert "\n\n" not in run.stderr.strip() and "Traceback" not in run.stderr
    assert not out.exists()


def test_the_cluster_gives_the_local_table_and_records_divergence(spec, local, scheduler, tmp_path):
    summary = run_sweep(spec, tmp_path, scheduler=scheduler, progress=False)
    assert (tmp_path / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    assert (tmp_path / "summary.json").read_bytes() == (local / "summary.json").read_bytes()
    assert (summary["runs"], summary["ran"]) == (N_CASES, N_CASES)
    # Hover at 2 m is 2 m from the origin: max_distance 0.5 m must diverge, 100 m must not.
    rows = [json.loads(x) for x in (tmp_path / "cases.jsonl").read_text().splitlines()]
    assert len(rows) == N_CASES
    for row in rows:
        expected = "diverged" if row["param.envelope.max_distance"] == 0.5 else "ok"
        assert row["status"] == expected, row["reason"]


def test_an_interrupted_sweep_resumes_on_the_cluster(spec, local, scheduler, tmp_path):
    lines = (local / "cases.jsonl").read_text().splitlines()
    # Interrupted after five cases, the sixth torn mid-write.
    (tmp_path / "cases.jsonl").write_text("\n".join(lines[:5]) + "\n" + lines[5][:40])
    again = run_sweep(spec, tmp_path, scheduler=scheduler, progress=False)
    assert (again["reused"], again["ran"]) == (5, N_CASES - 5)
    log = (tmp_path / "cases.jsonl").read_text().splitlines()
    assert log[:5] == lines[:5] and len(log) == N_CASES
    assert (tmp_path / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    done = run_sweep(spec, tmp_path, scheduler=scheduler, progress=False)
    assert (done["reused"], done["ran"]) == (N_CASES, 0)


@pytest.mark.slow
def test_the_command_line_runs_on_a_scheduler_and_on_local_n(spec, local, scheduler, tmp_path):
    for name, value in [("remote", scheduler), ("local", "local:2")]:
        out = tmp_path / name
        run = subprocess.run(
            [CLI, "sweep", str(spec), "--scheduler", value, "--out", str(out), "--quiet"],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert run.returncode == 1, run.stderr  # the diverging cases fail the sweep
        assert "Traceback" not in run.stderr
        assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
