"""Robustness-sweep figures: success rate and a metric against each swept parameter.

Reads a sweep folder's ``results.csv`` (:mod:`quadsim.analysis.sweep`) and writes, for every swept
parameter (every ``param.*`` column with two or more values, other than the controller and
the seed; a text parameter such as ``takeoff.mode`` gets one tick per value),
``sweep_<parameter>.png`` with two panels sharing the parameter axis, one line
or marker set per controller:

* **success rate**: the fraction of runs that succeeded at each value of the parameter
  (the other swept parameters and the seeds pooled): status ``ok`` and, for a take-off,
  a clean one (``metric.takeoff.clean``, :mod:`quadsim.analysis.metrics`);
* **metric**: every run's value of the chosen metric (dots) and its median per value (line).

Axes carry names and units (:mod:`quadsim.sinks.sweep_labels`), not key paths; controllers
differ in colour, line style and marker, so equal curves stay visible.

A parameter with more than :data:`MAX_LEVELS` distinct values (random samples) is binned
into :data:`BINS` equal-count bins, plotted at each bin's median. ``quadsim plot-sweep
DIR`` writes them; :func:`quadsim.analysis.sweep.run_sweep` writes them when a sweep finishes.
``quadsim plot-sweep DIR --map X Y`` writes a clean-rate map instead
(:mod:`quadsim.sinks.sweep_maps`).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadsim.config.schema import check_name
from quadsim.errors import ConfigError, did_you_mean
from quadsim.sinks.sweep_labels import metric_label, parameter_label
from quadsim.sinks.sweep_maps import MapSpec, check_map, plot_map

__all__ = [
    "BINS",
    "MAX_LEVELS",
    "Series",
    "add_plot_sweep_command",
    "categories",
    "default_metric",
    "failure_reasons",
    "plot_sweep",
    "read_results",
    "run_plot_sweep_command",
    "series",
    "succeeded",
    "success_label",
    "swept_parameters",
]

MAX_LEVELS = 8
"""A parameter with more distinct values than this is binned."""
BINS = 5
"""Equal-count bins of a sampled parameter."""

_NOT_SWEPT = ("param.controller.name", "param.seed")
_DPI = 110
_LINESTYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "^", "D", "v")


def read_results(folder: Path) -> list[dict[str, str]]:
    """The rows of ``folder/results.csv``; ConfigError if the folder holds no sweep."""
    path = Path(folder) / "results.csv"
    if not path.is_file():
        raise ConfigError(
            f"{folder}: no results.csv here; expected the --out folder of a finished "
            "'quadsim sweep' run"
        )
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ConfigError(f"{path}: no rows; run the sweep first")
    return rows


def _number(value: Any) -> float:
    """A cell as a float (its text in results.csv or its value in memory); NaN if none."""
    try:
        return float(value) if value not in (None, "") else math.nan
    except (TypeError, ValueError):  # text, or a list-valued parameter
        return math.nan


def succeeded(row: Mapping[str, Any]) -> bool:
    """Status ``ok`` and, where the row has a take-off or a landing, a clean one."""
    verdicts = (row.get(f"metric.{phase}.clean") for phase in ("takeoff", "landing"))
    # a bool in memory, its text in results.csv; absent or empty where there is no phase
    return row.get("status") == "ok" and all(v in (None, "", True, "True") for v in verdicts)


def failure_reasons(rows: Sequence[Mapping[str, Any]]) -> dict[str, int]:
    """How many runs that did not :func:`succeeded` fail for each reason, most first: the
    status and its reason for a run that did not end ``ok``, else each take-off or landing
    criterion missed (``metric.<phase>.problems``; a run can miss several)."""
    counts: dict[str, int] = {}
    for row in rows:
        if succeeded(row):
            continue
        if row.get("status") != "ok":
            reason = row.get("reason") or ""
            reasons = [f"{row.get('status')}: {reason}" if reason else str(row.get("status"))]
        else:
            reasons = []
            for phase, name in (("takeoff", "take-off"), ("landing", "landing")):
                problems = str(row.get(f"metric.{phase}.problems") or "")
                reasons += [f"{name}: {p.strip()}" for p in problems.split(";") if p.strip()]
            reasons = reasons or ["not clean (no problem recorded)"]
        for reason in reasons:
            counts[reason] = counts.get(reason, 0) + 1
    return dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def categories(rows: Sequence[Mapping[str, Any]], name: str) -> list[str] | None:
    """The distinct texts of a text-valued column ``name`` in the order first met, or None
    when every value is a number."""
    values = [r.get(name) for r in rows]
    if all(math.isfinite(_number(v)) for v in values):
        return None
    return list(dict.fromkeys("" if v is None else str(v) for v in values))


def swept_parameters(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """``param.*`` columns whose values (numbers or texts) vary across rows (controller,
    seed aside)."""
    names = [k for k in rows[0] if k.startswith("param.") and k not in _NOT_SWEPT]
    swept = []
    for name in names:
        texts = categories(rows, name)
        if texts is not None:
            if len(texts) >= 2:
                swept.append(name)
            continue
        values = np.array([_number(r.get(name)) for r in rows])
        if len(np.unique(values)) >= 2:
            swept.append(name)
    return swept


def success_label(rows: Sequence[Mapping[str, Any]]) -> str:
    """The success-rate axis label, naming only the phases the rows have."""
    phases = [
        words
        for phase, words in (("takeoff", "take-off"), ("landing", "landing"))
        if any(r.get(f"metric.{phase}.clean") not in (None, "") for r in rows)
    ]
    if not phases:
        return "success rate (status ok)"
    return f"success rate (ok, clean {' and '.join(phases)})"


def _x(rows: Sequence[Mapping[str, Any]], parameter: str) -> np.ndarray:
    """The x value of each row: the number, or a text's index in :func:`categories`."""
    texts = categories(rows, parameter)
    if texts is None:
        return np.array([_number(r.get(parameter)) for r in rows])
    cell = ["" if r.get(parameter) is None else str(r.get(parameter)) for r in rows]
    return np.array([float(texts.index(c)) for c in cell])


def default_metric(folder: Path) -> str | None:
    """The metric the sweep ranks its worst cases by (``summary.json``), if recorded."""
    path = Path(folder) / "summary.json"
    try:
        worst = json.loads(path.read_text(encoding="utf-8")).get("worst") or []
    except (OSError, ValueError):
        return None
    fixed = {"index", "case_id", "status", "reason", "command"}
    keys = [k for k in worst[0] if k not in fixed] if worst else []
    return keys[0] if keys else None


def _levels(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(level index per row, x position per level): the values, or equal-count bins."""
    unique = np.unique(values)
    if len(unique) <= MAX_LEVELS:
        return np.searchsorted(unique, values), unique
    edges = np.quantile(values, np.linspace(0.0, 1.0, BINS + 1))
    index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, BINS - 1)
    centres = np.array([np.median(values[index == b]) for b in range(BINS)])
    return index, centres


def _file_name(parameter: str) -> str:
    return "sweep_" + re.sub(r"[^A-Za-z0-9_.-]", "_", parameter.removeprefix("param.")) + ".png"


@dataclass(frozen=True)
class Series:
    """One controller's curves against one parameter."""

    x: np.ndarray
    """(L,) parameter value of each level (bin median when binned)."""
    success_rate: np.ndarray
    """(L,) fraction of the level's runs that :func:`succeeded`."""
    runs: np.ndarray
    """(L,) runs at each level."""
    metric_median: np.ndarray
    """(L,) median of the metric over the level's runs with a value (NaN if none)."""
    points: tuple[np.ndarray, np.ndarray]
    """(parameter, metric) of every run of this controller."""


def series(
    rows: Sequence[Mapping[str, Any]], parameter: str, metric: str | None
) -> dict[str, Series]:
    """Per controller, success rate and metric median at each level of ``parameter``."""
    x = _x(rows, parameter)
    level, centres = _levels(x)
    ok = np.array([succeeded(r) for r in rows])
    controller = np.array([r.get("controller", "") for r in rows])
    column = f"metric.{metric}" if metric else None
    values = np.array([_number(r.get(column)) if column else math.nan for r in rows])
    out = {}
    for name in sorted(set(controller.tolist())):
        mine = controller == name
        at = [mine & (level == b) for b in range(len(centres))]
        out[name] = Series(
            x=centres,
            success_rate=np.array([ok[m].mean() if m.any() else math.nan for m in at]),
            runs=np.array([int(m.sum()) for m in at]),
            metric_median=np.array(
                [
                    np.median(values[m][np.isfinite(values[m])])
                    if np.isfinite(values[m]).any()
                    else math.nan
                    for m in at
                ]
            ),
            points=(x[mine], values[mine]),
        )
    return out


def plot_sweep(
    rows: Sequence[Mapping[str, Any]],
    out: Path,
    *,
    metric: str | None,
    parameters: Sequence[str] | None = None,
    title: str = "",
) -> list[Path]:
    """Write ``sweep_<parameter>.png`` for each swept parameter into ``out``; return the paths.

    Parameters
    ----------
    rows:
        ``results.csv`` rows (:func:`read_results`), or the sweep's rows in memory.
    metric:
        Metric key without the ``metric.`` prefix (e.g. ``takeoff.slip_m``), or None for the
        success-rate panel only.
    parameters:
        ``param.*`` columns to plot against; default :func:`swept_parameters`.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parameters = list(parameters) if parameters is not None else swept_parameters(rows)
    written = []
    for parameter in parameters:
        panels = 2 if metric else 1
        fig, axes = plt.subplots(panels, 1, figsize=(8, 3.0 * panels + 0.6), sharex=True)
        axes = np.atleast_1d(axes)
        for i, (name, s) in enumerate(series(rows, parameter, metric).items()):
            style = {"color": f"C{i}", "ls": _LINESTYLES[i % len(_LINESTYLES)]}
            axes[0].plot(
                s.x, s.success_rate, marker=_MARKERS[i % len(_MARKERS)], label=name, **style
            )
            if metric:
                axes[1].plot(*s.points, ".", color=f"C{i}", alpha=0.45)
                axes[1].plot(s.x, s.metric_median, marker="s", label=f"{name} median", **style)
        axes[0].set_ylabel(success_label(rows))
        axes[0].set_ylim(-0.05, 1.05)
        if metric:
            axes[1].set_ylabel(metric_label(metric))
        for ax in axes:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="best")
        texts = categories(rows, parameter)
        values = _x(rows, parameter).tolist()
        binned = " (equal-count bins)" if len(set(values)) > MAX_LEVELS else ""
        name = parameter_label(parameter)
        axes[-1].set_xlabel(name + binned)
        if texts is not None:
            axes[-1].set_xticks(range(len(texts)), texts)
        fig.suptitle(title or f"sweep over {name}: {len(rows)} runs", fontsize=12)
        fig.tight_layout()
        path = Path(out) / _file_name(parameter)
        fig.savefig(path, dpi=_DPI)
        plt.close(fig)
        written.append(path)
    return written


def _check_metric(rows: Sequence[Mapping[str, Any]], metric: str, folder: Path) -> None:
    known = [k.removeprefix("metric.") for k in rows[0] if k.startswith("metric.")]
    if metric not in known:
        raise ConfigError(
            f"{folder}/results.csv: --metric '{metric}' is not a column of this sweep"
            f"{did_you_mean(metric, known)}; expected one of the metric.* columns without the "
            "prefix, e.g. takeoff.slip_m or channels.z.rmse"
        )


def _check_parameters(rows: Sequence[Mapping[str, Any]], names: Sequence[str], folder: Path):
    swept = swept_parameters(rows)
    for name in names:
        if name not in swept:
            short = [s.removeprefix("param.") for s in swept]
            raise ConfigError(
                f"{folder}/results.csv: --param '{name.removeprefix('param.')}' is not a swept "
                f"parameter{did_you_mean(name.removeprefix('param.'), short)}; expected one of "
                f"{short or '(none: nothing varies)'}"
            )


def add_plot_sweep_command(subparsers: argparse._SubParsersAction) -> None:
    """Register ``quadsim plot-sweep``."""
    p = subparsers.add_parser(
        "plot-sweep",
        help="plot success rate and a metric against each swept parameter",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("folder", metavar="DIR", type=Path, help="a sweep's --out folder")
    p.add_argument(
        "--metric", help="metric key without 'metric.' (default: the sweep's worst.metric)"
    )
    p.add_argument(
        "--param",
        action="append",
        default=None,
        help="swept parameter to plot against (repeatable; default: every one)",
    )
    p.add_argument(
        "--map",
        nargs=2,
        metavar=("X", "Y"),
        help="draw a clean-rate map instead: the rate of runs meeting --verdict over swept "
        "parameters X and Y, per controller (X may join the keys of a linked grid axis with "
        "'+', e.g. deck.roll_deg+deck.pitch_deg)",
    )
    p.add_argument(
        "--verdict",
        default=MapSpec.verdict,
        help="with --map: true/false metric a run must meet (default %(default)s)",
    )
    p.add_argument(
        "--map-name",
        default=MapSpec.name,
        help="with --map: the figure's name, DIR/NAME.png (default %(default)s)",
    )


def run_plot_sweep_command(args: argparse.Namespace) -> int:
    """``quadsim plot-sweep``: write the figures next to results.csv and list them."""
    rows = read_results(args.folder)
    if args.map:
        check_name(args.map_name, source="command line", key="--map-name")
        spec = MapSpec(
            x=tuple(args.map[0].split("+")),
            y=args.map[1],
            verdict=args.verdict,
            name=args.map_name,
        )
        check_map(rows, spec, f"{args.folder}/results.csv")
        print(plot_map(rows, args.folder, spec))
        return 0
    metric = args.metric or default_metric(args.folder)
    if metric:
        _check_metric(rows, metric, args.folder)
    names = [p if p.startswith("param.") else f"param.{p}" for p in args.param or []]
    _check_parameters(rows, names, args.folder)
    paths = plot_sweep(rows, args.folder, metric=metric, parameters=names or None)
    if not paths:
        print(f"{args.folder}: no numeric parameter varies; nothing to plot")
    for path in paths:
        print(path)
    return 0
