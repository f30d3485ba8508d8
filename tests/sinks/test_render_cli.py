"""``quadsim render``: names its output after the camera and never replaces a file unasked."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from quadsim.cli.main import main
from quadsim.cli.sinks import CAMERA_HELP, CAMERAS
from quadsim.sinks import video

SMALL = ["--width", "160", "--height", "120", "--fps", "10", "--quiet", "--no-shadows"]


def test_cli_cameras_are_the_renderer_cameras() -> None:
    assert CAMERAS == video.CAMERAS
    assert set(CAMERA_HELP) == set(CAMERAS)
    assert video.VideoOptions().camera == "track"


def test_render_names_the_video_after_its_camera_and_refuses_to_overwrite(
    run_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["render", str(run_dir), *SMALL]) == 0
    first = run_dir / "video_track.mp4"
    assert first.is_file()
    assert main(["render", str(run_dir), "--camera", "deck", *SMALL]) == 0
    assert (run_dir / "video_deck.mp4").is_file()
    before = first.read_bytes()
    capsys.readouterr()
    assert main(["render", str(run_dir), "--speed", "2", *SMALL]) == 2
    err = " ".join(capsys.readouterr().err.split())  # one paragraph, wrapped at 100 columns
    assert "video_track.mp4 exists" in err and "--overwrite" in err
    assert first.read_bytes() == before
    assert main(["render", str(run_dir), "--speed", "2", "--overwrite", *SMALL]) == 0
    assert first.read_bytes() != before
    assert not list(run_dir.glob("video.mp4"))


def test_render_still_at_a_time(run_dir: Path) -> None:
    assert main(["render", str(run_dir), "--still", "0.2", *SMALL]) == 0
    still = run_dir / "still_track_0.2s.png"
    assert Image.open(still).size == (160, 120)
    assert main(["render", str(run_dir), "--still", "0.2", *SMALL]) == 2
