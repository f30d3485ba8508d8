"""Headless MP4 video of a run, replayed from its telemetry into MuJoCo (no re-simulation).

For each video frame the recorded vehicle pose (position and quaternion) and deck pose of
the telemetry row at that simulated time are written into ``qpos``, ``mj_forward`` places
the bodies, and MuJoCo's offscreen ``mujoco.Renderer`` draws the frame. A frame therefore
shows exactly the state the physics had at that row: rendering during a run and replaying
its telemetry afterwards give the same pixels (tests/sinks/test_video.py).

Each frame also carries what exists only in the picture, appended to MuJoCo's ``mjvScene``
after ``update_scene``: the world (:mod:`quadsim.sinks.video_world`: the ship carrying the
deck, a moving sea, sky and sun) and the marks (:mod:`quadsim.sinks.video_marks`: thrust
arrows, the disturbance arrow with its name, the reference point, a trail, helipad markings).
Strip charts (:mod:`quadsim.sinks.video_charts`) and the status text (the recorded flight
phase, :func:`status`) are drawn into the image.

Speed on CPU-only machines is set by software OpenGL (Mesa llvmpipe). Shadows are on by
default with a hardware OpenGL driver and off with a CPU rasteriser (``--shadows`` forces
them); reflections and multisampling are off. The OpenGL backend is chosen by
:func:`quadsim.sinks.gl.configure` (EGL, else OSMesa) when the first :class:`FrameRenderer`
is made; the command line calls it before MuJoCo is imported. ``docs/video.md`` gives the
measured frame rates.

Cameras
-------
``track``, ``chase``, ``deck`` and ``side`` are composed (:mod:`quadsim.sinks.video_camera`):
the vehicle on a rule-of-thirds point, always in frame, the deck in view while on, near,
leaving or approaching it, smoothed over the whole run:

``track``  (default) from a fixed azimuth and elevation;
``chase``  behind the vehicle along its heading, slightly above;
``deck``   standing off the helipad's stern corner, turning to follow the vehicle;
``side``   level, along the deck's roll axis (the slope of a pivot take-off);
``fixed``  a still camera framing the whole flown path and the deck;
``free``   an orbit camera tracking the vehicle at ``azimuth``/``elevation``/``distance``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont
from tqdm import tqdm

from controllers.phase import Phase
from quadsim.config.scenario import Scenario
from quadsim.errors import ConfigError
from quadsim.physics.from_scenario import scenario_world
from quadsim.physics.world import World
from quadsim.sim.telemetry import Telemetry
from quadsim.sinks import gl, video_charts, video_marks, video_world
from quadsim.sinks.video_camera import (
    CameraPath,
    Frame,
    camera_path,
    deck_needed,
)

__all__ = [
    "CAMERAS",
    "COMPOSED",
    "CRF",
    "HD",
    "SHADOW_SIZE",
    "FrameRenderer",
    "VideoOptions",
    "camera_plan",
    "clear_frame",
    "frame_rows",
    "overlay_box",
    "render_frames",
    "render_still",
    "render_video",
    "status",
    "status_lines",
    "still_frame",
    "write_state",
]

CAMERAS = ("track", "chase", "deck", "side", "fixed", "free")
COMPOSED = ("track", "chase", "deck", "side")
"""Cameras whose path :func:`camera_plan` composes (:mod:`quadsim.sinks.video_camera`)."""
"""Camera names accepted by :class:`VideoOptions` (module docstring)."""

SHADOW_SIZE = 1024
"""Shadow-map texture size, pixels: 1024 draws crisp shadows of the airframe at the framed
distances and renders about 25 % faster than the model's 2048 in software OpenGL."""

MAX_GEOM = 6000
"""Scene geoms per frame: the model's, the sea mesh (about 2200 triangles), ship and marks."""

HD = (1280, 720)
"""Width and height, pixels, of ``quadsim render`` and ``--video`` unless asked otherwise."""

CRF = 18
"""H.264 constant rate factor of the MP4 (lower: higher bitrate; 23 is libx264's default)."""


@dataclass(frozen=True)
class VideoOptions:
    """How to render a video.

    Attributes
    ----------
    camera:
        One of :data:`CAMERAS`.
    width, height:
        Frame size, pixels; even (H.264 with 4:2:0 chroma needs even sizes). The command
        line's default is :data:`HD`; 640 x 480 here keeps the environments' ``rgb_array``
        frames small.
    fps:
        Video frames per second.
    speed:
        Simulated seconds per video second (2: twice as fast as real time).
    t_start, t_end:
        Simulated time window, s; ``t_end`` None: to the last telemetry row.
    shadows, reflections:
        Draw shadows / floor reflections. ``shadows`` None (default): on with a hardware
        OpenGL driver, off with a CPU rasteriser such as Mesa's llvmpipe, where shadows
        halve the frame rate to well under 20 frames/s at 640x480 (docs/video.md).
    marks:
        Draw the world (ship, moving sea, sky: :mod:`quadsim.sinks.video_world`) and the
        marks of :mod:`quadsim.sinks.video_marks`; False: the bare physics model.
    multisample:
        Keep the model's offscreen multisampling (``offsamples``) instead of 0.
    overlay:
        Draw the flight phase, simulated time and active disturbance top left.
    charts:
        Strip charts drawn on the right (names from ``video_charts.CHARTS``); () for none.
    azimuth, elevation, distance:
        deg, deg, m: view direction of the ``track``, ``free`` and ``fixed`` cameras
        (``distance`` only for ``free``; ``track`` and ``fixed`` fit what they frame).
    """

    camera: str = "track"
    width: int = 640
    height: int = 480
    fps: float = 30.0
    speed: float = 1.0
    t_start: float = 0.0
    t_end: float | None = None
    shadows: bool | None = None
    reflections: bool = False
    marks: bool = True
    multisample: bool = False
    overlay: bool = True
    charts: tuple[str, ...] = video_charts.CHARTS
    azimuth: float = 160.0
    elevation: float = -28.0
    distance: float = 4.0

    def __post_init__(self) -> None:
        if self.camera not in CAMERAS:
            raise ConfigError(f"unknown camera '{self.camera}'; expected one of {list(CAMERAS)}")
        for name in ("width", "height"):
            value = getattr(self, name)
            if int(value) != value or not 16 <= value <= 4096 or value % 2:
                raise ConfigError(
                    f"video {name} must be an even number of pixels in 16..4096, got {value}"
                )
        for name in ("fps", "speed", "distance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"video {name} must be > 0, got {value}")
        if not (math.isfinite(self.azimuth) and -90.0 < self.elevation < 90.0):
            raise ConfigError(
                f"video view must have a finite azimuth and -90 < elevation < 90 deg, got "
                f"azimuth {self.azimuth}, elevation {self.elevation}"
            )
        unknown = [c for c in self.charts if c not in video_charts.CHARTS]
        if unknown:
            raise ConfigError(
                f"unknown chart '{unknown[0]}'; expected some of {list(video_charts.CHARTS)}"
            )
        if self.t_start < 0.0 or (self.t_end is not None and self.t_end < self.t_start):
            raise ConfigError(
                f"video time window must satisfy 0 <= t_start <= t_end, got "
                f"[{self.t_start}, {self.t_end}] s"
            )


def frame_rows(time: np.ndarray, options: VideoOptions) -> np.ndarray:
    """Telemetry row shown in each video frame.

    Frame ``i`` shows simulated time ``t_i = t_start + speed * i / fps`` (up to ``t_end`` or
    the last row), using the last row recorded at or before ``t_i``.
    """
    if time.size == 0:
        return np.zeros(0, dtype=int)
    t_end = float(time[-1]) if options.t_end is None else min(options.t_end, float(time[-1]))
    if options.t_start > t_end:
        raise ConfigError(
            f"video t_start = {options.t_start} s is after the last telemetry row ({t_end:.3f} s)"
        )
    step = options.speed / options.fps
    count = math.floor((t_end - options.t_start) / step + 1e-9) + 1
    times = options.t_start + step * np.arange(count)
    return np.searchsorted(time, times + 1e-9, side="right") - 1


def write_state(world: World, telemetry: Telemetry, row: int) -> None:
    """Put telemetry row ``row`` into ``world``: vehicle position + quaternion (wxyz) into the
    free joint's ``qpos``, deck (heave, roll, pitch) into the deck joints; then ``mj_forward``."""
    adr = world.vehicle_qpos_adr
    world.data.qpos[adr : adr + 3] = telemetry["position"][row]
    world.data.qpos[adr + 3 : adr + 7] = telemetry["quaternion"][row]
    world.set_deck_state(telemetry["deck_pose"][row], np.zeros(3))
    mujoco.mj_forward(world.model, world.data)


def status(telemetry: Telemetry | Mapping[str, np.ndarray], row: int) -> str:
    """What the vehicle is doing at row ``row``: the recorded flight phase's label
    (``Phase.of(phase).label``); without a recorded phase, whether it is airborne.
    ``telemetry``: a run's, or columns by name (a ``phase`` column optional)."""
    if isinstance(telemetry, Telemetry):
        phase = telemetry.internal("phase") if "phase" in telemetry.internal_names else None
        airborne = telemetry["airborne"]
    else:
        phase, airborne = telemetry.get("phase"), telemetry["airborne"]
    if phase is not None:
        return Phase.of(phase[row]).label
    return "airborne" if airborne[row] else "on the ground or deck"


def status_lines(telemetry: Telemetry | Mapping[str, np.ndarray], row: int) -> list[str]:
    """Overlay text for row ``row``: :func:`status`, simulated time and the active
    disturbance (``telemetry`` as for :func:`status`)."""
    columns = telemetry.columns if isinstance(telemetry, Telemetry) else telemetry
    force = columns["disturbance_force"][row]
    torque = columns["disturbance_torque"][row]
    lines = [status(telemetry, row), f"t = {columns['time'][row]:6.2f} s"]
    if np.any(force != 0.0) or np.any(torque != 0.0):
        f, tau = np.linalg.norm(force), np.linalg.norm(torque)
        lines.append(f"disturbance |F| = {f:.2f} N, |T| = {tau:.2f} N m")
    return lines


def _fixed_camera(
    model: mujoco.MjModel, telemetry: Telemetry, rows: np.ndarray, options: VideoOptions
) -> mujoco.MjvCamera:
    """A still free camera whose view holds the flown path of ``rows`` and the deck centre."""
    points = np.vstack([telemetry["position"][rows], model.body("deck").pos[None, :]])
    low, high = points.min(axis=0), points.max(axis=0)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (low + high) / 2.0
    radius = max(float(np.linalg.norm(high - low)) / 2.0, 1.5)
    fovy = math.radians(float(model.vis.global_.fovy))
    camera.distance = 1.2 * radius / math.tan(fovy / 2.0)
    camera.azimuth = options.azimuth
    camera.elevation = options.elevation
    return camera


class FrameRenderer:
    """Offscreen renderer for one model at one frame size (a context manager).

    Sets the model's ``vis.global_.offwidth/offheight`` to cover the frame, its
    ``vis.quality.offsamples`` to 0 unless ``options.multisample`` and its shadow map to
    :data:`SHADOW_SIZE` (visual fields only, physics is unaffected).
    """

    def __init__(
        self, model: mujoco.MjModel, options: VideoOptions, camera: int | str | mujoco.MjvCamera
    ):
        gl.configure()
        vis = model.vis
        vis.global_.offwidth = max(int(vis.global_.offwidth), options.width)
        vis.global_.offheight = max(int(vis.global_.offheight), options.height)
        if not options.multisample:
            vis.quality.offsamples = 0
        vis.quality.shadowsize = SHADOW_SIZE
        self.options = options
        self.camera = camera
        self._renderer = mujoco.Renderer(model, options.height, options.width, max_geom=MAX_GEOM)
        shadows = options.shadows
        if shadows is None:
            shadows = gl.software_renderer() is None
        self.shadows = shadows
        """Whether shadows are drawn (``options.shadows`` with None resolved)."""
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = options.reflections
        flags[mujoco.mjtRndFlag.mjRND_FOG] = options.marks
        self._room = 1.0 - video_charts.CHART_WIDTH if options.charts else 1.0

    @property
    def scene(self) -> mujoco.MjvScene:
        """The scene of the last frame (its camera and geoms, marks included)."""
        return self._renderer.scene

    def frame(
        self,
        data: mujoco.MjData,
        lines: list[str],
        marks: Sequence[video_marks.Mark] = (),
        *,
        camera: mujoco.MjvCamera | None = None,
        world: Callable[[mujoco.MjvScene], None] | None = None,
    ) -> np.ndarray:
        """Render ``data`` (positions already computed by ``mj_forward``) with ``marks``
        added to the scene and the overlay ``lines``; returns (height, width, 3) uint8 RGB.

        ``camera``: this frame's camera instead of the renderer's; ``world``: called with
        the scene before the marks are added (the ship and the sea)."""
        self._renderer.update_scene(data, camera=self.camera if camera is None else camera)
        if world is not None:
            world(self._renderer.scene)
        video_marks.add_marks(self._renderer.scene, marks)
        image = self._renderer.render()
        if self.options.overlay and lines:
            image = _draw_overlay(image, lines, self._room)
        return image

    def close(self) -> None:
        """Free the OpenGL context."""
        self._renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, ValueError, OSError):
        return ImageFont.load_default()


def overlay_box(
    lines: list[str], width: int, height: int, room: float = 1.0
) -> tuple[int, tuple[int, int, int, int]]:
    """Font size and box (left, top, right, bottom) of the status text in a frame of
    ``width`` x ``height`` pixels: ``height / 32`` pixels high, smaller where the widest
    line would not fit in ``room`` (a fraction) of the width; the box lies in the frame."""
    text = "\n".join(lines)
    margin = max(4, height // 80)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    size = max(10, height // 32)
    while True:
        *_, right, bottom = probe.multiline_textbbox(
            (margin, margin), text, font=_font(size), spacing=2
        )
        if (right + margin <= room * width and bottom + margin <= height) or size <= 4:
            break
        size -= 1
    return size, (0, 0, min(width, right + margin), min(height, bottom + margin))


def _draw_overlay(image: np.ndarray, lines: list[str], room: float) -> np.ndarray:
    """Draw ``lines`` in white on a dark box in the top-left corner (only that region is
    converted to PIL, which keeps the overlay cheap)."""
    size, (_, _, w, h) = overlay_box(lines, image.shape[1], image.shape[0], room)
    margin = max(4, image.shape[0] // 80)
    region = Image.fromarray(image[:h, :w])
    dark = Image.new("RGB", region.size, (0, 0, 0))
    region = Image.blend(region, dark, 0.6)
    ImageDraw.Draw(region).multiline_text(
        (margin, margin), "\n".join(lines), font=_font(size), fill=(255, 255, 255), spacing=2
    )
    out = image.copy()
    out[:h, :w] = np.asarray(region)
    return out


def _deck_frames(
    world: World, telemetry: Telemetry, rows: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Deck top-surface centre (n, 3) and rotation (n, 3, 3) at each of ``rows``."""
    deck = world.model.body("deck").id
    centres, rotations = np.empty((rows.size, 3)), np.empty((rows.size, 3, 3))
    for k, row in enumerate(rows):
        world.set_deck_state(telemetry["deck_pose"][int(row)], np.zeros(3))
        mujoco.mj_kinematics(world.model, world.data)
        centres[k] = world.data.xpos[deck]
        rotations[k] = world.data.xmat[deck].reshape(3, 3)
    return centres, rotations


def clear_frame(options: VideoOptions) -> Frame:
    """The part of the picture, in normalised image coordinates, that the strip charts
    and the status text leave clear: where the composed cameras keep the vehicle."""
    right = 0.92
    if options.overlay and options.charts:
        right = 1.0 - 2.0 * video_charts.CHART_WIDTH - 0.06
    return Frame(right=right)


def camera_plan(
    world: World, telemetry: Telemetry, rows: np.ndarray, scenario: Scenario, options: VideoOptions
) -> CameraPath | int | str | mujoco.MjvCamera:
    """The camera of every frame of ``rows``: a :class:`CameraPath` for the composed
    cameras, one camera for ``fixed`` and ``free`` (module docstring)."""
    if options.camera in COMPOSED:
        position = telemetry["position"][rows]
        q = telemetry["quaternion"][rows]
        w, x, y, z = q.T
        yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        corners = centres = None
        clearance = np.full(rows.size, np.inf)
        deck_camera = np.array([3.2, -3.2, 2.4])
        if scenario.deck.enabled:
            centres, rotations = _deck_frames(world, telemetry, rows)
            sx, sy = scenario.deck.size
            local = np.array([[a * sx / 2, b * sy / 2, 0.0] for a in (-1, 1) for b in (-1, 1)])
            corners = centres[:, None, :] + np.einsum("nij,kj->nki", rotations, local)
            clearance = position[:, 2] - centres[:, 2]
            deck_camera = np.array([1.6 * sx, -1.6 * sy, scenario.deck.height + 0.95 * sx])
        phase = telemetry.internal("phase")[rows] if "phase" in telemetry.internal_names else None
        return camera_path(
            options.camera,
            position=position,
            yaw=yaw,
            deck_centre=centres,
            deck_corners=corners,
            needed=deck_needed(phase, telemetry["airborne"][rows], clearance),
            dt=options.speed / options.fps,
            fovy=float(world.model.vis.global_.fovy),
            aspect=options.width / options.height,
            box=clear_frame(options),
            azimuth=options.azimuth,
            elevation=options.elevation,
            deck_camera=deck_camera,
        )
    if options.camera == "fixed":
        return _fixed_camera(world.model, telemetry, rows, options)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    camera.trackbodyid = world.model.body("quadrotor").id
    camera.distance = options.distance
    camera.azimuth = options.azimuth
    camera.elevation = options.elevation
    return camera


class _World:
    """The ship and the sea of one run, added to each frame's scene."""

    def __init__(self, world: World, scenario: Scenario):
        self._deck = world.model.body("deck").id if scenario.deck.enabled else None
        level = video_world.sea_level(scenario)
        self._ship = (
            video_world.ship(scenario.deck.size, scenario.deck.height - level)
            if scenario.deck.enabled
            else []
        )
        self.sea = video_world.SeaMesh(video_world.sea_state(scenario), level=level)
        self._caps = video_marks.whitecaps()
        self._data = world.data
        self.t = 0.0
        world.model.geom_rgba[world.model.geom("floor").id, 3] = 0.0  # the sea mesh is the sea

    def marks(self) -> list[video_marks.Mark]:
        """The ship at the deck's pose now and whitecaps riding the sea at time ``t``."""
        out: list[video_marks.Mark] = []
        if self._deck is not None:
            centre = self._data.xpos[self._deck]
            rot = self._data.xmat[self._deck].reshape(3, 3)
            for kind, size, pos, mat, rgba in video_world.place(self._ship, centre, rot):
                out.append(video_marks.Shape(kind, size, pos, mat, rgba))
        caps = self._caps
        x = np.array([c.pos[0] for c in caps])
        y = np.array([c.pos[1] for c in caps])
        z = self.sea.sea.height(x, y, self.t)
        level = self.sea.level
        crest = max(self.sea.sea.crest, 1e-9)
        for cap, h in zip(caps, z, strict=True):
            alpha = float(np.clip((h / crest - 0.1) * 2.0, 0.0, 0.8))
            if alpha > 0.05:
                pos = np.array([cap.pos[0], cap.pos[1], level + h + 0.04])
                out.append(
                    video_marks.Shape(cap.kind, cap.size, pos, cap.mat, (*cap.rgba[:3], alpha))
                )
        return out

    def __call__(self, scene: mujoco.MjvScene) -> None:
        self.sea.add(scene, self.t)


def render_frames(
    telemetry: Telemetry,
    scenario: Scenario,
    options: VideoOptions = VideoOptions(),
    *,
    on_scene: Callable[[mujoco.MjvScene], None] | None = None,
    frames: Sequence[int] | None = None,
) -> Iterator[np.ndarray]:
    """Yield the video's frames, (height, width, 3) uint8, one per :func:`frame_rows` entry.

    ``on_scene``: called with each frame's ``mjvScene`` (camera and geoms, marks included)
    right after it is drawn, e.g. to check what the camera saw. ``frames``: draw only these
    frame indices (the cameras and charts are still those of the whole video).
    """
    rows = frame_rows(telemetry["time"], options)
    world = scenario_world(scenario)
    plan = camera_plan(world, telemetry, rows, scenario, options)
    marks = video_marks.FrameMarks(world.model, telemetry, scenario) if options.marks else None
    surroundings = None
    if options.marks:
        video_marks.dress_model(world.model)
        video_world.dress_sky(world.model)
        surroundings = _World(world, scenario)
    charts = None
    time = telemetry["time"]
    t0, t1 = float(time[rows[0]]), float(time[rows[-1]])
    if t1 <= t0:  # a still: the whole run
        t0, t1 = float(time[0]), float(time[-1])
    if options.charts and options.overlay:
        samples = frame_rows(
            time,
            dataclasses.replace(
                options, t_start=t0, t_end=t1, fps=1.0, speed=max(t1 - t0, 1e-9) / 400.0
            ),
        )
        charts = video_charts.StripCharts(
            video_charts.charts_from_telemetry(telemetry, scenario, options.charts, samples),
            options.width,
            options.height,
            span=(t0, t1),
        )
    camera = mujoco.MjvCamera() if isinstance(plan, CameraPath) else plan
    with FrameRenderer(world.model, options, camera) as renderer:
        for k in range(rows.size) if frames is None else frames:
            row = int(rows[k])
            write_state(world, telemetry, row)
            if isinstance(plan, CameraPath):
                plan.camera(k, camera)
            extra: list[video_marks.Mark] = []
            if surroundings is not None:
                surroundings.t = float(telemetry["time"][row])
                extra += surroundings.marks()
            if marks is not None:
                extra += marks.marks(world.data, row)
            frame = renderer.frame(
                world.data, status_lines(telemetry, row), extra, world=surroundings
            )
            if charts is not None:
                frame = charts.draw(frame, (float(time[row]) - t0) / max(t1 - t0, 1e-9))
            if on_scene is not None:
                on_scene(renderer.scene)
            yield frame


def render_still(
    telemetry: Telemetry, scenario: Scenario, path: Path, options: VideoOptions = VideoOptions()
) -> Path:
    """Write the frame at ``options.t_start`` as a PNG at ``path``: the frame a video of the
    whole run would show at that time (cameras and charts planned over the whole run),
    under a temporary name renamed when whole."""
    from quadsim.sinks.outputs import atomic_file

    image = Image.fromarray(still_frame(telemetry, scenario, options.t_start, options))
    with atomic_file(Path(path)) as fh:
        image.save(fh, format="PNG")
    return path


def still_frame(
    telemetry: Telemetry, scenario: Scenario, t: float, options: VideoOptions = VideoOptions()
) -> np.ndarray:
    """The frame at simulated time ``t`` of a video of the whole run made with ``options``
    (its frames shifted in time so that one falls on ``t``)."""
    step = options.speed / options.fps
    t = min(max(t, 0.0), float(telemetry["time"][-1]))
    whole = dataclasses.replace(options, t_start=t - step * math.floor(t / step + 1e-9), t_end=None)
    k = round((t - whole.t_start) / step)
    return next(iter(render_frames(telemetry, scenario, whole, frames=[k])))


def render_video(
    telemetry: Telemetry,
    scenario: Scenario,
    path: Path,
    options: VideoOptions = VideoOptions(),
    *,
    progress: bool = True,
) -> int:
    """Render the run to an H.264 MP4 at ``path`` (written under a temporary name, then
    moved into place); returns the number of frames. A tqdm bar shows progress.

    Encoded at constant quality :data:`CRF` (visually lossless for these scenes: sea,
    deck and thin marks stay sharp).
    """
    path = Path(path)
    rows = frame_rows(telemetry["time"], options)
    tmp = path.with_name(path.stem + ".partial" + path.suffix)
    writer = imageio_ffmpeg.write_frames(
        str(tmp),
        (options.width, options.height),
        fps=options.fps,
        codec="libx264",
        quality=None,
        macro_block_size=2,
        ffmpeg_log_level="error",
        output_params=["-preset", "fast", "-crf", str(CRF), "-movflags", "+faststart"],
    )
    count = 0
    done = False
    try:
        writer.send(None)
        for frame in tqdm(
            render_frames(telemetry, scenario, options),
            total=rows.size,
            unit="frame",
            disable=not progress,
            leave=False,
            desc="rendering",
        ):
            writer.send(np.ascontiguousarray(frame))
            count += 1
        writer.close()
        done = True
    except (OSError, RuntimeError) as exc:  # ffmpeg could not write (a broken pipe, its log)
        raise _encoder_error(path, exc) from None
    finally:
        if not done:
            with contextlib.suppress(Exception):
                writer.close()
            tmp.unlink(missing_ok=True)
    try:
        os.replace(tmp, path)
    except OSError as exc:
        raise _encoder_error(path, exc) from None
    return count


def _encoder_error(path: Path, exc: BaseException) -> ConfigError:
    """One paragraph for a video ffmpeg could not write (full disk, unwritable folder, a
    name ffmpeg cannot take), naming ``path`` instead of the encoder's dump."""
    what = exc.strerror if isinstance(exc, OSError) and exc.strerror else type(exc).__name__
    return ConfigError(
        f"cannot write the video {path} ({what}; the encoder stopped); nothing was written "
        "under that name: choose a writable .mp4 path with enough free space",
        source="--out",
    )
