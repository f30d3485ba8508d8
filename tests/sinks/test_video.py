"""Headless video: a short clip rendered through EGL (or OSMesa), decoded and checked, and
replayed frames compared pixel for pixel with frames rendered from the live physics."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import imageio_ffmpeg
import mujoco
import numpy as np
import pytest

from quadsim.cli.main import _parser as cli_parser
from quadsim.cli.sinks import load_run, run_command
from quadsim.config.scenario import load_scenario
from quadsim.sim.loop import Loop
from quadsim.sim.run import run
from quadsim.sim.stepping import as_step_controller
from quadsim.sim.telemetry import Telemetry
from quadsim.sinks import gl
from quadsim.sinks.outputs import write_run
from quadsim.sinks.video import (
    FrameRenderer,
    VideoOptions,
    camera_plan,
    frame_rows,
    render_frames,
    render_video,
    status_lines,
)

SMALL = {"width": 320, "height": 240, "fps": 20.0}


def _document(duration: float) -> dict:
    """A static deck tilted 5 deg in roll, a 6 N push along x from t = 0.1 s."""
    return {
        "name": "video_test",
        "duration": duration,
        "deck": {"enabled": True, "roll_deg": 5.0},
        "initial": {"on_deck": True},
        "controller": {"rate": 1000.0},
        "disturbances": [{"type": "constant", "start": 0.1, "force": [6.0, 0.0, 0.0]}],
    }


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory, constant_thrust) -> Path:
    scenario, document = load_scenario(_document(1.0))
    result = run([scenario], constant_thrust([1.02] * 4))[0]
    assert result.status == "ok", result.reason
    out = tmp_path_factory.mktemp("run")
    write_run(result, document, out)
    return out


def _decode(path: Path) -> tuple[dict, list[np.ndarray]]:
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in reader]
    return meta, frames


def _prop_centroid(frame: np.ndarray) -> np.ndarray:
    """Pixel centroid (col, row) of the orange-red rotor discs (nothing else is that colour)."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    mask = (r > 150) & (r - g > 60) & (r - b > 60)
    assert mask.sum() > 10, "no rotor disc visible"
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


def test_frame_rows_follow_fps_speed_and_window() -> None:
    time = np.arange(1001) * 1e-3  # 1 kHz for 1 s
    rows = frame_rows(time, VideoOptions(fps=20.0, speed=2.0))  # 0.1 s of sim per frame
    np.testing.assert_array_equal(rows, np.arange(0, 1001, 100))
    rows = frame_rows(time, VideoOptions(fps=10.0, t_start=0.25, t_end=0.55))
    np.testing.assert_array_equal(rows, [250, 350, 450, 550])


def test_clip_renders_headless_and_decodes(run_dir: Path, tmp_path: Path) -> None:
    parser = cli_parser()  # every subcommand's options, --quiet included
    out = tmp_path / "clip.mp4"
    size = ["--width", "320", "--height", "240", "--fps", "20"]
    args = parser.parse_args(
        ["render", str(run_dir), "--out", str(out), "--camera", "fixed", "--quiet", *size]
    )
    assert run_command(args) == 0
    assert gl.configure() in ("egl", "osmesa")
    meta, frames = _decode(out)
    assert meta["size"] == (320, 240)
    assert len(frames) == 20  # t = 0, 0.05, ..., 0.95 s (the last row is at 0.999 s)
    for frame in frames:
        assert frame.std() > 10.0, "blank frame"
    # The fixed camera does not move, the vehicle does: 6 N on 2 kg for 0.9 s is ~0.7 m.
    telemetry, _ = load_run(run_dir)
    assert telemetry["position"][-1, 0] - telemetry["position"][0, 0] > 0.5
    shift = np.linalg.norm(_prop_centroid(frames[-1]) - _prop_centroid(frames[0]))
    assert shift > 10.0, f"the vehicle moved only {shift:.1f} px"


def test_decoded_video_matches_the_rendered_frames(run_dir: Path, tmp_path: Path) -> None:
    telemetry, scenario = load_run(run_dir)
    options = VideoOptions(camera="chase", t_end=0.5, **SMALL)
    count = render_video(telemetry, scenario, tmp_path / "v.mp4", options, progress=False)
    rendered = list(render_frames(telemetry, scenario, options))
    _, decoded = _decode(tmp_path / "v.mp4")
    assert count == len(rendered) == len(decoded) == 11
    for a, b in zip(rendered, decoded, strict=True):
        assert np.abs(a.astype(int) - b.astype(int)).mean() < 6.0  # H.264 is lossy


def _film(loop: Loop, controller, rows: np.ndarray) -> dict[int, mujoco.MjData]:
    """Run ``loop`` period by period (its public observe/act interface), keeping a copy of
    the live physics state at each of ``rows``: the state its telemetry row records."""
    world = loop.world
    snapshots: dict[int, mujoco.MjData] = {}
    wanted = {int(r) for r in rows}
    loop.begin()
    for k in range(int(loop.plant.n_steps[0])):
        meas, ref = loop.observe(k)
        if k in wanted:
            snapshot = mujoco.MjData(world.model)
            mujoco.mj_copyData(snapshot, world.model, world.data)
            mujoco.mj_forward(world.model, snapshot)  # body poses from this qpos
            snapshots[k] = snapshot
        loop.act(k, controller.step(k * loop.plant.dt, meas, ref))
    return snapshots


def test_replay_gives_the_same_frames_as_rendering_during_the_run(
    tmp_path: Path, constant_thrust
) -> None:
    scenario, document = load_scenario(_document(0.5))
    options = VideoOptions(camera="chase", marks=False, charts=(), **SMALL)
    rows = frame_rows(np.arange(500) * 1e-3, options)
    controller = as_step_controller(constant_thrust([1.02] * 4), 1)
    loop = Loop([scenario], controller)
    snapshots = _film(loop, controller, rows)
    result = loop.results()[0]
    assert sorted(snapshots) == list(rows)
    # The composed camera is planned from the whole telemetry, known once the run is over.
    plan = camera_plan(loop.world, result.telemetry, rows, scenario, options)
    renderer = FrameRenderer(loop.world.model, options, options.camera)
    live = {
        int(k): renderer.frame(d, status_lines(result.telemetry, k), camera=plan.camera(i))
        for i, (k, d) in enumerate(sorted(snapshots.items()))
    }
    renderer.close()
    write_run(result, document, tmp_path)
    telemetry, scenario = load_run(tmp_path)
    # Premise: the vehicle moves across these frames, so equal frames are no accident.
    assert np.ptp(telemetry["position"][rows, 2]) > 0.005
    replayed = list(render_frames(telemetry, scenario, options))
    assert len(replayed) == len(rows)
    for k, frame in zip(rows, replayed, strict=True):
        np.testing.assert_array_equal(frame, live[int(k)], err_msg=f"row {k}")
    assert not np.array_equal(replayed[0], replayed[-1])


def test_offscreen_buffer_is_enlarged_to_the_frame(run_dir: Path) -> None:
    telemetry, scenario = load_run(run_dir)
    options = VideoOptions(width=1400, height=800, t_end=0.0)
    frames = list(render_frames(telemetry, scenario, options))
    assert len(frames) == 1 and frames[0].shape == (800, 1400, 3)


def test_render_writes_a_png_still(run_dir: Path, tmp_path: Path) -> None:
    parser = cli_parser()
    out = tmp_path / "still.png"
    args = parser.parse_args(["render", str(run_dir), "--out", str(out), "--t-start", "0.5"])
    assert run_command(args) == 0
    from PIL import Image

    assert Image.open(out).size == (1280, 720)


def test_osmesa_fallback_when_egl_is_missing() -> None:
    if gl.osmesa_problem() is not None:
        pytest.skip(f"OSMesa not installed here: {gl.osmesa_problem()}")
    code = (
        "import quadsim.sinks.gl as g\n"
        "g.egl_problem = lambda: 'EGL hidden by the test'\n"
        "print(g.configure())\n"
        "import mujoco\n"
        'm = mujoco.MjModel.from_xml_string(\'<mujoco><worldbody><geom size=".1"/>'
        "</worldbody></mujoco>')\n"
        "r = mujoco.Renderer(m, 32, 32); d = mujoco.MjData(m); mujoco.mj_forward(m, d)\n"
        "r.update_scene(d); print(r.render().std() > 0); r.close()\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["osmesa", "True"]
    assert "EGL unavailable (EGL hidden by the test)" in done.stderr
    assert "libegl1" in done.stderr


def test_no_backend_at_all_is_a_clear_error() -> None:
    code = (
        "import quadsim.sinks.gl as g\n"
        "g.egl_problem = lambda: 'no EGL'\n"
        "g.osmesa_problem = lambda: 'no OSMesa'\n"
        "from quadsim.errors import QuadsimError\n"
        "try:\n    g.configure()\nexcept QuadsimError as e:\n    print(e)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert "no headless OpenGL available" in done.stdout
    assert "libegl-mesa0" in done.stdout and "libosmesa6" in done.stdout


def test_telemetry_replayed_from_file_equals_in_memory(run_dir: Path, constant_thrust) -> None:
    """``--video`` renders the in-memory telemetry, ``quadsim render`` the saved file."""
    scenario, _ = load_scenario(_document(1.0))
    live = run([scenario], constant_thrust([1.02] * 4))[0].telemetry
    saved = Telemetry.load(run_dir / "telemetry.npz")
    options = VideoOptions(t_start=0.9, **SMALL)
    for a, b in zip(
        render_frames(live, scenario, options), render_frames(saved, scenario, options), strict=True
    ):
        np.testing.assert_array_equal(a, b)
