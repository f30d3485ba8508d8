"""What the video shows is the flight: the composed cameras never lose the vehicle, the
status line is the recorded flight phase, and the sea moves.

The cameras are checked without rendering, by projecting the vehicle with each frame's
camera pose and field of view (:meth:`CameraPath.project`); one rendered frame checks that
this is the pose MuJoCo draws from. The three deck scenarios are flown in full once.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import quadsim
from controllers.phase import Phase
from quadsim.physics.from_scenario import scenario_world
from quadsim.sinks import video
from quadsim.sinks.recording import _events
from quadsim.sinks.video_camera import CameraPath

SCENARIOS = ("tilted_deck", "deck_landing", "deck_mission")
COMPOSED = ("track", "deck", "chase", "side")
HD = video.VideoOptions(width=video.HD[0], height=video.HD[1])  # 30 frames/s


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in SCENARIOS:
        result = quadsim.run(name)
        assert result.status == "ok", result.reason
        out[name] = (result.telemetry, result.scenario)
    return out


def _rotor_points(world, telemetry, rows: np.ndarray) -> np.ndarray:
    """(frames, 5, 3): the centre of mass and the four rotor centres at each row."""
    sites = [world.model.site(f"rotor_{i}").id for i in range(1, 5)]
    out = np.empty((rows.size, 5, 3))
    for k, row in enumerate(rows):
        video.write_state(world, telemetry, int(row))
        out[k, 0] = telemetry["position"][int(row)]
        out[k, 1:] = world.data.site_xpos[sites]
    return out


def _plan(runs, name: str, camera: str, **changes):
    telemetry, scenario = runs[name]
    options = dataclasses.replace(HD, camera=camera, **changes)
    rows = video.frame_rows(telemetry["time"], options)
    world = scenario_world(scenario)
    plan = video.camera_plan(world, telemetry, rows, scenario, options)
    assert isinstance(plan, CameraPath) and len(plan) == rows.size
    return plan, rows, world, options


@pytest.mark.parametrize("camera", COMPOSED)
@pytest.mark.parametrize("name", SCENARIOS)
def test_the_vehicle_is_in_every_frame(runs, name: str, camera: str) -> None:
    plan, rows, world, options = _plan(runs, name, camera)
    points = _rotor_points(world, runs[name][0], rows)
    box = video.clear_frame(options)
    inside = []
    for k in range(rows.size):
        ndc, depth = plan.project(k, points[k])
        inside.append(
            bool(
                np.all(depth > 0.0)
                and np.all((ndc[:, 0] >= box.left) & (ndc[:, 0] <= box.right))
                and np.all((ndc[:, 1] >= box.bottom) & (ndc[:, 1] <= box.top))
            )
        )
    share = float(np.mean(inside))
    print(f"{name} {camera}: vehicle in the clear frame in {100 * share:.1f} % of {rows.size}")
    assert share == 1.0, f"out of frame at frames {np.flatnonzero(~np.array(inside))}"
    # Smooth: the distance changes by less than 3 m/s of video time.
    assert np.abs(np.diff(plan.distance)).max() < 3.0 / options.fps


@pytest.mark.parametrize("camera", COMPOSED)
def test_the_deck_is_in_view_on_take_off_and_landing(runs, camera: str) -> None:
    telemetry, _scenario = runs["deck_mission"]
    plan, rows, world, _options = _plan(runs, "deck_mission", camera)
    phase = np.rint(telemetry.internal("phase")[rows])
    deck = world.model.body("deck").id
    for k in np.flatnonzero((phase == Phase.SPOOLED) | (phase == Phase.DESCENT)):
        video.write_state(world, telemetry, int(rows[k]))
        ndc, _ = plan.project(k, world.data.xpos[deck])
        assert np.all(np.abs(ndc) <= 1.0), f"deck out of frame at {telemetry['time'][rows[k]]} s"


def test_the_hovering_vehicle_is_large_enough_in_the_track_view(runs) -> None:
    telemetry, _ = runs["tilted_deck"]
    plan, rows, _world, options = _plan(runs, "tilted_deck", "track")
    speed = np.linalg.norm(telemetry["velocity"][rows], axis=1)
    phase = np.rint(telemetry.internal("phase")[rows])
    hover = np.flatnonzero((phase == Phase.FLYING) & (speed < 0.1))
    assert hover.size > 60  # premise: seconds of hover
    sizes = []
    for k in hover:
        _, depth = plan.project(k, telemetry["position"][rows[k]])
        tx = plan.aspect * np.tan(np.radians(plan.fovy) / 2.0)
        sizes.append(0.5 / (depth[0] * tx) * options.width / 2.0)  # a 0.5 m span, px
    print(f"hovering rotor span in track at 1280x720: {min(sizes):.0f}-{max(sizes):.0f} px")
    assert min(sizes) >= 60.0


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_status_line_is_the_recorded_flight_phase(runs, name: str) -> None:
    telemetry, _ = runs[name]
    phase = telemetry.internal("phase")
    rows = video.frame_rows(telemetry["time"], HD)
    for row in rows:
        expected = Phase.of(phase[row]).label
        assert video.status(telemetry, int(row)) == expected
        assert video.status_lines(telemetry, int(row))[0] == expected
    first, last = video.status(telemetry, int(rows[0])), video.status(telemetry, int(rows[-1]))
    if name == "deck_landing":
        assert first == Phase.FLYING.label  # it opens in the air, 3 m above the deck
    if name == "deck_mission":
        assert last in (Phase.TOUCHDOWN.label, Phase.LANDED.label)


def test_the_recording_logs_each_phase_as_it_begins(runs) -> None:
    telemetry, _ = runs["deck_mission"]
    times, texts = _events(telemetry)
    phases = [
        (t, x.removeprefix("phase: "))
        for t, x in zip(times, texts, strict=True)
        if x.startswith("phase")
    ]
    assert [x for _, x in phases][:3] == [
        Phase.IDLE.label,
        Phase.SPOOLED.label,
        Phase.FLYING.label,
    ]
    assert phases[-1][1] == Phase.LANDED.label
    for t, label in phases:
        row = int(np.searchsorted(telemetry["time"], t))
        assert video.status(telemetry, row) == label


def test_the_camera_drawn_is_the_camera_planned(runs) -> None:
    telemetry, scenario = runs["tilted_deck"]
    options = video.VideoOptions(width=160, height=90, t_start=2.0, t_end=2.2, fps=10.0)
    rows = video.frame_rows(telemetry["time"], options)
    plan = video.camera_plan(scenario_world(scenario), telemetry, rows, scenario, options)
    seen = []
    for _ in video.render_frames(
        telemetry,
        scenario,
        options,
        on_scene=lambda s: seen.append(
            # MuJoCo's two eyes sit half the inter-pupillary distance either side.
            ((np.array(s.camera[0].pos) + s.camera[1].pos) / 2, np.array(s.camera[0].forward))
        ),
    ):
        pass
    assert len(seen) == rows.size == 3
    for k, (pos, forward) in enumerate(seen):
        expected_pos, expected_forward, _, _ = plan.axes(k)
        np.testing.assert_allclose(pos, expected_pos, atol=1e-4)
        np.testing.assert_allclose(forward, expected_forward, atol=1e-5)


def test_the_sea_moves_and_the_text_stays_in_the_frame(runs) -> None:
    telemetry, scenario = runs["deck_landing"]
    options = video.VideoOptions(camera="fixed", width=160, height=90, t_start=5.0, fps=1.0)
    options = dataclasses.replace(options, t_end=6.0)
    frames = list(video.render_frames(telemetry, scenario, options))
    assert len(frames) == 2
    a, b = (f.astype(int) for f in frames)
    # Sea: blue-green water in both frames, outside the charts column and the text box.
    sea = (a[..., 2] > a[..., 0] + 25) & (b[..., 2] > b[..., 0] + 25)
    sea[:, int(160 * 0.69) :] = False
    sea[:30] = False
    assert sea.sum() > 500
    assert np.abs(a - b)[sea].mean() > 1.0, "the sea did not move"
    for row in video.frame_rows(telemetry["time"], options):
        lines = video.status_lines(telemetry, int(row))
        _, (left, top, right, bottom) = video.overlay_box(lines, 160, 90, 0.7)
        assert 0 <= left < right <= 0.7 * 160 and 0 <= top < bottom <= 90
    # The plain model is still there underneath: no marks, no world.
    plain = dataclasses.replace(options, marks=False, t_end=5.0)
    counts = []
    list(video.render_frames(telemetry, scenario, plain, on_scene=lambda s: counts.append(s.ngeom)))
    assert counts[0] < 100


def test_the_command_line_renders_in_hd_with_charts(tmp_path) -> None:
    from quadsim.cli.main import _parser as build_parser

    args = build_parser().parse_args(["render", str(tmp_path)])
    assert (args.width, args.height) == video.HD
    assert args.charts == video.video_charts.CHARTS
    args = build_parser().parse_args(["render", str(tmp_path), "--charts", "rotors,attitude"])
    assert args.charts == ("rotors", "attitude")
    assert build_parser().parse_args(["render", str(tmp_path), "--no-charts"]).charts == ()


def test_disturbance_labels_are_plain_words() -> None:
    """The arrow's label names each disturbance type in words (``quadsim.units``), every
    built-in type has one, and none is a raw ``snake_case`` key."""
    from quadsim.config.scenario import load_scenario
    from quadsim.disturbances import DISTURBANCES
    from quadsim.sinks.video_marks import _disturbance_names
    from quadsim.units import DISTURBANCE_NAMES

    assert set(DISTURBANCE_NAMES) == set(DISTURBANCES)
    names = [n for _, _, n in _disturbance_names(load_scenario("tilted_deck")[0])]
    assert "1-cos gust" in names, names
    assert not any("_" in n for n in [*names, *DISTURBANCE_NAMES.values()])
