"""Run folders: checked before simulating, locked while written, sealed last, refused when
damaged or incomplete by every reader (export, render, view), and sweeps' folders likewise."""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import signal
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from cli_checks import assert_user_error, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from quadsim.cli.main import main
from quadsim.errors import ConfigError
from quadsim.sim.telemetry import Telemetry
from quadsim.sinks import run_folder

HOVER = ["scenario", "hover", "--duration", "0.05", "--quiet"]
READERS = (["export"], ["render"], ["view"])


def _copy(pristine: Path, tmp: Path) -> Path:
    target = tmp / "copy"
    shutil.copytree(pristine, target)
    return target


# ---------------------------------------------------------------- output paths, up front
def _place_file(tmp: Path) -> str:
    (tmp / "f").write_text("x")
    return str(tmp / "f")


def _place_under_file(tmp: Path) -> str:
    return str(Path(_place_file(tmp)) / "run")


def _place_long(tmp: Path) -> str:
    return str(tmp / ("n" * 300))


def _place_not_a_run(tmp: Path) -> str:
    (tmp / "mine").mkdir()
    (tmp / "mine" / "notes.txt").write_text("keep me")
    return str(tmp / "mine")


@pytest.mark.parametrize(
    ("place", "fragment"),
    [
        (_place_file, "is a file"),
        (_place_under_file, "which is a file"),
        (lambda tmp: "/dev/null", "is a file (or device)"),
        (lambda tmp: "/sys/quadsim-run", "cannot be created or written"),  # read-only, even as root
        (_place_long, "too long"),
        (_place_not_a_run, "holds no quadsim run"),
    ],
)
def test_unusable_out_is_refused_before_simulating(
    tmp_path: Path, capsys, monkeypatch, place: Callable[[Path], str], fragment: str
) -> None:
    monkeypatch.setattr("quadsim.sim.run.run", _never_called)
    out = place(tmp_path)
    code, err = run_cli([*HOVER, "--out", out], capsys)
    assert_user_error(code, err, fragment, "--out")


def _never_called(*args, **kwargs):
    raise AssertionError("simulated although the output folder was refused")


def test_existing_run_is_refused_unless_overwrite(
    pristine_run: Path, tmp_path: Path, capsys
) -> None:
    out = _copy(pristine_run, tmp_path)  # a finished run of HOVER
    first = (out / "complete.json").read_text()
    code, err = run_cli([*HOVER, "--out", str(out), "--seed", "1"], capsys)
    assert_user_error(code, err, "already holds a run", "--overwrite")
    assert (out / "complete.json").read_text() == first
    assert run_cli([*HOVER, "--out", str(out), "--seed", "1", "--overwrite"], capsys)[0] == 0
    assert json.loads((out / "run.json").read_text())["seed"] == 1
    run_folder.read_run(out)


def test_a_folder_being_written_is_locked(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run"
    out.mkdir()
    fd = os.open(out / ".lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        os.write(fd, b"4242\n")
        code, err = run_cli([*HOVER, "--out", str(out), "--overwrite"], capsys)
        assert_user_error(code, err, "being written by another quadsim process", "4242")
    finally:
        os.close(fd)
    assert sorted(p.name for p in out.iterdir()) == [".lock"]


def test_too_little_free_space_is_refused_up_front(tmp_path: Path, capsys, monkeypatch) -> None:
    usage = shutil.disk_usage(tmp_path)._replace(free=1_000_000)
    monkeypatch.setattr("quadsim.sinks.run_folder.shutil.disk_usage", lambda p: usage)
    monkeypatch.setattr("quadsim.sim.run.run", _never_called)
    code, err = run_cli([*HOVER, "--out", str(tmp_path / "run")], capsys)
    assert_user_error(code, err, "MB free")


def test_disk_full_while_writing_leaves_an_unsealed_folder(
    tmp_path: Path, capsys, monkeypatch
) -> None:
    def full(self, path):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(Telemetry, "save", full)
    out = tmp_path / "run"
    code, err = run_cli([*HOVER, "--out", str(out)], capsys)
    assert_user_error(code, err, "No space left on device", str(out))
    assert not (out / "complete.json").exists()


def test_scenario_names_cannot_escape_runs(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    for name in ("../escaped", "a/b", "/abs", ".hidden", "x" * 101):
        code, err = run_cli(["scenario", "hover", "--quiet", "--set", f"name={name}"], capsys)
        assert_user_error(code, err, "key 'name'")
    assert not list(tmp_path.iterdir())


def test_failure_in_the_first_period_still_writes_metrics_and_plots(tmp_path: Path, capsys):
    out = tmp_path / "run"
    code, err = run_cli([*HOVER, "--out", str(out), "--set", "envelope.max_distance=0.001"], capsys)
    assert code == 1 and "Traceback" not in err
    metrics = json.loads((out / "metrics.json").read_text())
    assert "at least two telemetry rows" in metrics["error"]
    assert list((out / "plots").glob("*.png"))
    assert run_folder.read_run(out).info["summary"]["status"] == "diverged"


# ------------------------------------------------------------ damaged or incomplete folders
def _npz(path: Path, **changes) -> None:
    with np.load(path / "telemetry.npz") as data:
        arrays = {k: data[k] for k in data.files}
    arrays.update(changes)
    arrays = {k: v for k, v in arrays.items() if v is not None}
    with open(path / "telemetry.npz", "wb") as fh:
        np.savez(fh, **arrays)


def _rows(path: Path) -> int:
    return json.loads((path / "run.json").read_text())["summary"]["rows"]


DAMAGE: dict[str, Callable[[Path], None]] = {
    "no marker": lambda p: (p / "complete.json").unlink(),
    "garbage marker": lambda p: (p / "complete.json").write_text("{"),
    "marker lists a missing file": lambda p: (p / "metrics.json").unlink(),
    "no run.json": lambda p: (p / "run.json").unlink(),
    "garbage run.json": lambda p: (p / "run.json").write_bytes(b"\x00\xff garbage"),
    "run.json not an object": lambda p: (p / "run.json").write_text("[1, 2]"),
    "run.json without document": lambda p: (p / "run.json").write_text('{"summary": {}}'),
    "no telemetry": lambda p: (p / "telemetry.npz").unlink(),
    "empty telemetry": lambda p: (p / "telemetry.npz").write_bytes(b""),
    "truncated telemetry": lambda p: (p / "telemetry.npz").write_bytes(
        (p / "telemetry.npz").read_bytes()[:500]
    ),
    "random-byte telemetry": lambda p: (p / "telemetry.npz").write_bytes(os.urandom(4096)),
    "object-array telemetry": lambda p: _npz(p, position=np.array([{"a": 1}] * _rows(p))),
    "missing column": lambda p: _npz(p, velocity=None),
    "ragged column": lambda p: _npz(p, velocity=np.zeros((_rows(p) - 1, 3))),
    "text column": lambda p: _npz(p, euler=np.full((_rows(p), 3), "x")),
    "rows disagree with run.json": lambda p: _npz(
        p, **{k: np.zeros((3, *s)) for k, s in (("time", ()), ("position", (3,)))}
    ),
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
@pytest.mark.parametrize("reader", READERS, ids=lambda r: r[0])
def test_every_reader_refuses_a_damaged_folder(
    pristine_run: Path, tmp_path: Path, capsys, damage: str, reader: list[str]
) -> None:
    folder = _copy(pristine_run, tmp_path)
    DAMAGE[damage](folder)
    code, err = run_cli([*reader, str(folder)], capsys)
    assert_user_error(code, err, "this run folder is damaged or incomplete", str(folder))


@settings(max_examples=max(5, settings.default.max_examples // 2))
@given(cut=st.integers(min_value=0, max_value=20_000), noise=st.binary(max_size=64))
def test_any_truncation_of_the_telemetry_is_refused(
    pristine_run: Path, tmp_path_factory, cut, noise
):
    folder = _copy(pristine_run, tmp_path_factory.mktemp("cut"))
    data = (folder / "telemetry.npz").read_bytes()
    if cut >= len(data) and not noise:
        return  # the intact file
    (folder / "telemetry.npz").write_bytes(data[:cut] + noise)
    with pytest.raises(ConfigError, match="damaged or incomplete"):
        run_folder.read_run(folder)


def test_interrupt_during_plotting_leaves_the_telemetry_sealed(
    tmp_path: Path, capsys, monkeypatch
) -> None:
    from quadsim.cli import signals

    def interrupted(*args, **kwargs):
        signals._received.append(signal.SIGINT)
        raise KeyboardInterrupt  # what SIGTERM or Ctrl-C raises while the plots are drawn

    monkeypatch.setattr("quadsim.analysis.compare.plot_run", interrupted)
    out = tmp_path / "run"
    code, _ = run_cli([*HOVER, "--out", str(out)], capsys)
    assert code == 130
    marker = json.loads((out / "complete.json").read_text())
    assert marker["files"] == ["telemetry.npz", "run.json", "metrics.json"]
    assert marker["interrupted"] == {"stage": "figures", "signal": "SIGINT"}
    monkeypatch.undo()
    run_folder.read_run(out)


# ----------------------------------------------------------------------------- sweeps
SPEC = "name: tiny\nbase: hover\noverrides: [duration=0.05]\ncontrollers: [ladrc]\nseeds: [0, 1]\n"


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(spec, out) of a finished two-case sweep."""
    root = tmp_path_factory.mktemp("sweep")
    spec = root / "spec.yaml"
    spec.write_text(SPEC)
    out = root / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    return spec, out


SWEEP_DAMAGE: dict[str, Callable[[Path], None]] = {
    "row not JSON": lambda p: _insert_line(p, "not json"),
    "row a list": lambda p: _insert_line(p, "[1, 2]"),
    "row without case_id": lambda p: _insert_line(p, '{"index": 0, "status": "ok"}'),
    "row with a text index": lambda p: _insert_line(
        p, '{"case_id": "x", "index": "0", "status": "ok"}'
    ),
}


def _insert_line(folder: Path, line: str) -> None:
    log = folder / "cases.jsonl"
    log.write_text(line + "\n" + log.read_text())


@pytest.mark.parametrize("damage", sorted(SWEEP_DAMAGE))
def test_resume_merge_and_plot_refuse_a_damaged_cases_log(
    finished_sweep: tuple[Path, Path], tmp_path: Path, capsys, damage: str
) -> None:
    spec, pristine = finished_sweep
    folder = _copy(pristine, tmp_path)
    SWEEP_DAMAGE[damage](folder)
    for argv in (
        ["sweep", str(spec), "--out", str(folder), "--quiet", "--workers", "1"],
        ["sweep", str(spec), "--merge", str(folder), "--out", str(tmp_path / "merged")],
        ["plot-sweep", str(folder)],
    ):
        code, err = run_cli(argv, capsys)
        assert_user_error(code, err, "this sweep folder is damaged or incomplete", "line 1")


def test_a_torn_last_row_is_dropped_and_rerun(
    finished_sweep: tuple[Path, Path], tmp_path: Path, capsys
) -> None:
    spec, pristine = finished_sweep
    folder = _copy(pristine, tmp_path)
    log = folder / "cases.jsonl"
    log.write_text(log.read_text()[:-20])  # killed while appending the second row
    argv = ["sweep", str(spec), "--out", str(folder), "--quiet", "--workers", "1"]
    assert main(argv) == 0
    assert "ran 1, reused 1" in capsys.readouterr().out
    assert len(log.read_text().splitlines()) == 2


@pytest.mark.parametrize(
    ("damage", "fragment"),
    [
        (lambda p: (p / "summary.json").unlink(), "no summary.json"),
        (lambda p: (p / "summary.json").write_text("[]"), "not a JSON object"),
        (lambda p: (p / "results.csv").write_text("a,b\n1,2,3\n"), "results.csv"),
    ],
)
def test_plot_sweep_refuses_an_unfinished_or_damaged_folder(
    finished_sweep: tuple[Path, Path], tmp_path: Path, capsys, damage, fragment: str
) -> None:
    folder = _copy(finished_sweep[1], tmp_path)
    damage(folder)
    code, err = run_cli(["plot-sweep", str(folder)], capsys)
    assert_user_error(code, err, "this sweep folder is damaged or incomplete", fragment)


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        ("worst: {metric: channels.z.rms}\n", "did you mean 'channels.z.rmse'"),
        ("controllers: [ladrc, RBF]\n", "did you mean 'rbf-adrc'"),
    ],
)
def test_sweep_spec_errors_are_found_before_any_case_runs(
    tmp_path: Path, capsys, monkeypatch, extra: str, fragment: str
) -> None:
    monkeypatch.setattr("quadsim.analysis.sweep.run_case", _never_called)
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace("controllers: [ladrc]\n", "") + extra)
    code, err = run_cli(["sweep", str(spec), "--out", str(tmp_path / "o"), "--quiet"], capsys)
    assert_user_error(code, err, fragment)
    assert not (tmp_path / "o").exists()


def test_a_shard_that_selects_no_case_is_refused(tmp_path: Path, capsys) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    argv = ["sweep", str(spec), "--out", str(tmp_path / "o"), "--quiet", "--shard", "5/7"]
    assert_user_error(*run_cli(argv, capsys), "selects no case")


@pytest.mark.parametrize(
    ("spec_text", "options", "fragment"),
    [
        ("name: ../../escape\nbase: hover\n", [], "key 'name'"),
        (SPEC, ["--workers", "100000"], "--workers"),
        (SPEC, ["--batch", "10000000"], "--batch"),
    ],
)
def test_sweeps_cannot_escape_runs_or_flood_the_machine(
    tmp_path: Path, capsys, monkeypatch, spec_text: str, options: list[str], fragment: str
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").write_text(spec_text)
    code, err = run_cli(["sweep", "spec.yaml", "--quiet", *options], capsys)
    assert_user_error(code, err, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spec.yaml"]
