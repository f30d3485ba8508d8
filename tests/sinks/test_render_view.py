"""``quadsim render --azimuth --elevation --distance``: the view the still is taken from."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from quadsim.cli.main import main
from quadsim.cli.sinks import VIEW_DEFAULTS, load_run
from quadsim.errors import ConfigError
from quadsim.sinks import video

SMALL = ["--width", "160", "--height", "120", "--quiet", "--no-shadows"]
VIEW = {"azimuth": 90.0, "elevation": -20.0, "distance": 2.0}


def test_cli_view_defaults_are_the_renderer_defaults() -> None:
    defaults = video.VideoOptions()
    assert {k: getattr(defaults, k) for k in VIEW_DEFAULTS} == VIEW_DEFAULTS


def test_the_free_camera_looks_along_azimuth_and_elevation_from_its_distance(
    run_dir: Path,
) -> None:
    telemetry, scenario = load_run(run_dir)
    options = video.VideoOptions(camera="free", width=160, height=120, t_start=0.2, **VIEW)
    seen = []
    for _ in video.render_frames(
        telemetry,
        scenario,
        dataclasses.replace(options, t_end=0.2),
        on_scene=lambda s: seen.append((np.array(s.camera[0].pos), np.array(s.camera[0].forward))),
    ):
        pass
    (pos, forward), = seen  # fmt: skip
    az, el = math.radians(VIEW["azimuth"]), math.radians(VIEW["elevation"])
    expected = [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)]
    np.testing.assert_allclose(forward, expected, atol=1e-6)
    vehicle = telemetry["position"][int(np.searchsorted(telemetry["time"], 0.2))]
    # it looks at the vehicle body (centre of its subtree, within its airframe) from 2 m
    assert np.linalg.norm(pos + VIEW["distance"] * forward - vehicle) < 0.1


def test_render_still_takes_the_view_options(run_dir: Path) -> None:
    args = [f"--{k}={v:g}" for k, v in VIEW.items()]
    out = run_dir / "side.png"
    assert main(["render", str(run_dir), "--camera", "free", "--still", "0.2", *args, *SMALL,
                 "--out", str(out)]) == 0  # fmt: skip
    telemetry, scenario = load_run(run_dir)
    same = video.VideoOptions(camera="free", width=160, height=120, t_start=0.2, shadows=False,
                              **VIEW)  # fmt: skip
    video.render_still(telemetry, scenario, run_dir / "api.png", same)
    default_view = dataclasses.replace(same, **VIEW_DEFAULTS)
    video.render_still(telemetry, scenario, run_dir / "default.png", default_view)
    pixels = [np.asarray(Image.open(run_dir / n)) for n in ("side.png", "api.png", "default.png")]
    np.testing.assert_array_equal(pixels[0], pixels[1])
    assert not np.array_equal(pixels[0], pixels[2])


def test_a_view_from_straight_above_or_below_is_refused() -> None:
    with pytest.raises(ConfigError, match="elevation"):
        video.VideoOptions(elevation=-90.0)
