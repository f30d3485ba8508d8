"""A finished sweep's folder from synthetic rows, for the sweep-figure tests."""

from __future__ import annotations

import csv
import json
from pathlib import Path


def write_sweep_folder(folder: Path, rows: list[dict[str, str]]) -> Path:
    """Write ``rows`` (results.csv text cells with ``case_id`` and ``index``) as a finished
    sweep's folder: results.csv, cases.jsonl, then summary.json; return ``folder``."""
    with (folder / "results.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (folder / "cases.jsonl").write_text(
        "".join(json.dumps({**r, "index": int(r["index"])}) + "\n" for r in rows)
    )
    (folder / "summary.json").write_text(json.dumps({"cases": len(rows)}))
    return folder
