"""Reading a sweep's ``--out`` folder back: ``cases.jsonl`` for a resume or a merge, the
whole folder for ``quadsim plot-sweep``.

A torn last line of ``cases.jsonl`` (the sweep was killed while appending it) is dropped:
that case simply runs again. Any other line that is not a case row, a ``results.csv``
whose rows do not match its header, or a folder without ``summary.json`` (written last,
the sweep's completeness marker) is refused with one paragraph, exit status 2.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from quadsim.errors import ConfigError, damaged_folder

__all__ = [
    "check_sweep_folder",
    "check_sweep_out",
    "read_rows",
    "record_identity",
    "spec_identity",
]

ROW_FIELDS = {"case_id": str, "index": int, "status": str}
"""Fields every ``cases.jsonl`` row has, with their types."""


def damaged(folder: Path, why: str) -> ConfigError:
    """The error of a sweep folder a command cannot use."""
    return damaged_folder(
        "sweep",
        folder,
        why,
        "run the same 'quadsim sweep' command again to resume it (a damaged cases.jsonl line "
        "must be deleted first), or choose another --out",
    )


def _row_problem(row: Any) -> str | None:
    if not isinstance(row, dict):
        return f"holds {type(row).__name__}, not a JSON object"
    for name, kind in ROW_FIELDS.items():
        value = row.get(name)
        if not isinstance(value, kind) or isinstance(value, bool):
            return f"has no {kind.__name__} '{name}'"
    return None


def read_rows(path: Path) -> dict[str, dict[str, Any]]:
    """Rows of ``cases.jsonl`` by case id ({} if there is no file); a torn last line is
    dropped, any other bad line is a ConfigError naming it."""
    if not path.exists():
        return {}
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise damaged(path.parent, f"cases.jsonl cannot be read ({exc})") from None
    lines = text.split("\n")
    lines.pop()  # "" after the final newline, or the torn tail of a killed writer
    rows: dict[str, dict[str, Any]] = {}
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except ValueError:
            raise damaged(path.parent, f"cases.jsonl line {number} is not JSON") from None
        problem = _row_problem(row)
        if problem:
            raise damaged(path.parent, f"cases.jsonl line {number} {problem}")
        rows[row["case_id"]] = row
    return rows


def _check_results(folder: Path) -> None:
    path = folder / "results.csv"
    if not path.is_file():
        raise damaged(folder, "it has no results.csv")
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header = next(reader, [])
            width = len(header)
            bad = next((i for i, r in enumerate(reader, start=2) if len(r) != width), None)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise damaged(folder, f"results.csv cannot be read ({exc})") from None
    missing = sorted(set(ROW_FIELDS) - set(header))
    if missing:
        raise damaged(folder, f"results.csv has no {', '.join(missing)} column")
    if bad is not None:
        raise damaged(folder, f"results.csv line {bad} does not have the {width} header columns")


def check_sweep_folder(folder: Path) -> None:
    """Refuse a sweep folder that is missing, unfinished or damaged (module docstring)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ConfigError(
            "no such folder; expected the --out folder of a finished 'quadsim sweep' run",
            source=str(folder),
        )
    summary = folder / "summary.json"
    if not summary.is_file():
        raise damaged(folder, "it has no summary.json, so the sweep has not finished")
    try:
        value = json.loads(summary.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise damaged(folder, f"summary.json cannot be read as JSON ({exc})") from None
    if not isinstance(value, dict):
        raise damaged(folder, "summary.json is not a JSON object")
    read_rows(folder / "cases.jsonl")
    _check_results(folder)


IDENTITY_NAME = "sweep.json"
"""What a sweep folder holds: the sweep's name and the hash of its spec (written when the
sweep starts, checked by every later sweep or merge into the folder)."""
RUN_FILES = ("complete.json", "run.json", "telemetry.npz")
"""Files that make a folder a run folder."""


def spec_identity(name: str, spec_document: Any) -> dict[str, str]:
    """The identity of a sweep: its name and the hash of its spec's content (comments and
    key order aside)."""
    text = json.dumps(spec_document, sort_keys=True, default=str)
    return {"sweep": name, "spec_sha256": hashlib.sha256(text.encode()).hexdigest()}


def check_sweep_out(folder: Path, identity: dict[str, str], spec_path: str) -> None:
    """Refuse (ConfigError, exit status 2) an ``--out`` folder that holds something else
    than this sweep: a run folder, another spec's sweep, a non-empty folder of other
    files (:func:`record_identity` then records this sweep's)."""
    folder = Path(folder)
    source = f"--out {folder}"
    entries = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
    run = [n for n in RUN_FILES if n in entries]
    if run:
        raise ConfigError(
            f"is a run folder ({', '.join(run)}), not a sweep folder; a sweep would mix its "
            "cases into it: choose another --out",
            source=source,
        )
    held = _held_identity(folder, entries)
    if held is not None and (
        held["sweep"] != identity["sweep"]
        or held["spec_sha256"] not in ("?", identity["spec_sha256"])
    ):
        raise ConfigError(
            f"holds the sweep '{held.get('sweep')}' of another spec "
            f"({', '.join(n for n in entries if n != '.lock')}), not that of {spec_path} "
            f"('{identity['sweep']}'); resuming into it would mix the two: choose another --out",
            source=source,
        )
    others = [n for n in entries if n not in (".lock", "cases.jsonl", IDENTITY_NAME)]
    if held is None and not {"cases.jsonl", "summary.json"} & set(entries) and others:
        raise ConfigError(
            f"is a folder that is not empty ({', '.join(others[:5])}) and holds no sweep; "
            "choose another --out",
            source=source,
        )


def record_identity(folder: Path, identity: dict[str, str]) -> None:
    """Write the sweep's identity into its folder (:data:`IDENTITY_NAME`), atomically."""
    tmp = Path(folder) / (IDENTITY_NAME + ".partial")
    tmp.write_text(json.dumps(identity, indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, Path(folder) / IDENTITY_NAME)


def _held_identity(folder: Path, entries: list[str]) -> dict[str, str] | None:
    """The identity the folder records, else the name its summary gives (an older sweep
    folder), else None."""
    for name, keys in ((IDENTITY_NAME, ("sweep", "spec_sha256")), ("summary.json", ("sweep",))):
        if name not in entries:
            continue
        try:
            value = json.loads((folder / name).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise damaged(folder, f"{name} cannot be read as JSON ({exc})") from None
        if not isinstance(value, dict):
            raise damaged(folder, f"{name} is not a JSON object")
        if name == IDENTITY_NAME:
            return {k: str(value.get(k)) for k in keys}
        return {"sweep": str(value.get("sweep")), "spec_sha256": "?"}
    return None
