"""Rerun timeline recordings (``run.rrd``) written from finished telemetry.

:func:`write_recording` writes the file; :func:`stream_recording` sends the same data to a
viewer (spawned, or at an address). Everything is sent columnar (``send_columns``,
rerun-sdk 0.41), one chunk per entity, so a 30 s run at 1 kHz costs about 0.3 s
(tests/sinks/test_rerun_recording.py). Two timelines:
``sim_time`` (simulated seconds) and ``step`` (telemetry row index).

Entities (world frame z up, SI units, radians; rerun quaternions are (x, y, z, w)):

``world/vehicle``
    Pose over time (every ``scene_rate``-th sample). Children: ``body`` (hull box),
    ``arms``, ``rotors`` (discs coloured by spin direction), ``thrust`` (one arrow per rotor
    along body z, length :data:`THRUST_ARROW_SCALE` m/N times the produced force).
``world/deck``
    The deck's moving pose (top-surface centre, ``R = Ry(pitch) Rx(roll)``), child ``box``.
``world/path/flown``, ``world/path/reference``
    The whole flown and reference paths (static line strips).
``world/disturbance``
    The applied disturbance force at the COM, :data:`DISTURBANCE_ARROW_SCALE` m/N.
``channels/<c>/...`` for c in x, y, z, roll, pitch, yaw
    ``tracking`` (reference, actual, observer z1), ``rate`` (actual rate, z2),
    ``disturbance`` (z3 against the true injected disturbance as the channel acceleration),
    ``gains`` (Kp, Kd), ``output`` (u, u_applied and, with a network, u_robust, w_norm).
    A series appears only when the controller recorded it (``Telemetry.internal_names``).
``rotors/force``, ``rotors/command``
    Per rotor, N, with the thrust limits in realistic actuator mode.
``status/state``, ``status/deck_contact_force``, ``status/phase``
    Lift-off state and disturbance active (0/1); deck contact force, N; the recorded flight
    phase's number (``controllers.phase.Phase``). ``deck/pose`` (heave, roll, pitch);
    ``events``: each flight phase as it begins (its plain label, as the video's status
    line), lift-off, touch-downs and disturbance windows as text.

The default blueprint (:func:`default_blueprint`) is embedded in the file: the 3-D view
large on the left, channel plots in tabs beside it.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from controllers.config import CHANNELS
from controllers.phase import Phase
from controllers.vehicle import rotor_positions, spin_directions
from quadsim.config.scenario import Scenario
from quadsim.errors import QuadsimError
from quadsim.physics.conventions import euler_zyx_to_quat_wxyz, quat_wxyz_to_xyzw
from quadsim.physics.from_scenario import thrust_limits, true_vehicle_params, vehicle_params
from quadsim.sim.telemetry import Telemetry

__all__ = [
    "CHANNELS",
    "DISTURBANCE_ARROW_SCALE",
    "THRUST_ARROW_SCALE",
    "TIMELINE",
    "default_blueprint",
    "disturbance_windows",
    "grpc_url",
    "stream_recording",
    "true_disturbance",
    "write_recording",
]

TIMELINE = "sim_time"
"""Name of the simulated-time timeline (a duration, s); ``step`` is the row index."""

THRUST_ARROW_SCALE = 0.05
"""m of arrow per N of rotor thrust (hover, 4.9 N, draws a 0.245 m arrow)."""

DISTURBANCE_ARROW_SCALE = 0.1
"""m of arrow per N of disturbance force."""

STREAM_TIMEOUT = 10.0
"""s (wall clock) a stream waits for its viewer before giving up."""

DEFAULT_SCENE_RATE = 50.0
"""Hz at which the 3-D scene (poses, arrows) is sampled; plots keep every row."""

_LABELS = {
    "x": "x (m)",
    "y": "y (m)",
    "z": "z (m)",
    "roll": "roll φ (rad)",
    "pitch": "pitch θ (rad)",
    "yaw": "yaw ψ (rad)",
}
_HULL_HALF_SIZE = (0.09, 0.06, 0.04)
"""m, the hull box of models/quadrotor.xml."""
_PROP_RADIUS = 0.13
_PROP_HEIGHT = 0.02


@dataclass(frozen=True)
class _Series:
    """One time-series plot: an entity with one or more named lines."""

    path: str
    names: tuple[str, ...]
    values: np.ndarray
    """(rows, len(names))."""


def grpc_url(address: str) -> str:
    """A viewer address as rerun's gRPC URL: ``host:port`` becomes
    ``rerun+http://host:port/proxy``; a full ``rerun…://`` URL is kept."""
    if address.startswith("rerun"):
        return address
    return f"rerun+http://{address}/proxy"


def true_disturbance(telemetry: Telemetry, scenario: Scenario) -> np.ndarray:
    """The injected disturbance as each channel's acceleration, shape (rows, 6).

    Columns x, y, z: ``F / m`` (m/s², world frame); roll, pitch, yaw: the torque in the body
    frame divided by the principal inertia (rad/s², ``tau_b = R^T tau``), which is what the
    attitude channels' observers estimate under the cascade's small-angle model
    (Qiao et al. 2022, Eq. 9).
    """
    params = true_vehicle_params(scenario)
    force = telemetry["disturbance_force"]
    torque = telemetry["disturbance_torque"]
    q = telemetry["quaternion"]
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, v = q[:, :1], -q[:, 1:]
    t = 2.0 * np.cross(v, torque)
    torque_body = torque + w * t + np.cross(v, t)
    return np.hstack([force / params.mass, torque_body / np.asarray(params.inertia)])


def disturbance_windows(telemetry: Telemetry) -> list[tuple[float, float | None]]:
    """(start, end) in s of each stretch of rows with a non-zero disturbance wrench.

    ``end`` is the time of the first row without it, None if it lasts to the last row.
    """
    active = _disturbance_active(telemetry)
    time = telemetry["time"]
    edges = np.flatnonzero(np.diff(active.astype(np.int8)))
    windows: list[tuple[float, float | None]] = []
    start = 0.0 if active.size and active[0] else None
    for i in edges:
        if active[i + 1]:
            start = float(time[i + 1])
        else:
            windows.append((float(start), float(time[i + 1])))
            start = None
    if start is not None:
        windows.append((start, None))
    return windows


def _disturbance_active(telemetry: Telemetry) -> np.ndarray:
    wrench = np.hstack([telemetry["disturbance_force"], telemetry["disturbance_torque"]])
    return np.any(wrench != 0.0, axis=1)


def _internal(telemetry: Telemetry, name: str) -> np.ndarray | None:
    return telemetry.internal(name) if name in telemetry.internal_names else None


def _channel_series(telemetry: Telemetry, scenario: Scenario) -> list[_Series]:
    actual = np.hstack([telemetry["position"], telemetry["euler"]])
    rate = np.hstack([telemetry["velocity"], telemetry["euler_rates"]])
    truth = true_disturbance(telemetry, scenario)
    reference = {
        "x": telemetry["reference_position"][:, 0],
        "y": telemetry["reference_position"][:, 1],
        "z": telemetry["reference_position"][:, 2],
        "roll": _internal(telemetry, "roll_target"),
        "pitch": _internal(telemetry, "pitch_target"),
        "yaw": telemetry["reference_yaw"],
    }
    series: list[_Series] = []
    for i, ch in enumerate(CHANNELS):

        def sig(name: str, ch: str = ch) -> np.ndarray | None:
            return _internal(telemetry, f"{ch}.{name}")

        groups = {
            "tracking": [
                ("reference", reference[ch]),
                ("tracked reference v1", sig("v1")),
                ("actual", actual[:, i]),
                ("observer z1", sig("z1")),
            ],
            "rate": [("actual rate", rate[:, i]), ("observer z2", sig("z2"))],
            "disturbance": [("true injected", truth[:, i]), ("observer z3", sig("z3"))],
            "gains": [("Kp", sig("kp")), ("Kd", sig("kd"))],
            "output": [
                ("u", sig("u")),
                ("u applied", sig("u_applied")),
                ("network u_robust", sig("u_robust")),
                ("network |W|", sig("w_norm")),
            ],
        }
        for group, lines in groups.items():
            present = [(name, v) for name, v in lines if v is not None]
            if present:
                series.append(
                    _Series(
                        f"channels/{ch}/{group}",
                        tuple(name for name, _ in present),
                        np.column_stack([v for _, v in present]),
                    )
                )
    return series


def _other_series(telemetry: Telemetry, scenario: Scenario) -> list[_Series]:
    rotors = tuple(f"rotor {i}" for i in range(1, 5))
    force = telemetry["rotor_force"]
    rows = force.shape[0]
    limits: list[tuple[str, np.ndarray]] = []
    if scenario.vehicle.actuators == "realistic":
        thrust_max = thrust_limits(scenario)[1]
        limits = [
            ("min 0 N", np.zeros(rows)),
            (f"max {thrust_max:.2f} N", np.full(rows, thrust_max)),
        ]
    out = [
        _Series(
            "rotors/force",
            rotors + tuple(n for n, _ in limits),
            np.column_stack([force, *(v for _, v in limits)]),
        ),
        _Series("rotors/command", rotors, telemetry["rotor_command"]),
        _Series(
            "status/state",
            ("airborne", "disturbance active"),
            np.column_stack([telemetry["airborne"], _disturbance_active(telemetry)]).astype(float),
        ),
        _Series(
            "status/deck_contact_force",
            ("deck contact force (N)",),
            telemetry["deck_contact_force"][:, None],
        ),
        _Series("deck/pose", ("heave (m)", "roll (rad)", "pitch (rad)"), telemetry["deck_pose"]),
    ]
    phase = _internal(telemetry, "phase")
    if phase is not None:
        out.append(_Series("status/phase", ("flight phase (number)",), phase[:, None]))
    thrust = _internal(telemetry, "thrust")
    if thrust is not None:
        out.append(_Series("rotors/collective", ("collective thrust (N)",), thrust[:, None]))
    return out


def _events(telemetry: Telemetry) -> tuple[np.ndarray, list[str]]:
    time = telemetry["time"]
    airborne = telemetry["airborne"].astype(np.int8)
    times: list[float] = []
    texts: list[str] = []
    for i in np.flatnonzero(np.diff(airborne)):
        times.append(float(time[i + 1]))
        texts.append("lift-off" if airborne[i + 1] else "touch-down")
    phase = _internal(telemetry, "phase")
    if phase is not None and phase.size:
        number = np.rint(phase).astype(int)
        for i in [0, *(np.flatnonzero(np.diff(number)) + 1)]:
            times.append(float(time[i]))
            texts.append(f"phase: {Phase.of(number[i]).label}")
    peak = np.linalg.norm(telemetry["disturbance_force"], axis=1)
    for start, end in disturbance_windows(telemetry):
        inside = (time >= start) & (time < (np.inf if end is None else end))
        times.append(start)
        texts.append(f"disturbance on (peak |F| {peak[inside].max():.2f} N)")
        if end is not None:
            times.append(end)
            texts.append("disturbance off")
    order = np.argsort(times, kind="stable")
    return np.asarray(times)[order], [texts[i] for i in order]


def default_blueprint(telemetry: Telemetry) -> rrb.Blueprint:
    """The layout embedded in ``run.rrd``: 3-D scene and events left, channel plots right."""
    present = {name.split(".", 1)[0] for name in telemetry.internal_names if "." in name}

    def channel_tab(ch: str) -> rrb.Vertical:
        groups = ["tracking", "rate", "disturbance"]
        if ch in present:
            groups += ["gains", "output"]
        return rrb.Vertical(
            *(rrb.TimeSeriesView(origin=f"channels/{ch}/{g}", name=f"{ch} {g}") for g in groups),
            name=ch,
        )

    tracking = rrb.Grid(
        *(
            rrb.TimeSeriesView(origin=f"channels/{ch}/tracking", name=_LABELS[ch])
            for ch in CHANNELS
        ),
        grid_columns=2,
        name="tracking",
    )
    disturbances = rrb.Grid(
        *(
            rrb.TimeSeriesView(origin=f"channels/{ch}/disturbance", name=f"{ch}: z3 vs true")
            for ch in CHANNELS
        ),
        grid_columns=2,
        name="disturbance",
    )
    rotors = rrb.Vertical(
        rrb.TimeSeriesView(origin="rotors/force", name="rotor force (N)"),
        rrb.TimeSeriesView(origin="rotors/command", name="rotor command (N)"),
        rrb.TimeSeriesView(origin="status/state", name="airborne, disturbance active"),
        rrb.TimeSeriesView(origin="status/deck_contact_force", name="deck contact force (N)"),
        rrb.TimeSeriesView(origin="status/phase", name="flight phase (number)"),
        rrb.TimeSeriesView(origin="deck/pose", name="deck pose"),
        name="rotors & status",
    )
    plots = rrb.Tabs(
        tracking, disturbances, *(channel_tab(ch) for ch in CHANNELS), rotors, active_tab=0
    )
    left = rrb.Vertical(
        rrb.Spatial3DView(origin="world", name="scene"),
        rrb.TextLogView(origin="events", name="events"),
        row_shares=[5, 1],
    )
    return rrb.Blueprint(rrb.Horizontal(left, plots, column_shares=[3, 2]), collapse_panels=True)


def _scene_rows(time: np.ndarray, scene_rate: float) -> np.ndarray:
    if time.size < 2 or scene_rate <= 0.0:
        return np.arange(time.size)
    dt = float(time[1] - time[0])
    stride = max(1, round(1.0 / (scene_rate * dt)))
    return np.arange(0, time.size, stride)


def _rotor_colors() -> np.ndarray:
    """RGB per rotor, (4, 3): orange clockwise (s = -1), blue counter-clockwise (s = +1)."""
    return np.array(
        [(230, 90, 60) if s < 0 else (60, 120, 230) for s in spin_directions()], dtype=np.uint8
    )


def _log_vehicle_model(rec: rr.RecordingStream, scenario: Scenario) -> np.ndarray:
    """Static body, arms and rotor discs in the vehicle frame; returns prop centres (4, 3)."""
    params = vehicle_params(scenario)
    rotors = rotor_positions(params.layout, params.arm_length)
    props = rotors + np.array([0.0, 0.0, _PROP_HEIGHT])
    colors = _rotor_colors()
    rec.log(
        "world/vehicle/body",
        rr.Boxes3D(half_sizes=[_HULL_HALF_SIZE], colors=[(40, 40, 48)], fill_mode="solid"),
        static=True,
    )
    rec.log(
        "world/vehicle/arms",
        rr.LineStrips3D([[(0.0, 0.0, 0.0), tuple(p)] for p in rotors], colors=[(80, 80, 90)]),
        static=True,
    )
    rec.log(
        "world/vehicle/rotors",
        rr.Cylinders3D(
            lengths=[0.008] * 4,
            radii=[_PROP_RADIUS] * 4,
            centers=props,
            colors=colors,
            labels=[f"{i}" for i in range(1, 5)],
        ),
        static=True,
    )
    return props


def _log_scene(
    rec: rr.RecordingStream, telemetry: Telemetry, scenario: Scenario, rows: np.ndarray
) -> None:
    time = telemetry["time"][rows]
    index = [rr.TimeColumn(TIMELINE, duration=time), rr.TimeColumn("step", sequence=rows)]
    n = rows.size
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    props = _log_vehicle_model(rec, scenario)
    position = telemetry["position"][rows]
    rec.send_columns(
        "world/vehicle",
        indexes=index,
        columns=rr.Transform3D.columns(
            translation=position, quaternion=quat_wxyz_to_xyzw(telemetry["quaternion"][rows])
        ),
    )
    thrust = np.zeros((n, 4, 3))
    thrust[:, :, 2] = THRUST_ARROW_SCALE * telemetry["rotor_force"][rows]
    rec.send_columns(
        "world/vehicle/thrust",
        indexes=index,
        columns=rr.Arrows3D.columns(
            origins=np.broadcast_to(props, (n, 4, 3)).reshape(-1, 3),
            vectors=thrust.reshape(-1, 3),
            colors=np.tile(_rotor_colors(), (n, 1)),
        ).partition([4] * n),
    )
    rec.send_columns(
        "world/disturbance",
        indexes=index,
        columns=rr.Arrows3D.columns(
            origins=position,
            vectors=DISTURBANCE_ARROW_SCALE * telemetry["disturbance_force"][rows],
            colors=np.tile(np.array([[250, 200, 30]], dtype=np.uint8), (n, 1)),
        ),
    )
    rec.log(
        "world/path/flown",
        rr.LineStrips3D([position], colors=[(230, 230, 240)], radii=[0.006]),
        static=True,
    )
    rec.log(
        "world/path/reference",
        rr.LineStrips3D(
            [telemetry["reference_position"][rows]], colors=[(80, 220, 120)], radii=[0.004]
        ),
        static=True,
    )
    deck = scenario.deck
    if deck.enabled:
        pose = telemetry["deck_pose"][rows]
        translation = np.zeros((n, 3))
        translation[:, 2] = deck.height + pose[:, 0]
        quat = euler_zyx_to_quat_wxyz(pose[:, 1], pose[:, 2], 0.0)
        rec.send_columns(
            "world/deck",
            indexes=index,
            columns=rr.Transform3D.columns(
                translation=translation, quaternion=quat_wxyz_to_xyzw(quat)
            ),
        )
        rec.log(
            "world/deck/box",
            rr.Boxes3D(
                centers=[(0.0, 0.0, -deck.thickness / 2.0)],
                half_sizes=[(deck.size[0] / 2.0, deck.size[1] / 2.0, deck.thickness / 2.0)],
                colors=[(140, 140, 125)],
                fill_mode="solid",
            ),
            static=True,
        )


def _log_series(rec: rr.RecordingStream, telemetry: Telemetry, series: list[_Series]) -> None:
    rows = np.arange(telemetry.rows)
    index = [
        rr.TimeColumn(TIMELINE, duration=telemetry["time"]),
        rr.TimeColumn("step", sequence=rows),
    ]
    for s in series:
        rec.log(s.path, rr.SeriesLines(names=list(s.names)), static=True)
        rec.send_columns(s.path, indexes=index, columns=rr.Scalars.columns(scalars=s.values))


def _log_run(
    rec: rr.RecordingStream, telemetry: Telemetry, scenario: Scenario, scene_rate: float
) -> None:
    rec.send_recording_name(scenario.name)
    _log_scene(rec, telemetry, scenario, _scene_rows(telemetry["time"], scene_rate))
    _log_series(
        rec, telemetry, _channel_series(telemetry, scenario) + _other_series(telemetry, scenario)
    )
    times, texts = _events(telemetry)
    if times.size:
        rec.send_columns(
            "events",
            indexes=[rr.TimeColumn(TIMELINE, duration=times)],
            columns=rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)),
        )


def write_recording(
    telemetry: Telemetry,
    scenario: Scenario,
    path: Path,
    *,
    scene_rate: float = DEFAULT_SCENE_RATE,
    recording_id: str | None = None,
) -> Path:
    """Write a run's telemetry to the rerun file ``path`` (module docstring for contents).

    Parameters
    ----------
    telemetry:
        The finished run's telemetry.
    scenario:
        Its validated scenario (vehicle layout and mass, deck geometry, actuator limits).
    path:
        ``.rrd`` file to write (overwritten).
    scene_rate:
        Hz, sampling of the 3-D scene; 0 or less keeps every row. Plots keep every row.
    recording_id:
        rerun recording id; a random one by default.
    """
    path = Path(path)
    rec = rr.RecordingStream("quadsim", recording_id=recording_id or uuid.uuid4().hex)
    rec.set_sinks(rr.FileSink(path), default_blueprint=default_blueprint(telemetry))
    _log_run(rec, telemetry, scenario, scene_rate)
    rec.flush()
    rec.disconnect()
    return path


def stream_recording(
    telemetry: Telemetry,
    scenario: Scenario,
    *,
    spawn: bool = False,
    connect: str | None = None,
    scene_rate: float = DEFAULT_SCENE_RATE,
    recording_id: str | None = None,
    timeout: float = STREAM_TIMEOUT,
) -> None:
    """Stream the same recording as :func:`write_recording` to rerun viewers.

    Parameters
    ----------
    spawn:
        Start a rerun viewer (``rerun`` from rerun-sdk, port 9876) and stream to it; it
        needs a display.
    connect:
        Stream to a viewer already listening at this address (``host:port`` or a
        ``rerun+http://…/proxy`` URL).
    timeout:
        s (wall clock) to wait for the viewers to take the data.

    Raises
    ------
    QuadsimError
        When a viewer could not be reached within ``timeout``.
    """
    rec = rr.RecordingStream("quadsim", recording_id=recording_id or uuid.uuid4().hex)
    urls: list[str] = []
    if spawn:
        rec.spawn(connect=False)
        urls.append(grpc_url("127.0.0.1:9876"))
    if connect is not None:
        urls.append(grpc_url(connect))
    if not urls:
        raise ValueError("stream_recording: give spawn=True or a connect address")
    rec.set_sinks(*(rr.GrpcSink(u) for u in urls), default_blueprint=default_blueprint(telemetry))
    _log_run(rec, telemetry, scenario, scene_rate)
    try:
        rec.flush(timeout_sec=timeout)
    except RuntimeError as exc:
        raise QuadsimError(
            f"could not stream to the rerun viewer at {', '.join(urls)}: {exc}"
        ) from None
    finally:
        rec.disconnect()
