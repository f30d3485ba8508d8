"""Export round trips: CSV, MATLAB .mat and Parquet read back equal to the telemetry."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

import quadsim
from quadsim.errors import ConfigError
from quadsim.sim.telemetry import COLUMNS, Telemetry
from quadsim.sinks.export import (
    COMPONENTS,
    add_export_command,
    export_run,
    flat_columns,
    run_export,
)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run")
    result = quadsim.run("tilted_deck", duration=2.5, out=out)  # the pivot lifts off at ~2 s
    assert result.liftoff_time is not None  # the airborne column holds both values
    return out


@pytest.fixture(scope="module")
def telemetry(run_dir: Path) -> Telemetry:
    return Telemetry.load(run_dir / "telemetry.npz")


def test_flat_names_cover_every_value_once(telemetry: Telemetry) -> None:
    flat = flat_columns(telemetry)
    width = sum(int(np.prod(c.shape)) for c in COLUMNS.values()) + len(telemetry.internal_names)
    assert len(flat) == width
    assert {"position_x", "quaternion_w", "deck_pose_heave", "internal.x.z3"} <= set(flat)
    assert flat["deck_pose_roll"][1] == "rad" and flat["deck_pose_heave"][1] == "m"
    assert all(len(COMPONENTS[n]) == COLUMNS[n].shape[0] for n in COMPONENTS)


def test_csv_round_trip(run_dir: Path, telemetry: Telemetry) -> None:
    path = export_run(run_dir, "csv")
    lines = path.read_text().splitlines()
    names, units = lines[0].split(","), lines[1].split(",")
    values = np.loadtxt(path, delimiter=",", skiprows=2)
    assert values.shape == (telemetry.rows, len(names))
    assert units[names.index("velocity_z")] == "m/s"
    for i, (name, (expected, _)) in enumerate(flat_columns(telemetry).items()):
        assert names[i] == name
        np.testing.assert_array_equal(values[:, i], expected.astype(float), err_msg=name)


def test_mat_round_trip(run_dir: Path, telemetry: Telemetry) -> None:
    io = pytest.importorskip("scipy.io")
    path = export_run(run_dir, "mat", out=run_dir / "t.mat")
    mat = io.loadmat(path)
    for name in COLUMNS:
        expected = telemetry[name].reshape(telemetry.rows, -1)
        np.testing.assert_array_equal(mat[name].astype(expected.dtype), expected, err_msg=name)
    np.testing.assert_array_equal(mat["internals"], telemetry["internals"])
    names = [str(n[0]) for n in mat["internal_names"].ravel()]
    assert names == list(telemetry.internal_names)
    assert str(mat["units"]["position"][0, 0][0]) == "m"
    assert str(mat["run"]["scenario"][0, 0][0]) == "tilted_deck"


def test_parquet_round_trip(run_dir: Path, telemetry: Telemetry) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    table = pq.read_table(export_run(run_dir, "parquet"))
    for name, (expected, unit) in flat_columns(telemetry).items():
        np.testing.assert_array_equal(table.column(name).to_numpy(), expected, err_msg=name)
        assert table.schema.field(name).metadata[b"unit"].decode() == unit
    assert json.loads(table.schema.metadata[b"seed"]) == 0


def test_cli_command(run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    add_export_command(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["export", str(run_dir), "--format", "csv", "--out", "x.csv"])
    target = run_dir / "x.csv"
    args.out = target
    assert run_export(args) == 0
    assert target.is_file() and str(target) in capsys.readouterr().out


def test_unknown_format_and_missing_run_are_config_errors(tmp_path: Path, run_dir: Path) -> None:
    with pytest.raises(ConfigError, match="unknown export format"):
        export_run(run_dir, "xlsx")
    with pytest.raises(ConfigError, match=r"no telemetry\.npz"):
        export_run(tmp_path, "csv")


def test_internal_columns_carry_units(run_dir: Path, telemetry: Telemetry) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    io = pytest.importorskip("scipy.io")
    expected = {"internal.x.z3": "m/s^2", "internal.pitch.kp": "1/s^2", "internal.thrust": "N"}
    lines = export_run(run_dir, "csv").read_text().splitlines()
    units = dict(zip(lines[0].split(","), lines[1].split(","), strict=True))
    table = pq.read_table(export_run(run_dir, "parquet"))
    for name, unit in expected.items():
        assert units[name] == unit, name
        assert table.schema.field(name).metadata[b"unit"].decode() == unit, name
    mat = io.loadmat(export_run(run_dir, "mat", out=run_dir / "units.mat"))
    mat_units = [str(u[0]) if u.size else "" for u in mat["internal_units"].ravel()]
    assert len(mat_units) == len(telemetry.internal_names)
    assert mat_units[telemetry.internal_names.index("yaw.z3")] == "rad/s^2"
    assert mat_units[telemetry.internal_names.index("phase")] == ""
