"""A run folder's life: claimed before a run, sealed after its last output, read back.

:func:`claim` checks the output folder *before* anything is simulated (a file in the way,
a folder that cannot be created or written, a name too long, too little free space, an
earlier run already there) and holds an exclusive lock on it (``fcntl.flock`` on
``.lock``) until the run's outputs are written, so two runs cannot clobber one another.
:func:`seal` writes the completeness marker ``complete.json`` truly last, after the
telemetry, ``run.json``, metrics, plots, recording and video: a folder without it was
interrupted while its outputs were written (or is still being written). :func:`read_run`
is the one reader every command uses (``export``, ``render``, ``view``): it refuses, with
one paragraph and exit status 2, a folder that is incomplete or damaged (unreadable
``run.json``, a telemetry file that is truncated, random bytes, object arrays, missing or
ragged columns).
"""

from __future__ import annotations

import datetime as _dt
import errno
import fcntl
import json
import os
import shutil
from collections.abc import Iterator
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
    "video.mp4",
    MARKER_NAME,
)
"""Everything ``quadsim scenario`` writes into a run folder (``--overwrite`` removes these),
besides the videos (:func:`is_output`)."""


def is_output(name: str) -> bool:
    """Whether ``name`` is a run output: one of :data:`OUTPUT_NAMES` or a
    ``video_<camera>.mp4``."""
    return name in OUTPUT_NAMES or (name.startswith("video_") and name.endswith(".mp4"))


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
    return ConfigError(
        f"cannot write the run's outputs ({what}); the folder is left without "
        f"{MARKER_NAME}, so every command refuses it; free space or choose another --out",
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
    outputs = [n for n in entries if is_output(n) or n.endswith(".partial")]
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


def seal(path: Path, status: str) -> None:
    """Write the completeness marker, after every other output of the run; it lists the
    outputs present (every reader checks they still are)."""
    from quadsim.sinks.outputs import write_json

    path = Path(path)
    present = sorted(p.name for p in path.iterdir() if is_output(p.name))
    files = [n for n in OUTPUT_NAMES if n != MARKER_NAME and n in present]
    files += [n for n in present if n not in OUTPUT_NAMES]  # the videos
    write_json(
        path / MARKER_NAME,
        {
            "complete": True,
            "status": status,
            "files": files,
            "sealed_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        },
    )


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
    missing = [n for n in listed if not (run_dir / n).exists()]
    if missing:
        raise damaged(run_dir, f"{', '.join(missing)} listed in {MARKER_NAME} are missing")
    info = _json_object(run_dir, "run.json")
    rows = _check_info(run_dir, info)
    tel = _load_telemetry(run_dir)
    _check_columns(run_dir, tel, rows)
    return RunFolder(path=run_dir, info=info, telemetry=tel)
