"""Sizes checked before any work; a folder is what it says; messages name the file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from cli_checks import assert_user_error, run_cli

SPEC_A = "name: a\nbase: hover\noverrides: [duration=0.05]\ncontrollers: [ladrc]\nseeds: [0]\n"
SPEC_B = "name: b\nbase: hover\noverrides: [duration=0.05]\ncontrollers: [pid]\nseeds: [0]\n"


def _axis(key: str, n: int) -> str:
    return f"  - {{key: {key}, values: {list(range(n))}}}\n"


@pytest.mark.parametrize(
    ("body", "count"),
    [
        ("grid:\n" + _axis("duration", 1000) + _axis("vehicle.mass", 1000)
         + _axis("deck.roll_deg", 1000), "1,000,000,000"),
        (f"seeds: {list(range(400))}\ngrid:\n" + _axis("duration", 300), "120,000"),
        ("controllers: [ladrc, pid, rbf-adrc]\nsamples: {count: 50000, parameters: "
         "[{type: uniform, key: vehicle.mass, low: 1, high: 2}]}\n", "150,000"),
        ("grid:\n" + "".join(_axis(f"wind.k{i}", 10) for i in range(6)), "1,000,000"),
    ],
    ids=["three 1000-value axes", "seeds x grid", "controllers x samples", "six small axes"],
)  # fmt: skip
def test_a_spec_over_the_size_limit_is_refused_with_its_count(
    tmp_path: Path, capsys, monkeypatch, body: str, count: str
) -> None:
    def never(*args, **kwargs):
        raise AssertionError("cases were made although the spec is too large")

    monkeypatch.setattr("quadsim.analysis.sweep.expand_cases", never)
    spec = tmp_path / "big.yaml"
    spec.write_text("name: big\nbase: hover\n" + body)
    code, err = run_cli(["sweep", str(spec), "--out", str(tmp_path / "o"), "--quiet"], capsys)
    assert_user_error(code, err, str(spec), count, "100,000")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("samples", ["{count: 5}", "{count: 1}", "{count: 9, parameters: []}"])
def test_samples_without_parameters_are_refused(tmp_path: Path, capsys, samples: str) -> None:
    spec = tmp_path / "s.yaml"
    spec.write_text(f"name: s\nbase: hover\nsamples: {samples}\n")
    code, err = run_cli(["sweep", str(spec), "--out", str(tmp_path / "o"), "--quiet"], capsys)
    assert_user_error(code, err, "samples.parameters")


@pytest.fixture(scope="module")
def sweep_a(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from quadsim.cli.main import main

    root = tmp_path_factory.mktemp("sweep_a")
    (root / "a.yaml").write_text(SPEC_A)
    assert main(["sweep", str(root / "a.yaml"), "--out", str(root / "out"), "--quiet"]) == 0
    return root / "out"


def test_a_sweep_of_another_spec_into_a_sweep_folder_is_refused(
    sweep_a: Path, tmp_path: Path, capsys
) -> None:
    out = tmp_path / "out"
    shutil.copytree(sweep_a, out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    spec_b = tmp_path / "b.yaml"
    spec_b.write_text(SPEC_B)
    # another name; the same name with other content; a merge of B into A's folder
    spec_a2 = tmp_path / "a2.yaml"
    spec_a2.write_text(SPEC_A.replace("seeds: [0]", "seeds: [0, 1]"))
    for argv in (
        ["sweep", str(spec_b), "--out", str(out)],
        ["sweep", str(spec_a2), "--out", str(out)],
        ["sweep", str(spec_b), "--out", str(out), "--merge", str(sweep_a)],
    ):
        code, err = run_cli([*argv, "--quiet"], capsys)
        assert_user_error(code, err, str(out), "holds the sweep 'a'", "another --out")
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    spec_a = tmp_path / "a.yaml"
    spec_a.write_text("# the same spec, commented\n" + SPEC_A)
    code, err = run_cli(["sweep", str(spec_a), "--out", str(out), "--quiet"], capsys)
    assert code == 0, err  # the same spec resumes


def test_a_sweep_into_a_run_folder_or_foreign_folder_is_refused(
    pristine_run: Path, tmp_path: Path, capsys
) -> None:
    spec = tmp_path / "a.yaml"
    spec.write_text(SPEC_A)
    run = tmp_path / "run"
    shutil.copytree(pristine_run, run)
    code, err = run_cli(["sweep", str(spec), "--out", str(run), "--quiet"], capsys)
    assert_user_error(code, err, str(run), "is a run folder")
    assert not (run / "cases.jsonl").exists()
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("mine")
    code, err = run_cli(["sweep", str(spec), "--out", str(foreign), "--quiet"], capsys)
    assert_user_error(code, err, str(foreign), "holds no sweep")
    code, err = run_cli(
        ["scenario", "hover", "--quiet", "--out", str(sweep_a_dir(tmp_path))], capsys
    )
    assert_user_error(code, err, "holds no quadsim run")


def sweep_a_dir(tmp_path: Path) -> Path:
    """A folder holding a sweep's files (a run into it is refused)."""
    out = tmp_path / "sweepish"
    out.mkdir(exist_ok=True)
    (out / "cases.jsonl").write_text("")
    (out / "sweep.json").write_text(json.dumps({"sweep": "a", "spec_sha256": "0"}))
    return out


OWN = ["telemetry.npz", "run.json", "complete.json", "metrics.json", ".lock", "run.rrd"]


@pytest.mark.parametrize("name", OWN)
def test_export_over_a_run_folders_own_file_is_refused(
    pristine_run: Path, tmp_path: Path, capsys, name: str
) -> None:
    run = tmp_path / "run"
    shutil.copytree(pristine_run, run)
    (run / "run.rrd").write_bytes(b"rec")
    before = (run / name).read_bytes() if (run / name).exists() else None
    for fmt in ("csv", "mat"):
        code, err = run_cli(["export", str(run), "--format", fmt, "--out", str(run / name)], capsys)
        assert_user_error(code, err, str(run / name), "destroy the run")
    assert ((run / name).read_bytes() if (run / name).exists() else None) == before
    other = tmp_path / "other"
    shutil.copytree(pristine_run, other)  # another run folder's files are as safe
    code, err = run_cli(["export", str(run), "--out", str(other / name)], capsys)
    assert_user_error(code, err, str(other / name))


@pytest.mark.parametrize(
    ("command", "out", "fragment"),
    [
        ("render", "{run}/telemetry.npz", "destroy the run"),
        ("render", "{run}/run.json", "destroy the run"),
        ("render", "{run}/notes.npz", "not .npz"),
        ("render", "{run}", "is a folder"),
        ("render", "{tmp}/missing/v.mp4", "does not exist"),
        ("render", "/dev/null", "device or special file"),
        ("view", "{tmp}/missing/s.png", "does not exist"),
        ("view", "{tmp}", "is a folder"),
        ("view", "{run}/run.json", "destroy the run"),
    ],
)
def test_render_into_a_place_that_cannot_take_it_is_one_paragraph(
    pristine_run: Path, tmp_path: Path, capsys, command: str, out: str, fragment: str
) -> None:
    target = out.format(run=pristine_run, tmp=tmp_path)
    option = ["--out", target, "--overwrite"] if command == "render" else ["--screenshot", target]
    code, err = run_cli([command, str(pristine_run), *option], capsys)
    assert_user_error(code, err, target, fragment)


@pytest.mark.parametrize(
    ("out", "fragment"),
    [
        ("/proc/quadsim.csv", None),  # not writable, even as root
        ("{tmp}/missing/t.csv", "does not exist"),
        ("{tmp}/file.txt/t.csv", "is a file, not a folder"),
        ("{tmp}", "is a folder"),
        ("/dev/full", "device or special file"),
        ("{tmp}/t.mat", None),  # fine: the control case
    ],
)
@pytest.mark.parametrize("fmt", ["csv", "mat", "parquet"])
def test_export_to_a_place_that_cannot_take_it_is_one_paragraph(
    pristine_run: Path, tmp_path: Path, capsys, out: str, fragment: str | None, fmt: str
) -> None:
    (tmp_path / "file.txt").write_text("x")
    target = out.format(tmp=tmp_path)
    code, err = run_cli(["export", str(pristine_run), "--format", fmt, "--out", target], capsys)
    if target.endswith("t.mat"):
        assert code == 0, err
        return
    text = assert_user_error(code, err, target)
    if fragment:
        assert fragment in text
    assert "Reader needs" not in text and "Traceback" not in text


@pytest.mark.parametrize(
    "argv", [["--fps", "1e9"], ["--speed", "1e-9"], ["--fps", "1e6", "--speed", "0.01"]]
)
def test_a_video_of_too_many_frames_is_refused_before_rendering(
    pristine_run: Path, tmp_path: Path, capsys, monkeypatch, argv: list[str]
) -> None:
    def never(*args, **kwargs):
        raise AssertionError("rendered although the video is too long")

    monkeypatch.setattr("quadsim.sinks.video.render_video", never)
    monkeypatch.setattr("quadsim.sinks.gl.configure", lambda **kwargs: "egl")
    code, err = run_cli(
        ["render", str(pristine_run), "--out", str(tmp_path / "v.mp4"), *argv], capsys
    )
    assert_user_error(code, err, "frames", "1,000,000")
