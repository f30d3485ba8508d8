"""Clean-rate maps of a sweep: the rate of runs meeting a verdict over two swept parameters.

For a sweep whose grid varies an x parameter (one key, or several keys set together by one
linked grid axis: each combination is then one column) and a y parameter, a map is a heat
map per controller (rows of panels) and per combination of the other varied parameters
(columns of panels, e.g. the take-off mode; seeds are pooled): each cell is coloured and
labelled with the fraction of its runs that have status ``ok`` and a true ``verdict``
(default ``takeoff.slope_goal``, :mod:`quadsim.analysis.metrics`). Where at least half of
a cell's runs ended in the same take-off abort (``metric.takeoff.abort``: ``slid``,
``cannot_level``; ``slid, bounced`` when the run touched the deck again after a lift-off,
``metric.takeoff.recontacts``), the cell also names it with its count: an abort that set
the vehicle down on its feet, or one that hopped. Cells without runs stay blank.

A sweep spec draws its maps when it finishes (``maps:``, :mod:`quadsim.analysis.sweep`),
and ``quadsim plot-sweep DIR --map X Y`` draws one from a finished folder; both write
``<name>.png`` beside ``results.csv``.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from quadsim.config.schema import meta
from quadsim.errors import ConfigError, did_you_mean
from quadsim.sinks.sweep_labels import metric_label, parameter_label

__all__ = [
    "ABORT_COLUMN",
    "RECONTACTS_COLUMN",
    "MapPanel",
    "MapSpec",
    "check_map",
    "map_panels",
    "plot_map",
]

ABORT_COLUMN = "metric.takeoff.abort"
"""Row column naming how a take-off aborted (empty or None: it did not)."""
RECONTACTS_COLUMN = "metric.takeoff.recontacts"
"""Row column counting deck re-contacts after lift-off."""
_POOLED = ("param.seed", "param.controller.name")
_DPI = 110


@dataclass(frozen=True)
class MapSpec:
    """One clean-rate map (module docstring)."""

    x: tuple[str, ...]
    """Scenario key(s) of the x axis; several: the keys of one linked grid axis."""
    y: str
    """Scenario key of the y axis."""
    verdict: str = "takeoff.slope_goal"
    """Boolean metric column (without ``metric.``) a run must have true to count."""
    name: str = field(default="clean_map", metadata=meta(name=True))
    """Names the figure, ``<name>.png``."""

    def __post_init__(self) -> None:
        if not self.x:
            raise ValueError("a map needs at least one x key")


@dataclass(frozen=True)
class MapPanel:
    """One controller's map at one combination of the other varied parameters."""

    rate: np.ndarray
    """(Y, X) fraction of the cell's runs meeting the verdict; NaN where it has none."""
    runs: np.ndarray
    """(Y, X) runs per cell."""
    abort: np.ndarray
    """(Y, X) object: the cell's dominant abort as ``"slid 2/3"``, or ``""``."""


def _text(value: Any) -> str:
    """A cell as text, the same for a value in memory and its results.csv text."""
    return "" if value is None else str(value)


def _plain(text: str) -> str:
    """A value as a figure writes it: ``one_minus_cos`` reads "one minus cos"."""
    return text.replace("_", " ")


def _numeric(labels: Sequence[str]) -> bool:
    try:
        [float(v) for v in labels]
    except ValueError:
        return False
    return True


def _levels(labels: Sequence[str], numeric_sort: bool) -> list[str]:
    """Distinct labels: ascending when numeric and ``numeric_sort``, else as first met."""
    seen = list(dict.fromkeys(labels))
    return sorted(seen, key=float) if numeric_sort and _numeric(seen) else seen


def _x_label(row: Mapping[str, Any], keys: Sequence[str]) -> str:
    return " / ".join(_text(row.get(f"param.{k}")) for k in keys)


def _facets(rows: Sequence[Mapping[str, Any]], spec: MapSpec) -> list[str]:
    """``param.*`` columns besides x, y, seed and controller that vary across rows."""
    used = {f"param.{k}" for k in (*spec.x, spec.y)} | set(_POOLED)
    names = [k for k in rows[0] if k.startswith("param.") and k not in used]
    return [n for n in names if len({_text(r.get(n)) for r in rows}) >= 2]


def _met(row: Mapping[str, Any], verdict: str) -> bool:
    return row.get("status") == "ok" and row.get(f"metric.{verdict}") in (True, "True")


def _abort(row: Mapping[str, Any]) -> str:
    """How the row's take-off aborted (module docstring), or ``""``."""
    abort = _text(row.get(ABORT_COLUMN))
    if abort and float(row.get(RECONTACTS_COLUMN) or 0) > 0:
        return f"{abort}, bounced"
    return abort


def map_panels(
    rows: Sequence[Mapping[str, Any]], spec: MapSpec
) -> tuple[list[str], list[str], dict[tuple[str, str], MapPanel]]:
    """(x levels, y levels, panels keyed by (controller, facet label)) of ``spec``'s map.

    The facet label joins ``name: value`` of every other varied parameter (the key's last
    part and the value, underscores as spaces, e.g. ``mode: pivot``; ``""`` if none).
    """
    facets = _facets(rows, spec)
    xs = _levels([_x_label(r, spec.x) for r in rows], numeric_sort=len(spec.x) == 1)
    ys = _levels([_text(r.get(f"param.{spec.y}")) for r in rows], numeric_sort=True)
    cells: dict[tuple[str, str], dict[tuple[int, int], list[Mapping[str, Any]]]] = {}
    for row in rows:
        facet = ", ".join(
            f"{_plain(f.split('.')[-1])}: {_plain(_text(row.get(f)))}" for f in facets
        )
        cell = (ys.index(_text(row.get(f"param.{spec.y}"))), xs.index(_x_label(row, spec.x)))
        panel = cells.setdefault((str(row.get("controller", "")), facet), {})
        panel.setdefault(cell, []).append(row)
    panels = {}
    for key, panel in cells.items():
        rate = np.full((len(ys), len(xs)), math.nan)
        runs = np.zeros((len(ys), len(xs)), dtype=int)
        abort = np.full((len(ys), len(xs)), "", dtype=object)
        for (i, j), members in panel.items():
            runs[i, j] = len(members)
            rate[i, j] = sum(_met(r, spec.verdict) for r in members) / len(members)
            aborts = [a for a in map(_abort, members) if a]
            if aborts:
                top = max(dict.fromkeys(aborts), key=aborts.count)
                if 2 * aborts.count(top) >= len(members):
                    abort[i, j] = f"{top} {aborts.count(top)}/{len(members)}"
        panels[key] = MapPanel(rate=rate, runs=runs, abort=abort)
    return xs, ys, panels


def check_map(rows: Sequence[Mapping[str, Any]], spec: MapSpec, source: str) -> None:
    """ConfigError unless every key of ``spec`` is a parameter column and its verdict a
    metric column of ``rows``."""
    params = [k.removeprefix("param.") for k in rows[0] if k.startswith("param.")]
    for key in (*spec.x, spec.y):
        if key not in params:
            raise ConfigError(
                f"map '{spec.name}': '{key}' is not a parameter of this sweep"
                f"{did_you_mean(key, params)}; expected one of {params}",
                source=source,
            )
    metrics = [k.removeprefix("metric.") for k in rows[0] if k.startswith("metric.")]
    if metrics and spec.verdict not in metrics:
        raise ConfigError(
            f"map '{spec.name}': verdict '{spec.verdict}' is not a metric of this sweep"
            f"{did_you_mean(spec.verdict, metrics)}; expected a true/false metric such as "
            "takeoff.slope_goal or takeoff.clean",
            source=source,
        )


def plot_map(rows: Sequence[Mapping[str, Any]], out: Path, spec: MapSpec) -> Path:
    """Write ``out/<spec.name>.png`` (module docstring); return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs, ys, panels = map_panels(rows, spec)
    width = max(1.6 + 0.62 * len(xs), 3.6)  # in; the title wraps to it
    fig, axes = plt.subplots(
        len(panels),
        1,
        figsize=(width, 1.1 + (0.9 + 0.5 * len(ys)) * len(panels)),
        squeeze=False,
        layout="constrained",
    )
    cmap = matplotlib.colormaps["RdYlGn"].with_extremes(bad="#dddddd")
    turn = 90 if max(map(len, xs)) > 7 else 0
    for ax, ((controller, facet), panel) in zip(axes[:, 0], panels.items(), strict=True):
        image = ax.imshow(
            np.ma.masked_invalid(panel.rate),
            origin="lower",
            cmap=cmap,
            vmin=0.0,
            vmax=1.0,
            aspect="auto",
        )
        for (i, j), rate in np.ndenumerate(panel.rate):
            if math.isfinite(rate):
                abort = _plain(panel.abort[i, j]).replace(", ", ",\n").replace(" ", "\n")
                text = f"{rate:.2f}" + (f"\n{abort}" if abort else "")
                ink = "white" if not 0.2 <= rate <= 0.85 else "black"  # on dark red, dark green
                ax.text(j, i, text, ha="center", va="center", fontsize=6, color=ink, linespacing=1)
        ax.set_title(", ".join(p for p in (controller, facet) if p), fontsize=9)
        ax.set_xticks(range(len(xs)), [_plain(x) for x in xs], rotation=turn, fontsize=7)
        ax.set_yticks(range(len(ys)), [_plain(y) for y in ys], fontsize=7)
        ax.set_ylabel(parameter_label(spec.y), fontsize=7)
    axes[-1, 0].set_xlabel(" / ".join(parameter_label(k) for k in spec.x), fontsize=8)
    bar = fig.colorbar(image, ax=axes, shrink=0.6, aspect=40)
    bar.set_label(f"rate of {metric_label(spec.verdict)} (status ok)", fontsize=8)
    seeds = len({_text(r.get("param.seed")) for r in rows})
    title = (
        f"{_plain(spec.name)}: {len(rows)} runs, {seeds} seed(s) pooled per cell; in each "
        "cell: the rate, and an abort that ended at least half its runs"
    )
    fig.suptitle(textwrap.fill(title, int(width * 12.5)), fontsize=9)
    path = Path(out) / f"{spec.name}.png"
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path
