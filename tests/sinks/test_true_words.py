"""What the commands say and leave behind is true: no stale lock, every output listed,
impossible times refused, each line once."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from quadsim.cli import main as cli
from quadsim.cli import sinks
from quadsim.sinks import run_folder


def test_a_finished_run_folder_keeps_no_lock(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run"
    argv = ["scenario", "hover", "--duration", "0.2", "--no-plots", "--out", str(out)]
    assert cli.main(argv) == 0
    assert cli.main([*argv, "--overwrite"]) == 0
    assert run_folder.LOCK_NAME not in [p.name for p in out.iterdir()]
    run_folder.read_run(out)
    capsys.readouterr()


def test_complete_json_lists_the_videos(run_dir: Path) -> None:
    (run_dir / "video_track.mp4").write_bytes(b"\0")
    run_folder.seal(run_dir, "ok")
    files = json.loads((run_dir / run_folder.MARKER_NAME).read_text())["files"]
    assert files == ["telemetry.npz", "run.json", "video_track.mp4"]
    with run_folder.claim(run_dir, overwrite=True):  # --overwrite removes the video too
        assert not (run_dir / "video_track.mp4").exists()


def test_a_still_after_the_end_of_the_run_is_refused(run_dir: Path, capsys) -> None:
    assert cli.main(["render", str(run_dir), "--still", "99"]) == 2
    err = capsys.readouterr().err
    assert "--still" in err and "0 to 0.299 s" in err and "99" in err
    assert not list(run_dir.glob("still_*"))


def test_view_names_the_recording_once(
    run_dir: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setattr(sinks, "viewer_executable", lambda: None)
    assert cli.main(["view", str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert out.count("recording  ") == 1
    assert "(written from telemetry.npz)" in out
