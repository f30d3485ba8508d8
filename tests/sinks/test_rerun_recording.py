"""The rerun recording, read back with rerun's own reader and ``rerun rrd verify``.

Telemetry comes from a real closed-loop run flown by a tiny controller defined
here (constant thrust, internals that are known functions of time), so the expectations are
analytic: the injected disturbance is a 2 N force and a 0.04 N m yaw torque in [0.5, 1.5) s
on a 2 kg vehicle with Izz = 0.8 kg m^2 (Qiao et al. 2022, Table 1), i.e. 1 m/s^2 and
0.05 rad/s^2 as channel accelerations.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from controllers.vehicle import VehicleParams
from quadsim.cli.sinks import load_run, viewer_executable
from quadsim.config.scenario import load_scenario
from quadsim.sim.run import run_one
from quadsim.sim.telemetry import Telemetry
from quadsim.sinks.outputs import write_run
from quadsim.sinks.recording import THRUST_ARROW_SCALE, stream_recording, write_recording

FORCE_X = 2.0
"""N, disturbance force along world x in [0.5, 1.5) s."""
TORQUE_Z = 0.04
"""N m, disturbance torque about world z in the same window."""


class _ConstantThrust:
    """Every rotor at 1.02 x hover thrust: lifts off, climbs, stays level (equal thrusts,
    equal principal inertias, wrenches at the COM), drifts in x and spins in yaw under the
    disturbance. Its internals are known functions of time."""

    dt = 1e-3
    internal_names = ("x.z1", "x.z3", "yaw.z3", "x.kp", "x.kd", "thrust")

    def __init__(self) -> None:
        self._thrust = 1.02 * VehicleParams().hover_thrust
        self._t = 0.0

    def reset(self, measurement, reference) -> None:
        self._t = 0.0

    def update(self, t, measurement, reference) -> np.ndarray:
        self._t = t
        return np.full(4, self._thrust)

    def internals(self) -> np.ndarray:
        t = self._t
        return np.array([t, 0.5 * t, -t, 3.0, 4.0, 4 * self._thrust])


DOCUMENT = {
    "name": "sink_test",
    "duration": 2.0,
    "deck": {"enabled": True, "motion": {"heave": [{"amplitude": 0.05, "period": 1.0}]}},
    "initial": {"on_deck": True},
    "controller": {"rate": 1000.0},
    "disturbances": [
        {
            "type": "constant",
            "start": 0.5,
            "end": 1.5,
            "force": [FORCE_X, 0.0, 0.0],
            "torque": [0.0, 0.0, TORQUE_Z],
        }
    ],
}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scenario, document = load_scenario(DOCUMENT)
    result = run_one(scenario, _ConstantThrust())
    assert result.status == "ok", result.reason
    out = tmp_path_factory.mktemp("run")
    write_run(result, document, out)
    telemetry, scenario = load_run(out)
    write_recording(telemetry, scenario, out / "run.rrd", scene_rate=50.0)
    return out


@pytest.fixture(scope="module")
def telemetry(run_dir: Path) -> Telemetry:
    return Telemetry.load(run_dir / "telemetry.npz")


@pytest.fixture(scope="module")
def chunks(run_dir: Path) -> dict[str, list[pa.RecordBatch]]:
    """Record batches of the recording store, by entity path (static chunks under '<path>!')."""
    out: dict[str, list[pa.RecordBatch]] = {}
    for chunk in RrdReader(run_dir / "run.rrd").stream().to_chunks():
        key = chunk.entity_path + ("!" if chunk.is_static else "")
        out.setdefault(key, []).append(chunk.to_record_batch())
    return out


def _at(chunks, entity: str, component: str, t: float):
    """Value of ``component`` on ``entity`` at sim_time ``t`` (exact row)."""
    table = pa.Table.from_batches(chunks[entity])
    times = table.column("sim_time").cast(pa.int64()).to_numpy()
    rows = np.flatnonzero(times == round(t * 1e9))
    assert rows.size == 1, f"{entity}: {rows.size} rows at t = {t}"
    return table.column(component)[int(rows[0])].as_py()


def _series(chunks, entity: str, t: float) -> dict[str, float]:
    names = pa.Table.from_batches(chunks[entity + "!"]).column("SeriesLines:names")[0].as_py()
    values = _at(chunks, entity, "Scalars:scalars", t)
    return dict(zip(names, values, strict=True))


def test_rerun_verifies_the_file(run_dir: Path) -> None:
    viewer = viewer_executable()
    assert viewer is not None, "the rerun CLI ships with rerun-sdk"
    done = subprocess.run(
        [viewer, "rrd", "verify", str(run_dir / "run.rrd")], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr


def test_one_recording_one_blueprint_and_the_timelines(run_dir: Path, chunks) -> None:
    reader = RrdReader(run_dir / "run.rrd")
    assert len(reader.recordings()) == 1
    assert len(reader.blueprints()) == 1
    for entity in ("/world/vehicle", "/channels/z/tracking", "/rotors/force"):
        schema = chunks[entity][0].schema
        assert pa.types.is_duration(schema.field("sim_time").type)
        assert pa.types.is_integer(schema.field("step").type)


def test_expected_entities_are_there(chunks) -> None:
    expected = [
        "/world/vehicle",
        "/world/vehicle/thrust",
        "/world/deck",
        "/world/disturbance",
        "/world/path/flown!",
        "/world/path/reference!",
        "/world/vehicle/body!",
        "/world/vehicle/rotors!",
        "/rotors/force",
        "/rotors/command",
        "/status/state",
        "/events",
    ]
    for ch in ("x", "y", "z", "roll", "pitch", "yaw"):
        expected += [f"/channels/{ch}/tracking", f"/channels/{ch}/disturbance"]
    expected += ["/channels/x/gains"]
    missing = [e for e in expected if e not in chunks]
    assert not missing, missing


def test_values_match_the_telemetry_at_sampled_times(chunks, telemetry: Telemetry) -> None:
    # Premise of the quaternion check: level flight with a yaw that has grown.
    assert np.abs(telemetry["euler"][:, :2]).max() < 1e-9
    assert telemetry["euler"][1960, 2] > 0.01
    for t in (0.2, 1.0, 1.96):
        k = round(t / 1e-3)
        assert telemetry["time"][k] == pytest.approx(t)
        z = _series(chunks, "/channels/z/tracking", t)
        assert z["actual"] == telemetry["position"][k, 2]
        assert z["reference"] == telemetry["reference_position"][k, 2]
        x = _series(chunks, "/channels/x/tracking", t)
        assert x["observer z1"] == pytest.approx(t)  # the controller's x.z1 is t
        pose = _at(chunks, "/world/vehicle", "Transform3D:translation", t)[0]
        np.testing.assert_allclose(pose, telemetry["position"][k], rtol=1e-6, atol=1e-7)
        # rerun stores (x, y, z, w); the vehicle is level, so it is a pure yaw rotation.
        yaw = telemetry["euler"][k, 2]
        quat = _at(chunks, "/world/vehicle", "Transform3D:quaternion", t)[0]
        np.testing.assert_allclose(
            np.abs(quat), np.abs([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)]), atol=1e-6
        )
        deck = _at(chunks, "/world/deck", "Transform3D:translation", t)[0]
        assert deck[2] == pytest.approx(0.5 + telemetry["deck_pose"][k, 0], abs=1e-6)
        arrows = np.array(_at(chunks, "/world/vehicle/thrust", "Arrows3D:vectors", t))
        np.testing.assert_allclose(
            arrows[:, 2], THRUST_ARROW_SCALE * telemetry["rotor_force"][k], rtol=1e-6
        )


def test_z3_is_plotted_against_the_injected_disturbance(chunks) -> None:
    mass, izz = VehicleParams().mass, VehicleParams().inertia[2]
    for t, on in ((0.3, False), (1.0, True), (1.8, False)):
        x = _series(chunks, "/channels/x/disturbance", t)
        assert x["observer z3"] == pytest.approx(0.5 * t)
        assert x["true injected"] == pytest.approx(FORCE_X / mass if on else 0.0, abs=1e-12)
        yaw = _series(chunks, "/channels/yaw/disturbance", t)
        assert yaw["observer z3"] == pytest.approx(-t)
        assert yaw["true injected"] == pytest.approx(TORQUE_Z / izz if on else 0.0, abs=1e-9)


def test_scene_is_decimated_and_plots_are_not(chunks, telemetry: Telemetry) -> None:
    def rows(entity: str) -> int:
        return sum(b.num_rows for b in chunks[entity])

    assert rows("/channels/z/tracking") == telemetry.rows == 2000
    assert rows("/world/vehicle") == 2000 // 20  # 50 Hz out of 1 kHz


def test_events_mark_liftoff_and_the_disturbance_window(chunks) -> None:
    table = pa.Table.from_batches(chunks["/events"])
    times = table.column("sim_time").cast(pa.int64()).to_numpy() / 1e9
    texts = [t[0] if isinstance(t, list) else t for t in table.column("TextLog:text").to_pylist()]
    events = dict(zip(texts, times, strict=True))
    assert "lift-off" in events
    on = next(k for k in events if k.startswith("disturbance on"))
    assert events[on] == pytest.approx(0.5)
    assert events["disturbance off"] == pytest.approx(1.5)


def test_default_blueprint_is_embedded(run_dir: Path) -> None:
    reader = RrdReader(run_dir / "run.rrd")
    views: dict[str, tuple[str, str]] = {}
    shares = []
    for chunk in reader.stream(store=reader.blueprints()[0]).to_chunks():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "ViewBlueprint:class_identifier" in names:
            kind = batch.column("ViewBlueprint:class_identifier")[0].as_py()[0]
            origin = batch.column("ViewBlueprint:space_origin")[0].as_py()[0]
            views[origin] = kind
        if "ContainerBlueprint:col_shares" in names:
            shares.append(batch.column("ContainerBlueprint:col_shares")[0].as_py())
    assert views["world"] == "3D"
    for ch in ("x", "y", "z", "roll", "pitch", "yaw"):
        assert views[f"channels/{ch}/tracking"] == "TimeSeries"
        assert views[f"channels/{ch}/disturbance"] == "TimeSeries"
    assert views["rotors/force"] == "TimeSeries"
    assert [3.0, 2.0] in shares  # the 3-D scene takes the larger share


def _synthetic(n: int) -> Telemetry:
    """``n`` rows at 1 kHz of a helix, constant rotor forces and internals equal to t."""
    tel = Telemetry(n, _ConstantThrust.internal_names)
    tel.rows = n
    t = np.arange(n) * 1e-3
    tel.columns["time"][:] = t
    tel.columns["quaternion"][:, 0] = 1.0
    tel.columns["position"][:] = np.column_stack([np.sin(t), np.cos(t), t])
    tel.columns["rotor_force"][:] = 4.9
    tel.columns["internals"][:] = t[:, None]
    return tel


def test_a_long_run_is_written_in_as_many_calls_as_a_short_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Whole columns go to rerun at once: a 30 s run at 1 kHz takes no more ``log`` or
    ``send_columns`` calls than a 0.3 s one (a per-row loop would take 100x more)."""
    scenario, _ = load_scenario(DOCUMENT)
    calls: list[str] = []
    for method in ("log", "send_columns"):
        original = getattr(rr.RecordingStream, method)

        def counted(self, *args, _original=original, _method=method, **kwargs):
            calls.append(_method)
            return _original(self, *args, **kwargs)

        monkeypatch.setattr(rr.RecordingStream, method, counted)
    counts = []
    for n in (300, 30_000):
        calls.clear()
        write_recording(_synthetic(n), scenario, tmp_path / f"{n}.rrd")
        counts.append((calls.count("log"), calls.count("send_columns")))
        assert (tmp_path / f"{n}.rrd").stat().st_size > 0
    assert counts[0] == counts[1]
    assert counts[0][1] > 0  # premise: the columns were counted


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.filterwarnings("ignore:RRD file has no footer")
def test_streams_to_a_viewer_address(run_dir: Path, tmp_path: Path) -> None:
    """--rerun-connect: a rerun server saving what it receives gets the whole recording."""
    port, received = _free_port(), tmp_path / "received.rrd"
    server = subprocess.Popen(
        [viewer_executable(), "--port", str(port), "--save", str(received)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 20.0
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                assert time.monotonic() < deadline, "the rerun server did not start"
                time.sleep(0.05)
        telemetry, scenario = load_run(run_dir)
        stream_recording(telemetry, scenario, connect=f"127.0.0.1:{port}")
        size = -1
        while size != (size := received.stat().st_size if received.exists() else 0):
            assert time.monotonic() < deadline, "nothing arrived"
            time.sleep(0.3)
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(10)
    entities = {c.entity_path for c in RrdReader(received).stream().to_chunks()}
    assert {"/world/vehicle", "/channels/z/disturbance", "/events"} <= entities
