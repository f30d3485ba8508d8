"""Every file a user receives is written under a temporary name and renamed when whole: an
interrupted or failing export, still or video leaves nothing under the final name, and an
overwritten run folder holds only the new run."""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from cli_checks import ROOT, _default_signals, assert_user_error, run_cli, wait_for

from quadsim.sinks import run_folder

HERE = Path(__file__).resolve().parent
FORMATS = ("csv", "mat", "parquet")


def _copy(run: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(run, out)
    return out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("fmt", "signum"),
    [("csv", signal.SIGTERM), ("mat", signal.SIGINT), ("parquet", signal.SIGHUP)],
)
def test_a_signal_during_export_leaves_no_file(
    pristine_run: Path, tmp_path: Path, fmt: str, signum: int
) -> None:
    run, flag, target = _copy(pristine_run, tmp_path), tmp_path / "paused", tmp_path / f"t.{fmt}"
    proc = subprocess.Popen(
        [sys.executable, str(HERE / "pause_at.py"), "export", str(flag), "export", str(run),
         "--format", fmt, "--out", str(target)],
        cwd=tmp_path, preexec_fn=_default_signals, env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    wait_for(lambda: flag.exists() or proc.poll() is not None, 120)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paused", "run"]


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("errnum", [errno.ENOSPC, errno.EIO, errno.EDQUOT])
def test_an_export_that_fails_midway_leaves_no_file(
    pristine_run: Path, tmp_path: Path, capsys, monkeypatch, fmt: str, errnum: int
) -> None:
    def full(telemetry, fh, run):
        fh.write(b"x" * 1000)
        raise OSError(errnum, os.strerror(errnum))

    monkeypatch.setattr(f"quadsim.sinks.export._write_{fmt}", full)
    target = tmp_path / f"t.{fmt}"
    code, err = run_cli(
        ["export", str(pristine_run), "--format", fmt, "--out", str(target)], capsys
    )
    assert_user_error(code, err, str(target), os.strerror(errnum))
    assert list(tmp_path.iterdir()) == []


def test_an_export_replaces_an_older_file_only_when_whole(
    pristine_run: Path, tmp_path: Path, capsys, monkeypatch
) -> None:
    target = tmp_path / "t.csv"
    target.write_text("older\n")

    def broken(telemetry, fh, run):
        fh.write(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr("quadsim.sinks.export._write_csv", broken)
    code, _ = run_cli(["export", str(pristine_run), "--out", str(target)], capsys)
    assert code == 130 and target.read_text() == "older\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]
    monkeypatch.undo()
    assert run_cli(["export", str(pristine_run), "--out", str(target)], capsys)[0] == 0
    assert target.read_text().startswith("time,")


def test_a_still_that_fails_leaves_no_file(
    pristine_run: Path, tmp_path: Path, capsys, monkeypatch
) -> None:
    from PIL import Image

    def broken(self, fh, *args, **kwargs):
        fh.write(b"\x89PNG half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Image.Image, "save", broken)
    target = tmp_path / "s.png"
    code, err = run_cli(
        ["render", str(pristine_run), "--still", "0.01", "--out", str(target)], capsys
    )
    assert_user_error(code, err, str(target), "No space left on device")
    assert list(tmp_path.iterdir()) == []


OLDER = [
    "video_track.mp4", "video_deck.mp4", "still_track_0.5s.png", "still_side_1.25s.png",
    "telemetry.csv", "telemetry.parquet", "run.rrd", "plots.partial", "video_free.partial.mp4",
    "telemetry.npz.partial",
]  # fmt: skip
"""What an older run may leave beside its own telemetry: videos, stills, exports, a
recording, the temporary names of an interrupted one."""


def test_overwrite_leaves_only_the_new_run(pristine_run: Path, tmp_path: Path, capsys) -> None:
    out = _copy(pristine_run, tmp_path)
    for name in OLDER:
        (out / name).write_bytes(b"older run")
    code, err = run_cli(
        ["scenario", "hover", "--duration", "0.05", "--quiet", "--no-plots", "--seed", "2",
         "--out", str(out), "--overwrite"], capsys,
    )  # fmt: skip
    assert code == 0, err
    names = sorted(p.name for p in out.iterdir())
    assert names == ["complete.json", "metrics.json", "run.json", "telemetry.npz"]
    run_folder.read_run(out)


def test_overwrite_keeps_what_quadsim_did_not_write(
    pristine_run: Path, tmp_path: Path, capsys
) -> None:
    out = _copy(pristine_run, tmp_path)
    (out / "notes.txt").write_text("mine")
    code, _ = run_cli(
        ["scenario", "hover", "--duration", "0.05", "--quiet", "--out", str(out), "--overwrite"],
        capsys,
    )
    assert code == 0 and (out / "notes.txt").read_text() == "mine"


def _gl_or_skip() -> None:
    from quadsim.sinks import gl

    try:
        gl.configure(quiet=True)
    except gl.GLUnavailableError as exc:
        pytest.skip(f"no OpenGL backend here: {exc}")


@pytest.mark.parametrize("error", [KeyboardInterrupt, BrokenPipeError])
def test_a_render_that_stops_leaves_no_video(
    pristine_run: Path, tmp_path: Path, capsys, monkeypatch, error: type[BaseException]
) -> None:
    _gl_or_skip()
    from quadsim.sinks import video

    original = video.render_frames

    def frames(*args, **kwargs):
        for i, frame in enumerate(original(*args, **kwargs)):
            if i == 1:  # the run has two frames
                raise error(32, "Broken pipe") if error is BrokenPipeError else error()
            yield frame

    monkeypatch.setattr(video, "render_frames", frames)
    target = tmp_path / "v.mp4"
    code, err = run_cli(
        [
            "render",
            str(pristine_run),
            "--out",
            str(target),
            "--width",
            "64",
            "--height",
            "48",
            "--quiet",
        ],
        capsys,
    )
    if error is KeyboardInterrupt:
        assert code == 130 and "Traceback" not in err
    else:
        assert_user_error(code, err, str(target), "Broken pipe")
    assert list(tmp_path.iterdir()) == []


def test_view_writes_the_recording_whole_or_not_at_all(
    pristine_run: Path, tmp_path: Path, capsys, monkeypatch
) -> None:
    run = _copy(pristine_run, tmp_path)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("quadsim.sinks.recording._log_run", interrupted)
    code, _ = run_cli(["view", str(run)], capsys)
    assert code == 130
    assert not (run / "run.rrd").exists() and not list(run.glob("*.partial*"))
