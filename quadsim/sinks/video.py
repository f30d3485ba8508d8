"""Headless MP4 video of a run, replayed from its telemetry into MuJoCo (no re-simulation).

For each video frame the recorded vehicle pose (position and quaternion) and deck pose of
the telemetry row at that simulated time are written into ``qpos``, ``mj_forward`` places
the bodies, and MuJoCo's offscreen ``mujoco.Renderer`` draws the frame. A frame therefore
shows exactly the state the physics had at that row: rendering during a run and replaying
its telemetry afterwards give the same pixels (tests/sinks/test_video.py).

Each frame also carries marks that exist only in the picture (:mod:`quadsim.sinks.video_marks`:
thrust arrows, the disturbance arrow with its name, the reference point, a trail, helipad
markings and a sea surface), appended to MuJoCo's ``mjvScene`` after ``update_scene``.

Speed on CPU-only machines is set by software OpenGL (Mesa llvmpipe). Shadows are on by
default with a hardware OpenGL driver and off with a CPU rasteriser (``--shadows`` forces
them); reflections and multisampling are off. The OpenGL backend is chosen by
:func:`quadsim.sinks.gl.configure` (EGL, else OSMesa) when the first :class:`FrameRenderer`
is made; the command line calls it before MuJoCo is imported. ``docs/video.md`` gives the
measured frame rates.

Cameras
-------
``track``  (default) follows the vehicle, its reference and the deck together, keeping all
           in frame (:mod:`quadsim.sinks.video_camera`);
``chase``  the model's ``chase`` camera: behind the vehicle, following its centre of mass;
``deck``   the model's ``deck`` camera: fixed in the world, aimed at the deck;
``fixed``  a still camera framing the whole flown path and the deck;
``free``   an orbit camera tracking the vehicle at ``azimuth``/``elevation``/``distance``.
"""

from __future__ import annotations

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

from quadsim.config.scenario import Scenario
from quadsim.errors import ConfigError
from quadsim.physics.from_scenario import scenario_world
from quadsim.physics.world import World
from quadsim.sim.telemetry import Telemetry
from quadsim.sinks import gl, video_marks
from quadsim.sinks.video_camera import VEHICLE_RADIUS, track_camera

__all__ = [
    "CAMERAS",
    "CRF",
    "SHADOW_SIZE",
    "FrameRenderer",
    "VideoOptions",
    "frame_rows",
    "render_frames",
    "render_still",
    "render_video",
    "status_lines",
    "write_state",
]

CAMERAS = ("track", "chase", "deck", "fixed", "free")
"""Camera names accepted by :class:`VideoOptions` (module docstring)."""

SHADOW_SIZE = 1024
"""Shadow-map texture size, pixels: 1024 draws crisp shadows of the airframe at the framed
distances and renders about 25 % faster than the model's 2048 in software OpenGL."""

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
        Frame size, pixels; even (H.264 with 4:2:0 chroma needs even sizes).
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
        Draw the marks of :mod:`quadsim.sinks.video_marks` and the sea and deck colours.
    multisample:
        Keep the model's offscreen multisampling (``offsamples``) instead of 0.
    overlay:
        Draw simulated time and status (on deck / airborne, disturbance) top left.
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


def status_lines(columns: Mapping[str, np.ndarray], row: int) -> list[str]:
    """Overlay text for telemetry row ``row``: simulated time, lift-off state, active
    disturbance. ``columns``: telemetry columns by name (``Telemetry.columns``)."""
    force = columns["disturbance_force"][row]
    torque = columns["disturbance_torque"][row]
    lines = [
        f"t = {columns['time'][row]:7.3f} s",
        "airborne" if columns["airborne"][row] else "on deck / not lifted off",
    ]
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
        self._renderer = mujoco.Renderer(model, options.height, options.width)
        shadows = options.shadows
        if shadows is None:
            shadows = gl.software_renderer() is None
        self.shadows = shadows
        """Whether shadows are drawn (``options.shadows`` with None resolved)."""
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = options.reflections
        self._font = _font(options.height)

    @property
    def scene(self) -> mujoco.MjvScene:
        """The scene of the last frame (its camera and geoms, marks included)."""
        return self._renderer.scene

    def frame(
        self, data: mujoco.MjData, lines: list[str], marks: Sequence[video_marks.Mark] = ()
    ) -> np.ndarray:
        """Render ``data`` (positions already computed by ``mj_forward``) with ``marks``
        added to the scene and the overlay ``lines``; returns (height, width, 3) uint8 RGB."""
        self._renderer.update_scene(data, camera=self.camera)
        video_marks.add_marks(self._renderer.scene, marks)
        image = self._renderer.render()
        if self.options.overlay and lines:
            image = _draw_overlay(image, lines, self._font)
        return image

    def close(self) -> None:
        """Free the OpenGL context."""
        self._renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _font(height: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    size = max(10, height // 32)
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, ValueError, OSError):
        return ImageFont.load_default()


def _draw_overlay(
    image: np.ndarray, lines: list[str], font: ImageFont.ImageFont | ImageFont.FreeTypeFont
) -> np.ndarray:
    """Draw ``lines`` in white on a dark box in the top-left corner (only that region is
    converted to PIL, which keeps the overlay cheap)."""
    text = "\n".join(lines)
    margin = max(4, image.shape[0] // 80)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    *_, right, bottom = probe.multiline_textbbox((margin, margin), text, font=font, spacing=2)
    w = min(image.shape[1], right + margin)
    h = min(image.shape[0], bottom + margin)
    region = Image.fromarray(image[:h, :w])
    dark = Image.new("RGB", region.size, (0, 0, 0))
    region = Image.blend(region, dark, 0.6)
    ImageDraw.Draw(region).multiline_text(
        (margin, margin), text, font=font, fill=(255, 255, 255), spacing=2
    )
    out = image.copy()
    out[:h, :w] = np.asarray(region)
    return out


def _camera(
    world: World, telemetry: Telemetry, rows: np.ndarray, options: VideoOptions
) -> int | str | mujoco.MjvCamera:
    if options.camera in ("chase", "deck"):
        return options.camera
    if options.camera == "fixed":
        return _fixed_camera(world.model, telemetry, rows, options)
    camera = mujoco.MjvCamera()
    if options.camera == "track":
        return camera  # aimed at every frame by _aim
    camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    camera.trackbodyid = world.model.body("quadrotor").id
    camera.distance = options.distance
    camera.azimuth = options.azimuth
    camera.elevation = options.elevation
    return camera


def _aim(
    camera: mujoco.MjvCamera,
    world: World,
    telemetry: Telemetry,
    row: int,
    scenario: Scenario,
    options: VideoOptions,
) -> None:
    """Aim the ``track`` camera at row ``row``'s vehicle, reference and deck (after
    :func:`write_state`, which has placed the deck)."""
    spheres = [
        (telemetry["position"][row], VEHICLE_RADIUS),
        (telemetry["reference_position"][row], 0.2),
    ]
    if scenario.deck.enabled:
        half_diagonal = math.hypot(*scenario.deck.size) / 2.0
        spheres.append((world.data.xpos[world.model.body("deck").id], half_diagonal))
    track_camera(
        camera,
        spheres,
        fovy_deg=float(world.model.vis.global_.fovy),
        aspect=options.width / options.height,
        azimuth=options.azimuth,
        elevation=options.elevation,
    )


def render_frames(
    telemetry: Telemetry,
    scenario: Scenario,
    options: VideoOptions = VideoOptions(),
    *,
    on_scene: Callable[[mujoco.MjvScene], None] | None = None,
) -> Iterator[np.ndarray]:
    """Yield the video's frames, (height, width, 3) uint8, one per :func:`frame_rows` entry.

    ``on_scene``: called with each frame's ``mjvScene`` (camera and geoms, marks included)
    right after it is drawn, e.g. to check what the camera saw.
    """
    rows = frame_rows(telemetry["time"], options)
    world = scenario_world(scenario)
    marks = video_marks.FrameMarks(world.model, telemetry, scenario) if options.marks else None
    if options.marks:
        video_marks.dress_model(world.model)
    camera = _camera(world, telemetry, rows, options)
    with FrameRenderer(world.model, options, camera) as renderer:
        for row in rows:
            row = int(row)
            write_state(world, telemetry, row)
            if options.camera == "track":
                _aim(camera, world, telemetry, row, scenario, options)
            extra = marks.marks(world.data, row) if marks is not None else []
            frame = renderer.frame(world.data, status_lines(telemetry.columns, row), extra)
            if on_scene is not None:
                on_scene(renderer.scene)
            yield frame


def render_still(
    telemetry: Telemetry, scenario: Scenario, path: Path, options: VideoOptions = VideoOptions()
) -> Path:
    """Write the frame at ``options.t_start`` as a PNG at ``path``."""
    single = dataclasses.replace(options, t_end=options.t_start)
    Image.fromarray(next(iter(render_frames(telemetry, scenario, single)))).save(path)
    return path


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
    writer.send(None)
    count = 0
    done = False
    try:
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
        done = True
    finally:
        writer.close()
        if not done:
            tmp.unlink(missing_ok=True)
    os.replace(tmp, path)
    return count
