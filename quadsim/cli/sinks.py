"""Command-line glue for the sinks: ``--rerun``/``--video`` options, ``quadsim render`` and
``quadsim view``.

Sinks read finished telemetry: ``quadsim scenario NAME --video`` renders the
run's telemetry after the loop has finished, exactly as ``quadsim render RUN_DIR`` does
from ``telemetry.npz`` afterwards. This module imports neither MuJoCo nor rerun at import
time, so :func:`prepare` can choose the OpenGL backend before MuJoCo is first imported.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from quadsim.errors import ConfigError, QuadsimError
from quadsim.sinks import gl
from quadsim.sinks.progress import wanted

if TYPE_CHECKING:
    from quadsim.config.scenario import Scenario
    from quadsim.sim.result import RunResult
    from quadsim.sim.telemetry import Telemetry
    from quadsim.sinks.video import VideoOptions

__all__ = [
    "COMMANDS",
    "add_commands",
    "add_sink_arguments",
    "load_run",
    "prepare",
    "run_command",
    "run_video",
    "screenshot",
    "stream_sinks",
    "viewer_executable",
    "write_recording_file",
]

COMMANDS = ("render", "view")
"""Subcommands added by :func:`add_commands` and run by :func:`run_command`."""

_LOAD_WAIT = 2.0
"""s (wall clock) the headless viewer is given to load a recording before a screenshot."""
_SETTLE_WAIT = 4.0
"""s for the viewer to draw at the new time and fade its start-up notifications."""

RECORDING_NAME = "run.rrd"
VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv")
"""Containers ``quadsim render --out`` writes H.264 video into."""
CAMERAS = ("track", "chase", "deck", "side", "fixed", "free")
"""``quadsim.sinks.video.CAMERAS``, repeated here so the parser needs no MuJoCo import."""
VIEW_DEFAULTS = {"azimuth": 160.0, "elevation": -28.0, "distance": 4.0}
CHARTS = ("attitude", "disturbance", "rotors")
"""``quadsim.sinks.video_charts.CHARTS``, repeated for the same reason."""
"""deg, deg, m: ``VideoOptions``' view defaults, repeated for the same reason."""
CAMERA_HELP = {
    "track": "follows the vehicle from a fixed direction, deck in view near it (default)",
    "chase": "behind the vehicle along its heading, deck in view near it",
    "deck": "stands off the helipad, turning to follow the vehicle",
    "side": "level, along the deck's roll axis (the slope of a pivot take-off)",
    "fixed": "still, framing the whole flown path and the deck",
    "free": "orbits the vehicle at a fixed distance",
}
"""One line per camera, for ``quadsim list`` and ``--help``."""


def video_name(camera: str) -> str:
    """File name of a run's video from ``camera``: ``video_<camera>.mp4``."""
    return f"video_{camera}.mp4"


def still_name(camera: str, t: float) -> str:
    """File name of a still at simulated time ``t``: ``still_<camera>_<t>s.png``."""
    return f"still_{camera}_{t:g}s.png"


def load_run(run_dir: Path) -> tuple[Telemetry, Scenario]:
    """A complete run folder's telemetry and its (re-validated) effective scenario;
    ConfigError for a folder that is incomplete or damaged
    (:func:`quadsim.sinks.run_folder.read_run`)."""
    from quadsim.config.scenario import load_scenario
    from quadsim.sinks.run_folder import read_run

    run = read_run(run_dir)
    scenario, _ = load_scenario(run.info["document"], source=str(run.path / "run.json"))
    return run.telemetry, scenario


# ---------------------------------------------------------------------------- arguments
def _finite(text: str) -> float:
    """A finite number (argparse type): ``nan`` and ``inf`` are refused."""
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text}")
    return value


def _positive(text: str) -> float:
    value = _finite(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _chart_list(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    unknown = [n for n in names if n not in CHARTS]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown chart {unknown[0]!r}; expected some of {','.join(CHARTS)}"
        )
    return names


def _add_video_options(parser: argparse.ArgumentParser) -> None:
    from_video = "video (with --video, or 'quadsim render')"
    g = parser.add_argument_group(from_video)
    g.add_argument(
        "--camera",
        choices=CAMERAS,
        default="track",
        help="view (default track; 'quadsim list' describes each)",
    )
    g.add_argument("--width", type=int, default=1280, help="pixels (even; default 1280)")
    g.add_argument("--height", type=int, default=720, help="pixels (even; default 720)")
    g.add_argument("--fps", type=_positive, default=30.0, help="frames per second (default 30)")
    g.add_argument(
        "--speed", type=_positive, default=1.0, help="simulated s per video s (default 1)"
    )
    g.add_argument("--t-start", type=_finite, default=0.0, help="first simulated time, s")
    g.add_argument("--t-end", type=_finite, help="last simulated time, s (default: the end)")
    g.add_argument(
        "--shadows",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="draw shadows (default: on with a GPU driver, off with software OpenGL, where "
        "they halve the frame rate)",
    )
    g.add_argument(
        "--azimuth",
        type=_finite,
        default=VIEW_DEFAULTS["azimuth"],
        help="view direction of the track, free and fixed cameras, deg about world z "
        "(default %(default)g; 0 looks along +x, 90 along +y)",
    )
    g.add_argument(
        "--elevation",
        type=_finite,
        default=VIEW_DEFAULTS["elevation"],
        help="view elevation of those cameras, deg (default %(default)g; negative: from above)",
    )
    g.add_argument(
        "--distance",
        type=_positive,
        default=VIEW_DEFAULTS["distance"],
        help="m from the vehicle of the free camera (default %(default)g)",
    )
    g.add_argument("--no-overlay", action="store_true", help="no status text and no charts")
    g.add_argument(
        "--charts",
        type=_chart_list,
        default=CHARTS,
        help=f"strip charts on the right, comma-separated from {','.join(CHARTS)} (default all)",
    )
    g.add_argument(
        "--no-charts", dest="charts", action="store_const", const=(), help="no strip charts"
    )
    g.add_argument(
        "--no-marks",
        action="store_true",
        help="the bare physics model: no ship, sea or sky, no arrows, reference, trail or helipad",
    )


def add_sink_arguments(parser: argparse.ArgumentParser) -> None:
    """``--rerun``, ``--rerun-spawn``, ``--rerun-connect``, ``--rerun-rate``, ``--video`` and
    the video options, for ``quadsim scenario``."""
    g = parser.add_argument_group("rerun recording")
    g.add_argument(
        "--rerun", action="store_true", help=f"write {RECORDING_NAME} into the run folder"
    )
    g.add_argument(
        "--rerun-spawn", action="store_true", help="also stream to a newly started rerun viewer"
    )
    g.add_argument(
        "--rerun-connect", metavar="ADDR", help="also stream to a viewer at HOST:PORT or URL"
    )
    g.add_argument(
        "--rerun-rate",
        type=_finite,
        default=50.0,
        metavar="HZ",
        help="sample rate of the 3-D scene (default 50; plots keep every step; 0: all)",
    )
    parser.add_argument(
        "--video", action="store_true", help="render video_<camera>.mp4 into the run folder"
    )
    _add_video_options(parser)


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Add ``quadsim render RUN_DIR`` and ``quadsim view RUN_DIR`` to the subcommands."""
    render = sub.add_parser(
        "render",
        help="render a finished run's telemetry to video_<camera>.mp4 (or a .png still)",
    )
    render.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    render.add_argument(
        "--out",
        type=Path,
        help="output file (default RUN_DIR/video_<camera>.mp4, or RUN_DIR/still_<camera>_<T>s.png "
        "with --still); a .png writes one still at --t-start",
    )
    render.add_argument(
        "--still", type=_finite, metavar="T", help="write one PNG frame at simulated time T, s"
    )
    render.add_argument("--overwrite", action="store_true", help="replace an existing output file")
    _add_video_options(render)
    view = sub.add_parser(
        "view",
        help=f"open a run's {RECORDING_NAME} in the rerun viewer (written if missing)",
    )
    view.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    view.add_argument(
        "--screenshot",
        type=Path,
        metavar="PNG",
        help="save a screenshot of the default layout with a headless viewer, then quit",
    )
    view.add_argument("--at", type=_finite, help="simulated time for --screenshot, s (default end)")


MAX_FRAMES = 1_000_000
"""Most frames one video may have (9 h at 30 fps), checked before any is rendered."""


def check_frames(telemetry: Telemetry, options: VideoOptions) -> None:
    """ConfigError (exit 2) for a video of more than :data:`MAX_FRAMES` frames, counted from
    the time window, ``--fps`` and ``--speed`` without making them."""
    end = float(telemetry["time"][-1]) if telemetry.rows else 0.0
    t_end = end if options.t_end is None else min(options.t_end, end)
    frames = max(t_end - options.t_start, 0.0) * options.fps / options.speed + 1
    if frames > MAX_FRAMES:
        raise ConfigError(
            f"the video would have {frames:,.0f} frames ({t_end - options.t_start:g} s simulated "
            f"at --fps {options.fps:g} and --speed {options.speed:g}), more than the "
            f"{MAX_FRAMES:,} allowed; lower --fps, raise --speed or shorten --t-start/--t-end",
            source="command line",
        )


def _video_options(args: argparse.Namespace) -> VideoOptions:
    from quadsim.sinks.video import VideoOptions

    return VideoOptions(
        camera=args.camera,
        width=args.width,
        height=args.height,
        fps=args.fps,
        speed=args.speed,
        t_start=args.t_start,
        t_end=args.t_end,
        shadows=args.shadows,
        overlay=not args.no_overlay,
        charts=args.charts,
        marks=not args.no_marks,
        azimuth=args.azimuth,
        elevation=args.elevation,
        distance=args.distance,
    )


def prepare(args: argparse.Namespace) -> None:
    """Choose the OpenGL backend when a video will be rendered; call before MuJoCo is
    imported (i.e. before importing quadsim.sim).

    With ``--video`` a missing backend does not stop the run: the error is raised by
    :func:`run_sinks` once everything else is written."""
    quiet = getattr(args, "quiet", False)  # --quiet: no note on the OSMesa fallback
    if getattr(args, "command", None) == "render":
        gl.configure(quiet=quiet)
    elif getattr(args, "video", False):
        with contextlib.suppress(gl.GLUnavailableError):
            gl.configure(quiet=quiet)


# ------------------------------------------------------------------------------ running
def write_recording_file(args: argparse.Namespace, result: RunResult, out_dir: Path) -> list[str]:
    """``--rerun``: write ``run.rrd`` (under a temporary name, then renamed); returns its
    name."""
    from quadsim.sinks.recording import write_recording

    tmp = out_dir / "run.partial.rrd"
    try:
        write_recording(result.telemetry, result.scenario, tmp, scene_rate=args.rerun_rate)
        os.replace(tmp, out_dir / RECORDING_NAME)
    finally:
        tmp.unlink(missing_ok=True)
    return [RECORDING_NAME]


def stream_sinks(args: argparse.Namespace, result: RunResult) -> list[str]:
    """``--rerun-spawn`` / ``--rerun-connect``: stream the run to a viewer (no file)."""
    spawn = args.rerun_spawn and _has_display()
    if args.rerun_spawn and not spawn:
        print(
            "quadsim: --rerun-spawn: no display here, no viewer started; open the recording "
            "elsewhere with 'quadsim view RUN_DIR' (add --rerun to write it)",
            file=sys.stderr,
        )
    if spawn or args.rerun_connect:
        from quadsim.sinks.recording import stream_recording

        try:
            stream_recording(
                result.telemetry,
                result.scenario,
                spawn=spawn,
                connect=args.rerun_connect,
                scene_rate=args.rerun_rate,
            )
        except QuadsimError as exc:
            print(f"quadsim: warning: {exc}", file=sys.stderr)
    return []


def run_video(args: argparse.Namespace, result: RunResult, out_dir: Path) -> str:
    """Render ``--video``; returns the file name. A missing OpenGL backend is one paragraph
    (exit 2) that lists the run's outputs already written."""
    try:
        gl.configure()
    except gl.GLUnavailableError as exc:
        done = ", ".join(sorted(p.name for p in out_dir.iterdir() if not p.name.startswith(".")))
        raise gl.GLUnavailableError(
            f"--video: {exc.detail}. The run itself finished; its other outputs are in "
            f"{out_dir}/ ({done}); render the video later with 'quadsim render {out_dir}'",
            source="command line",
        ) from None
    from quadsim.sinks.video import render_video

    name = video_name(args.camera)
    check_frames(result.telemetry, _video_options(args))
    render_video(
        result.telemetry,
        result.scenario,
        out_dir / name,
        _video_options(args),
        progress=wanted(args.quiet),
    )
    return name


def run_command(args: argparse.Namespace) -> int:
    """Run ``quadsim render`` or ``quadsim view``; returns the exit status."""
    if args.command == "render":
        return _cmd_render(args)
    return _cmd_view(args)


def _output_path(args: argparse.Namespace) -> Path:
    """Where ``quadsim render`` writes; ConfigError if that file exists without
    ``--overwrite`` (a finished run's video is never replaced silently)."""
    if args.out is not None:
        out = args.out
    elif args.still is not None:
        out = args.run_dir / still_name(args.camera, args.still)
    else:
        out = args.run_dir / video_name(args.camera)
    from quadsim.sinks.outputs import check_target

    check_target(out)
    still = args.still is not None or out.suffix.lower() == ".png"
    if not still and out.suffix.lower() not in VIDEO_SUFFIXES:
        raise ConfigError(
            f"{out}: a video is written as {', '.join(VIDEO_SUFFIXES)} (or a still as .png), "
            f"not {out.suffix or 'a name without a suffix'}; choose such an --out",
            source="--out",
        )
    if out.exists() and not args.overwrite:
        raise ConfigError(
            f"{out} exists; expected a new file: pass --overwrite to replace it, or --out "
            "PATH (or another --camera) to write elsewhere",
            source="command line",
        )
    return out


def _cmd_render(args: argparse.Namespace) -> int:
    gl.configure()
    from quadsim.sinks.video import render_still, render_video

    telemetry, scenario = load_run(args.run_dir)
    if args.still is not None:
        end = float(telemetry["time"][-1])
        if not 0.0 <= args.still <= end:
            raise ConfigError(
                f"got {args.still:g} s, expected a time within the run, 0 to {end:g} s",
                source="--still",
            )
        args.t_start = args.still
    options = _video_options(args)
    out = _output_path(args)
    if args.still is not None or out.suffix.lower() == ".png":
        render_still(telemetry, scenario, out, options)
        print(f"still      {out} (t = {options.t_start:g} s, camera {options.camera})")
        return 0
    check_frames(telemetry, options)
    start = time.perf_counter()
    frames = render_video(telemetry, scenario, out, options, progress=wanted(args.quiet))
    elapsed = time.perf_counter() - start
    print(
        f"video      {out}: {frames} frames {options.width}x{options.height} at {options.fps:g} "
        f"fps, camera {options.camera}, rendered in {elapsed:.1f} s "
        f"({frames / elapsed:.0f} frames/s, MUJOCO_GL={gl.configure()})"
    )
    return 0


def viewer_executable() -> str | None:
    """Path of the ``rerun`` viewer (from rerun-sdk; also looked for next to Python)."""
    here = str(Path(sys.executable).parent)
    return shutil.which("rerun", path=os.pathsep.join([here, os.environ.get("PATH", "")]))


def _has_display() -> bool:
    if sys.platform != "linux":
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _recording_path(run_dir: Path) -> tuple[Path, str]:
    """The recording to open, and ``" (written from telemetry.npz)"`` if written now."""
    if run_dir.suffix == ".rrd":
        return run_dir, ""
    telemetry, scenario = load_run(run_dir)  # refuses an incomplete or damaged folder
    path = run_dir / RECORDING_NAME
    if path.is_file():
        return path, ""
    from quadsim.sinks.recording import write_recording

    tmp = run_dir / "run.partial.rrd"  # renamed when whole
    try:
        write_recording(telemetry, scenario, tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path, " (written from telemetry.npz)"


def _cmd_view(args: argparse.Namespace) -> int:
    if args.screenshot is not None:
        from quadsim.sinks.outputs import check_target

        check_target(args.screenshot, source="--screenshot")
    path, written = _recording_path(args.run_dir)
    viewer = viewer_executable()
    if written and (args.screenshot is not None or (viewer is not None and _has_display())):
        print(f"recording  {path}{written}")  # the not-opened advice below names it once
    if args.screenshot is not None:
        if viewer is None:
            raise ConfigError("the rerun viewer is not installed (pip install 'rerun-sdk==0.41.*')")
        problem = vulkan_problem()
        if problem is not None:
            raise ConfigError(
                f"--screenshot needs a Vulkan driver for the headless rerun viewer: {problem}. "
                f"Install the Debian packages {' '.join(VULKAN_PACKAGES)} (Mesa's lavapipe, "
                f"CPU only), or open {path} in a viewer on a machine with a display",
                source="command line",
            )
        screenshot(path, args.screenshot, at=args.at, viewer=viewer)
        print(f"screenshot {args.screenshot}")
        return 0
    if viewer is not None and _has_display():
        subprocess.Popen([viewer, str(path)], start_new_session=True)
        print(f"opened     {path} in the rerun viewer ({viewer})")
        return 0
    why = "no rerun viewer is installed" if viewer is None else "there is no display here"
    print(
        f"recording  {path}{written}\n"
        f"Not opened: {why}. On a machine with a display and rerun-sdk 0.41 "
        f"(pip install 'rerun-sdk==0.41.*'), run:\n"
        f"  rerun {path}\n"
        f"or serve it to a browser from here:\n"
        f"  rerun --serve-web {path}"
    )
    return 0


VULKAN_PACKAGES = ("mesa-vulkan-drivers", "libvulkan1")
"""Debian packages of a CPU-only Vulkan driver (lavapipe) and the Vulkan loader."""

_ICD_DIRS = ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")


def vulkan_problem() -> str | None:
    """Why no Vulkan driver can be found here, or None when a loader and a driver are.

    The loader is ``libvulkan.so.1``; drivers are the ICD manifests named by
    ``VK_DRIVER_FILES`` / ``VK_ICD_FILENAMES``, else those in the standard folders.
    """
    if sys.platform != "linux":
        return None
    try:
        ctypes.CDLL("libvulkan.so.1")
    except OSError:
        return "the Vulkan loader libvulkan.so.1 is not installed"
    named = os.environ.get("VK_DRIVER_FILES") or os.environ.get("VK_ICD_FILENAMES")
    if named:
        files = [Path(f) for f in named.split(os.pathsep) if f]
    else:
        data_dirs = os.environ.get("XDG_DATA_DIRS", "").split(os.pathsep)
        folders = [*_ICD_DIRS, *(f"{d}/vulkan/icd.d" for d in data_dirs if d)]
        files = [f for folder in folders for f in sorted(Path(folder).glob("*.json"))]
    if not any(f.is_file() for f in files):
        return "no Vulkan driver (ICD manifest) is installed"
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def screenshot(
    recording: Path, png: Path, *, at: float | None = None, viewer: str | None = None
) -> None:
    """Save a PNG of ``recording`` opened in its default layout by a headless rerun viewer.

    Uses rerun's experimental ``ViewerClient`` (0.41). The headless viewer needs a Vulkan
    adapter; on CPU-only Debian that is Mesa's lavapipe (package ``mesa-vulkan-drivers``).
    ``at``: simulated time of the time cursor, s (default: the end of the recording).
    """
    from rerun.experimental import ViewerClient

    try:
        client = ViewerClient.spawn(
            headless=True,
            port=_free_port(),
            hide_welcome_screen=True,
            executable_path=viewer or viewer_executable(),
        )
    except (ConnectionError, OSError) as exc:
        raise QuadsimError(
            f"the headless rerun viewer did not start ({type(exc).__name__}: {exc}); it needs "
            f"a working Vulkan driver, e.g. the Debian packages {' '.join(VULKAN_PACKAGES)}"
        ) from None
    try:
        client.open(str(Path(recording).resolve()))
        time.sleep(_LOAD_WAIT)
        if at is not None:
            client.set_time("sim_time", duration=at, play_state="paused")
        else:
            client.set_time("sim_time", play_state="following")
        time.sleep(_SETTLE_WAIT)
        client.save_screenshot(str(Path(png).resolve()))
    finally:
        client.quit()
