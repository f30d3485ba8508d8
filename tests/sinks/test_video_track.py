"""The ``track`` camera and the scene-only marks of a video frame.

A vehicle pushed off a tilted deck drifts metres away within 2 s. The track camera must keep
the vehicle and the deck centre inside its view frustum at every frame (checked by
projecting both with the pose MuJoCo rendered from), where the model's chase camera loses
the deck. The marks are checked in the scene MuJoCo drew: one thrust arrow per rotor along
its axis with length proportional to its force, the disturbance arrow with its type name,
helipad markings in the deck plane.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from quadsim.config.scenario import load_scenario
from quadsim.sim.run import run_one
from quadsim.sinks import video_marks
from quadsim.sinks.video import VideoOptions, frame_rows, render_frames
from quadsim.sinks.video_camera import enclosing_sphere

SMALL_SIZE = {"width": 320, "height": 240}
OPTIONS = {**SMALL_SIZE, "fps": 10.0, "shadows": False}


@pytest.fixture(scope="module")
def drifting(constant_thrust):
    """2 s: lifts off a 10 deg deck and is blown 6 N along x and 3 N along y."""
    document = {
        "name": "drift_test",
        "duration": 2.0,
        "deck": {"enabled": True, "roll_deg": 10.0},
        "initial": {"on_deck": True},
        "controller": {"rate": 1000.0},
        "disturbances": [{"type": "constant", "start": 0.0, "force": [6.0, 3.0, 0.0]}],
    }
    scenario, _ = load_scenario(document)
    result = run_one(scenario, constant_thrust([1.08, 1.1, 1.12, 1.1]))
    assert result.status == "ok", result.reason
    return result.telemetry, scenario


def _inside(scene: mujoco.MjvScene, point: np.ndarray, aspect: float) -> bool:
    """Whether ``point`` projects inside the frustum of the scene's (left) camera."""
    cam = scene.camera[0]
    forward, up = np.array(cam.forward), np.array(cam.up)
    right = np.cross(forward, up)
    rel = np.asarray(point) - np.array(cam.pos)
    depth = rel @ forward
    if depth <= cam.frustum_near:
        return False
    x = rel @ right * cam.frustum_near / depth
    y = rel @ up * cam.frustum_near / depth
    half_width = cam.frustum_width or 0.5 * aspect * (cam.frustum_top - cam.frustum_bottom)
    return abs(x - cam.frustum_center) <= half_width and cam.frustum_bottom <= y <= cam.frustum_top


def _deck_centres(telemetry, scenario) -> np.ndarray:
    """Deck top-surface centre per row (heave only moves it; the tilt is about it)."""
    heave = telemetry["deck_pose"][:, 0]
    return np.column_stack([0.0 * heave, 0.0 * heave, scenario.deck.height + heave])


def _visibility(telemetry, scenario, camera: str, **view) -> tuple[list[bool], list[bool]]:
    options = VideoOptions(camera=camera, **OPTIONS, **view)
    scenes: list[tuple[bool, bool]] = []
    rows = iter(frame_rows(telemetry["time"], options))
    deck = _deck_centres(telemetry, scenario)

    def check(scene: mujoco.MjvScene) -> None:
        row = next(rows)
        aspect = OPTIONS["width"] / OPTIONS["height"]
        scenes.append(
            (
                _inside(scene, telemetry["position"][row], aspect),
                _inside(scene, deck[row], aspect),
            )
        )

    frames = list(render_frames(telemetry, scenario, options, on_scene=check))
    assert len(frames) == len(scenes) == 20
    vehicle, deck_seen = zip(*scenes, strict=True)
    return list(vehicle), list(deck_seen)


def test_track_camera_keeps_vehicle_and_deck_in_frame(drifting) -> None:
    telemetry, scenario = drifting
    # Premise: the vehicle ends metres from the deck.
    assert np.linalg.norm(telemetry["position"][-1, :2]) > 3.0
    vehicle, deck = _visibility(telemetry, scenario, "track")
    assert all(vehicle), f"vehicle out of frame at frames {np.flatnonzero(~np.array(vehicle))}"
    assert all(deck), f"deck out of frame at frames {np.flatnonzero(~np.array(deck))}"


def test_a_close_free_camera_loses_the_deck_on_the_same_run(drifting) -> None:
    """The frustum check can fail: an orbit 1.5 m from the vehicle, looking
    downwind, leaves the deck behind."""
    telemetry, scenario = drifting
    vehicle, deck = _visibility(telemetry, scenario, "free", distance=1.5, azimuth=20.0)
    assert all(vehicle)
    assert not all(deck)


def test_enclosing_sphere_holds_every_sphere() -> None:
    rng = np.random.default_rng(1)
    for _ in range(200):
        spheres = [(rng.normal(size=3) * 3, rng.uniform(0.1, 2.0)) for _ in range(3)]
        centre, radius = enclosing_sphere(spheres)
        for c, r in spheres:
            assert np.linalg.norm(c - centre) + r <= radius + 1e-9
    centre, radius = enclosing_sphere([(np.zeros(3), 1.0), (np.array([4.0, 0, 0]), 1.0)])
    np.testing.assert_allclose(centre, [2.0, 0, 0])
    assert radius == pytest.approx(3.0)


def _scene_at(telemetry, scenario, t: float) -> mujoco.MjvScene:
    """The scene of the frame at simulated time ``t`` (geoms copied out as arrays)."""
    captured = {}

    def keep(scene: mujoco.MjvScene) -> None:
        captured["geoms"] = [
            {
                "type": int(g.type),
                "size": np.array(g.size),
                "pos": np.array(g.pos),
                "mat": np.array(g.mat).reshape(3, 3),
                "rgba": np.array(g.rgba),
                "label": g.label,
            }
            for g in (scene.geoms[i] for i in range(scene.ngeom))
        ]

    options = VideoOptions(t_start=t, t_end=t, **OPTIONS)
    assert len(list(render_frames(telemetry, scenario, options, on_scene=keep))) == 1
    return captured["geoms"]


def test_thrust_arrows_follow_the_rotor_axes_and_forces(drifting) -> None:
    telemetry, scenario = drifting
    row = 1500
    geoms = _scene_at(telemetry, scenario, telemetry["time"][row])
    thrust = np.array(video_marks._THRUST_RGBA, dtype=np.float32)
    arrows = [
        g
        for g in geoms
        if g["type"] == mujoco.mjtGeom.mjGEOM_ARROW and np.allclose(g["rgba"], thrust)
    ]
    assert len(arrows) == 4
    forces = telemetry["rotor_force"][row]
    lengths = sorted(a["size"][2] * video_marks.ARROW_DRAWN_FRACTION for a in arrows)
    np.testing.assert_allclose(lengths, sorted(video_marks.THRUST_SCALE * forces), rtol=1e-5)
    # Each arrow points along the body z axis (all rotor axes are parallel to it).
    w, x, y, z = telemetry["quaternion"][row]
    body_z = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    for arrow in arrows:
        np.testing.assert_allclose(arrow["mat"][:, 2], body_z, atol=1e-5)


def test_disturbance_arrow_is_named_and_scaled(drifting) -> None:
    telemetry, scenario = drifting
    geoms = _scene_at(telemetry, scenario, 1.0)
    labelled = [g for g in geoms if g["label"]]
    assert len(labelled) == 1
    assert labelled[0]["label"] == "constant force 6.7 N"  # quadsim.units.DISTURBANCE_NAMES
    colour = np.array(video_marks._DISTURBANCE_RGBA, dtype=np.float32)
    (arrow,) = [
        g
        for g in geoms
        if g["type"] == mujoco.mjtGeom.mjGEOM_ARROW and np.allclose(g["rgba"], colour)
    ]
    length = video_marks.DISTURBANCE_SCALE * math.hypot(6, 3)
    assert arrow["size"][2] * video_marks.ARROW_DRAWN_FRACTION == pytest.approx(length)
    # The label sits on the tip.
    np.testing.assert_allclose(
        labelled[0]["pos"], arrow["pos"] + length * arrow["mat"][:, 2], atol=1e-5
    )
    np.testing.assert_allclose(
        arrow["mat"][:, 2], np.array([6.0, 3.0, 0]) / math.hypot(6, 3), atol=1e-6
    )


def test_helipad_lies_on_the_moving_deck() -> None:
    rot = np.array([[1, 0, 0], [0, math.cos(0.3), -math.sin(0.3)], [0, math.sin(0.3), 0.7]])
    rot[2, 2] = math.cos(0.3)
    centre = np.array([0.5, -0.2, 0.8])
    marks = video_marks.helipad(centre, rot, (2.0, 2.0))
    normal = rot[:, 2]
    assert len(marks) == 32 + 3 + 4
    for mark in marks:
        offset = mark.pos - centre
        assert offset @ normal == pytest.approx(0.003)  # just above the surface
        np.testing.assert_allclose(mark.mat.reshape(3, 3)[:, 2], normal, atol=1e-12)
        assert np.linalg.norm(offset) <= math.sqrt(2.0)


def test_no_marks_leaves_the_model_scene_alone(drifting) -> None:
    telemetry, scenario = drifting
    with_marks = len(_scene_at(telemetry, scenario, 1.0))
    options = VideoOptions(t_start=1.0, t_end=1.0, marks=False, **OPTIONS)
    counts = []
    list(render_frames(telemetry, scenario, options, on_scene=lambda s: counts.append(s.ngeom)))
    assert counts[0] < with_marks - 100  # the whitecaps, helipad, trail and arrows are gone


def test_arrows_are_drawn_as_long_as_asked() -> None:
    """Top view of a 1 m arrow mark beside a 1 m capsule mark: equal extents in pixels."""
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><light pos="0 0 3"/></worldbody></mujoco>'
    )
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, 240, 320)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = (0.5, 0.0, 0.0)
    camera.distance, camera.elevation, camera.azimuth = 3.0, -90.0, 90.0
    renderer.update_scene(data, camera=camera)
    red, green = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0)
    video_marks.add_marks(
        renderer.scene,
        [
            video_marks.Connector(
                mujoco.mjtGeom.mjGEOM_ARROW, 0.03, np.zeros(3), np.array([1.0, 0, 0]), red
            ),
            video_marks.Connector(
                mujoco.mjtGeom.mjGEOM_CYLINDER,
                0.03,
                np.array([0.0, 0.3, 0]),
                np.array([1.0, 0.3, 0]),
                green,
            ),
        ],
    )
    image = renderer.render().astype(int)
    renderer.close()

    def extent(channel: int) -> int:
        others = [c for c in range(3) if c != channel]
        mask = (image[..., channel] > 120) & (image[..., others].max(axis=-1) < 60)
        columns = np.flatnonzero(mask.any(axis=0))
        return int(columns[-1] - columns[0])

    assert extent(0) == pytest.approx(extent(1), rel=0.1)  # the head tapers to a point


def test_shadows_follow_the_opengl_driver_unless_asked(drifting) -> None:
    from quadsim.physics.from_scenario import scenario_world
    from quadsim.sinks import gl
    from quadsim.sinks.video import FrameRenderer

    _, scenario = drifting
    model = scenario_world(scenario).model
    for asked in (None, True, False):
        with FrameRenderer(model, VideoOptions(shadows=asked, **SMALL_SIZE), "deck") as r:
            software = gl.software_renderer()
            expected = (software is None) if asked is None else asked
            assert r.shadows is expected
            assert r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] == expected


def test_a_disabled_deck_stays_hidden() -> None:
    from quadsim.physics.from_scenario import scenario_world

    scenario, _ = load_scenario("hover")
    assert not scenario.deck.enabled
    model = scenario_world(scenario).model
    video_marks.dress_model(model)
    assert model.geom_rgba[model.geom("deck").id, 3] == 0.0
    assert model.geom_matid[model.geom("floor").id] == -1  # the sea is still drawn
