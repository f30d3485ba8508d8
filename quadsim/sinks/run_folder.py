"""A run folder's life: claimed before a run, sealed as its outputs are written, read back.

:func:`claim` checks the output folder *before* anything is simulated (a file in the way,
a folder that cannot be created or written, a name too long, too little free space, an
earlier run already there) and holds an exclusive lock on it (``fcntl.flock`` on
``.lock``) until the run's outputs are written, so two runs cannot clobber one another.

The marker ``complete.json`` says what the folder holds: :func:`seal` writes it once the
telemetry and ``run.json`` are written whole, and :class:`Stages` rewrites it (atomically)
as each later stage (metrics, figures, recording, video) starts, completes, fails or is
interrupted, listing the files present and each stage's state. A folder without it holds
no usable telemetry (interrupted, or the disk filled, before that was written).
:func:`read_run` is the one reader every command uses (``export``, ``render``, ``view``):
it refuses, with one paragraph and exit status 2, a folder that is incomplete or damaged
(no marker, unreadable ``run.json``, a telemetry file that is truncated, random bytes,
object arrays, missing or ragged columns).
"""

from __future__ import annotations

import datetime as _dt
import errno
import fcntl
import json
import os
import re
import shutil
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadsim.config.schema import check_path_text
from quadsim.errors import ConfigError, damaged_folder
from quadsim.sim.telemetry import COLUMNS, Telemetry

__all__ = [
    "LOCK_NAME",
    "MARKER_NAME",
    "OUTPUT_NAMES",
    "RunFolder",
    "Stages",
    "claim",
    "folder_lock",
    "is_output",
    "read_run",
    "seal",
    "telemetry_bytes",
    "write_error",
]

MARKER_NAME = "complete.json"
"""Written last into a run folder; a folder without it is incomplete."""
LOCK_NAME = ".lock"
"""Lock file of a folder being written (it holds the writer's pid; removed when done)."""
OUTPUT_NAMES = (
    "telemetry.npz",
    "run.json",
    "metrics.json",
    "plots",
    "run.rrd",
    MARKER_NAME,
)
"""The fixed names of what ``quadsim scenario`` writes into a run folder."""
OUTPUT_PATTERN = re.compile(r"(video_\w+\.mp4|still_\w+_[^/]*s\.png|telemetry\.(csv|mat|parquet))")
"""The other outputs a run folder holds: videos, stills (``quadsim render``) and exports."""
PARTIAL_PATTERN = re.compile(r".*\.partial(\.\w+)?")
"""Temporary names outputs are written under before the rename (``*.partial``,
``video_track.partial.mp4``)."""


def is_output(name: str) -> bool:
    """Whether ``name`` is something quadsim writes into a run folder (``--overwrite``
    removes exactly these)."""
    return (
        name in OUTPUT_NAMES
        or OUTPUT_PATTERN.fullmatch(name) is not None
        or PARTIAL_PATTERN.fullmatch(name) is not None
    )


def outputs_present(path: Path) -> list[str]:
    """The finished outputs in run folder ``path`` (no temporary names, no marker)."""
    names = sorted(p.name for p in Path(path).iterdir())
    fixed = [n for n in OUTPUT_NAMES if n != MARKER_NAME and n in names]
    return fixed + [n for n in names if OUTPUT_PATTERN.fullmatch(n)]


SPARE_BYTES = 20_000_000
"""Free space wanted beyond the telemetry (plots, metrics, a recording), bytes."""


def damaged(run_dir: Path | str, why: str) -> ConfigError:
    """The error of a run folder a command cannot use."""
    return damaged_folder(
        "run", run_dir, why, "run the scenario again to write a new one (its files are kept)"
    )


def write_error(run_dir: Path | str, exc: OSError) -> ConfigError:
    """The error of an output that could not be written (disk full, read-only, ...)."""
    what = exc.strerror or str(exc)
    where = f" to {exc.filename}" if exc.filename else ""
    return ConfigError(
        f"cannot write the run's outputs{where} ({what}); {MARKER_NAME} lists only what was "
        f"written whole (without it, nothing was: every command refuses the folder); free "
        "space or choose another --out",
        source=str(run_dir),
    )


# ------------------------------------------------------------------------------ claiming
def telemetry_bytes(rows: int, internals: int) -> int:
    """Bytes ``telemetry.npz`` takes for ``rows`` rows with ``internals`` internal columns."""
    per_row = sum(int(np.prod(c.shape, dtype=int)) for c in COLUMNS.values()) + internals
    return rows * per_row * 8


def _refuse(path: Path, why: str, remedy: str = "choose another --out") -> ConfigError:
    return ConfigError(f"{why}; {remedy}", source=f"--out {path}")


def _check_place(path: Path) -> None:
    """Refuse a path that cannot become a folder: too long, a file, or under a file."""
    check_path_text(str(path), source="--out")
    if path.exists() and not path.is_dir():
        raise _refuse(path, "is a file (or device), not a folder")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise _refuse(path, f"is under {parent}, which is a file, not a folder")
            break


@contextmanager
def folder_lock(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on folder ``path`` (made if missing) while the block runs.

    ConfigError if ``path`` is too long, a file or under one, cannot be made or written, or
    another quadsim process holds the lock now. The lock file goes when the block ends
    (removed while still held); a folder made here that is then empty (it failed before
    writing anything) goes too.
    """
    _check_place(path)
    created = not path.exists()
    locked = False
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd = os.open(path / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise _refuse(path, f"cannot be created or written ({exc.strerror or exc})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise _refuse(
                path, f"is being written by another quadsim process now (pid {holder})"
            ) from None
        if not _same_file(fd, path / LOCK_NAME):  # its holder removed it after we opened it
            raise _refuse(path, "is being written by another quadsim process now")
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as exc:
            raise _refuse(path, f"cannot be written ({exc.strerror or exc})") from None
        locked = True
        yield
    finally:
        if locked and _same_file(fd, path / LOCK_NAME):
            (path / LOCK_NAME).unlink()  # while still held: no one locks a removed file
        os.close(fd)  # also releases the lock
        if created and path.is_dir() and not any(path.iterdir()):
            path.rmdir()


def _same_file(fd: int, path: Path) -> bool:
    """Whether ``path`` is still the file open as ``fd``."""
    try:
        here, there = os.fstat(fd), os.stat(path)
    except OSError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def _clear(path: Path, overwrite: bool) -> None:
    """Make the claimed folder empty of run outputs (refuse one in use unless ``overwrite``)."""
    entries = sorted(p.name for p in path.iterdir() if p.name != LOCK_NAME)
    outputs = [n for n in entries if is_output(n)]
    if entries and not outputs:
        raise _refuse(path, "is a folder that is not empty and holds no quadsim run")
    if outputs and not overwrite:
        raise _refuse(
            path,
            f"already holds a run ({', '.join(outputs)})",
            "choose another --out, or pass --overwrite to replace it",
        )
    for name in sorted(outputs, key=lambda n: n != MARKER_NAME):  # the marker goes first
        target = path / name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        else:
            target.unlink()


@contextmanager
def claim(path: Path, *, overwrite: bool = False, needed_bytes: int = 0) -> Iterator[Path]:
    """Check and lock the run folder ``path`` for writing a run; yields it.

    Refuses (ConfigError, exit status 2, before anything is simulated) a path that is a
    file or under one, too long, not creatable or not writable, locked by another run, a
    non-empty folder that is not a run folder, an existing run (unless ``overwrite``, which
    removes its outputs, the marker first), or with less free space than ``needed_bytes``
    plus :data:`SPARE_BYTES`. Write errors inside the block (``OSError``) become the
    ConfigError of :func:`write_error`.
    """
    path = Path(path)
    with folder_lock(path):
        _clear(path, overwrite)
        free = shutil.disk_usage(path).free
        if free < needed_bytes + SPARE_BYTES:
            raise _refuse(
                path,
                f"has {free / 1e6:.0f} MB free, the run needs about "
                f"{(needed_bytes + SPARE_BYTES) / 1e6:.0f} MB",
            )
        try:
            yield path
        except OSError as exc:
            if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EIO):
                raise write_error(path, exc) from None
            raise


def seal(
    path: Path,
    status: str,
    *,
    stages: dict[str, str] | None = None,
    interrupted: dict[str, str] | None = None,
) -> None:
    """Write the marker: the run's ``status``, the outputs present (every reader checks
    they still are), each stage's state (``done``, ``running``, ``pending``, ``skipped:
    why``, ``failed: why``, ``interrupted by SIGTERM``) and ``complete``: every stage done
    or skipped. Written atomically (a temporary name, then the rename)."""
    from quadsim.sinks.outputs import write_json

    path = Path(path)
    stages = dict(stages or {})
    settled = all(v == "done" or v.startswith("skipped") for v in stages.values())
    write_json(
        path / MARKER_NAME,
        {
            "complete": settled and interrupted is None,
            "status": status,
            "files": outputs_present(path),
            "stages": stages,
            "interrupted": interrupted,
            "sealed_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        },
    )


class Stages:
    """The stages of a run folder's outputs after the loop, each recorded in the marker as
    it starts and ends (:func:`seal`), so an interrupted, failed or killed stage leaves a
    folder that says what it holds."""

    def __init__(self, path: Path, status: str, planned: Sequence[str]) -> None:
        self.path = Path(path)
        self.status = status
        self.state: dict[str, str] = {name: "pending" for name in planned}
        self.interrupted: dict[str, str] | None = None

    def set(self, name: str, state: str) -> None:
        """Record ``state`` of stage ``name`` and rewrite the marker."""
        self.state[name] = state
        seal(self.path, self.status, stages=self.state, interrupted=self.interrupted)

    def interrupt(self, name: str, signal_name: str) -> None:
        """Stage ``name`` was stopped by ``signal_name``; the stages after it are skipped."""
        self.interrupted = {"stage": name, "signal": signal_name}
        for other, state in self.state.items():
            if state in ("pending", "running") and other != name:
                self.state[other] = f"skipped: {signal_name} came before it"
        self.set(name, f"interrupted by {signal_name}")


# ------------------------------------------------------------------------------- reading
@dataclass(frozen=True)
class RunFolder:
    """A complete, validated run folder.

    Attributes
    ----------
    path:
        The folder.
    info:
        ``run.json`` (scenario, seed, controller, summary, versions, document).
    telemetry:
        ``telemetry.npz``, every column of :data:`quadsim.sim.telemetry.COLUMNS` with the
        same number of rows.
    """

    path: Path
    info: dict[str, Any]
    telemetry: Telemetry


def _json_object(run_dir: Path, name: str) -> dict[str, Any]:
    path = run_dir / name
    if not path.is_file():
        raise damaged(run_dir, f"it has no {name}")
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise damaged(run_dir, f"{name} cannot be read as JSON ({type(exc).__name__})") from None
    if not isinstance(value, dict):
        raise damaged(run_dir, f"{name} holds {type(value).__name__}, not a JSON object")
    return value


def _check_info(run_dir: Path, info: dict[str, Any]) -> int:
    """The rows ``run.json`` records; damaged if its fields are missing or mistyped."""
    summary = info.get("summary")
    rows = summary.get("rows") if isinstance(summary, dict) else None
    if not isinstance(info.get("document"), dict):
        raise damaged(run_dir, "run.json has no scenario 'document' mapping")
    if not isinstance(rows, int) or isinstance(rows, bool) or rows < 0:
        raise damaged(run_dir, "run.json has no 'summary.rows' count")
    return rows


def _load_telemetry(run_dir: Path) -> Telemetry:
    path = run_dir / "telemetry.npz"
    if not path.is_file():
        raise damaged(run_dir, "it has no telemetry.npz")
    try:
        return Telemetry.load(path)
    except Exception as exc:  # any way of failing to parse the file means it is damaged
        raise damaged(
            run_dir, f"telemetry.npz cannot be read ({type(exc).__name__}: {exc})"
        ) from None


def _check_columns(run_dir: Path, tel: Telemetry, rows: int) -> None:
    """Every schema column present, numeric, with ``rows`` rows of its shape."""
    expected = {name: (rows, *col.shape) for name, col in COLUMNS.items()}
    expected["internals"] = (rows, len(tel.internal_names))
    for name, shape in expected.items():
        array = tel.columns.get(name)
        if array is None:
            raise damaged(run_dir, f"telemetry.npz has no '{name}' column")
        if array.dtype.kind not in "biuf":
            raise damaged(run_dir, f"telemetry.npz column '{name}' holds {array.dtype} values")
        if array.shape != shape:
            raise damaged(
                run_dir,
                f"telemetry.npz column '{name}' has shape {array.shape}, expected {shape} "
                f"({rows} rows as run.json records)",
            )


def read_run(run_dir: Path | str) -> RunFolder:
    """The complete run folder ``run_dir``, validated; ConfigError (exit 2) otherwise."""
    run_dir = Path(run_dir)
    check_path_text(str(run_dir), source="command line")
    if not run_dir.is_dir():
        raise ConfigError(
            "no such run folder; give a folder written by 'quadsim scenario NAME'",
            source=str(run_dir),
        )
    if not any((run_dir / n).exists() for n in ("telemetry.npz", "run.json", MARKER_NAME)):
        raise ConfigError(
            "is not a quadsim run folder (no telemetry.npz, run.json or complete.json); give a "
            "folder written by 'quadsim scenario NAME'",
            source=str(run_dir),
        )
    marker = run_dir / MARKER_NAME
    if not marker.is_file():
        raise damaged(
            run_dir,
            f"it has no {MARKER_NAME}, so its run was interrupted while the outputs were "
            "written, or is still being written",
        )
    listed = _json_object(run_dir, MARKER_NAME).get("files")
    if not isinstance(listed, list) or not all(isinstance(n, str) for n in listed):
        raise damaged(run_dir, f"{MARKER_NAME} has no 'files' list")
    unsealed = [n for n in ("telemetry.npz", "run.json") if n not in listed]
    if unsealed:
        raise damaged(run_dir, f"{MARKER_NAME} does not list {', '.join(unsealed)} as written")
    missing = [n for n in listed if not (run_dir / n).exists()]
    if missing:
        raise damaged(run_dir, f"{', '.join(missing)} listed in {MARKER_NAME} are missing")
    info = _json_object(run_dir, "run.json")
    rows = _check_info(run_dir, info)
    tel = _load_telemetry(run_dir)
    _check_columns(run_dir, tel, rows)
    return RunFolder(path=run_dir, info=info, telemetry=tel)
