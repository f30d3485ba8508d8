"""Controller comparison: one scenario and seed, several controllers, metrics side by side.

``quadsim compare SCENARIO --controllers ladrc,ap-adrc`` runs the scenario once per
controller (same seed, same disturbances, same parameter set), computes
``quadsim.analysis.metrics.compute_metrics`` for each run, and writes into the output folder

* ``comparison.md``: a markdown table, one column per controller, best value per row in
  bold (smallest, for every row: errors, times, effort, slip);
* ``comparison.csv``: the same numbers, unrounded;
* ``runs/<label>/`` per run (``ladrc``, ``ladrc--no-ge`` for the variant ``ladrc/no-ge``):
  a complete run folder as ``quadsim scenario`` writes it (``telemetry.npz``, ``run.json``,
  ``metrics.json``, ``plots/``, ``complete.json`` last), so ``quadsim render``, ``view``
  and ``export`` take it;
* the figures of :mod:`quadsim.analysis.plots`, every controller overlaid.

This module also holds the single-run outputs of ``quadsim scenario``
(:func:`record_run`, :func:`run_outputs`: ``metrics.json`` and the plots) and the argparse
glue (:func:`add_compare_command`, :func:`run_compare`) for ``quadsim.cli.main``.
"""

from __future__ import annotations

import argparse
import csv
import math
from collections.abc import Mapping, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from quadsim.errors import ConfigError, NotScorableError
from quadsim.units import CHANNEL_UNITS

if TYPE_CHECKING:
    from quadsim.config.scenario import Scenario
    from quadsim.sim.result import RunResult

__all__ = [
    "Comparison",
    "add_compare_command",
    "compare",
    "metrics_for",
    "plot_run",
    "record_run",
    "run_compare",
    "run_controller",
    "run_metrics",
    "run_outputs",
    "table_rows",
]

_CHANNEL_KEYS = (
    ("rmse", "RMSE"),
    ("iae", "IAE"),
    ("peak_error", "peak abs(e)"),
    ("settling_time_s", "settling time [s]"),
    ("overshoot_percent", "overshoot [%]"),
    ("steady_state_band", "final-1s band"),
)
_WINDOW_KEYS = (
    ("peak_deviation", "peak deviation"),
    ("recovery_time_s", "recovery [s]"),
    ("peak_to_peak", "peak-to-peak"),
)
_TAKEOFF_KEYS = (
    ("slip_m", "slip before lift-off [m]"),
    ("recontacts", "deck re-contacts"),
    ("max_tilt_rad", "max tilt after lift-off [rad]"),
    ("time_to_level_s", "time to level [s]"),
    ("time_to_hover_s", "time to hover [s]"),
)


@dataclass(frozen=True)
class Comparison:
    """What :func:`compare` wrote and measured."""

    scenario: Scenario
    results: dict[str, RunResult]
    """Run per controller name, in the order given."""
    metrics: dict[str, dict[str, Any]]
    """``compute_metrics`` output per controller name."""
    run_dirs: dict[str, Path]
    """Complete run folder per controller name (``OUT/runs/<label>``)."""
    markdown: str
    files: tuple[Path, ...]


def metrics_for(result: RunResult) -> dict[str, Any]:
    """:func:`quadsim.analysis.score.score` of a run plus its ``run`` identification."""
    from quadsim.analysis.score import score

    s = result.scenario
    metrics = score(result)
    metrics["run"] = {
        "scenario": s.name,
        "controller": result.controller_name,
        "parameters": s.controller.parameters,
        "seed": s.seed,
        "status": str(result.status),
        "reason": result.reason,
    }
    return metrics


def run_controller(
    scenario_name_or_path: str | Path | dict, controller: str, overrides: Sequence[str] = ()
) -> RunResult:
    """Run the scenario flown by the registered ``controller`` (other keys unchanged)."""
    from quadsim.config.scenario import load_scenario
    from quadsim.sim.run import run

    scenario, _ = load_scenario(
        scenario_name_or_path, overrides=[*overrides, f"controller.name={controller}"]
    )
    return run([scenario])[0]


def plot_run(result: RunResult, out_dir: Path, *, progress: bool = False) -> list[Path]:
    """The single-run figures of :mod:`quadsim.analysis.plots` into ``out_dir``; the paths.
    ``progress``: a bar over the figures on stderr."""
    from quadsim.analysis.plots import plot_runs

    runs = [(result.controller_name, result.telemetry)]
    return plot_runs(runs, result.scenario, out_dir, progress=progress)


def run_metrics(result: RunResult) -> dict[str, Any]:
    """What ``metrics.json`` holds for ``result``: :func:`metrics_for`, or for a run too
    short to score (:class:`quadsim.errors.NotScorableError`, a failure in its first control
    period) the reason, ``{"error": ..., "status": ..., "reason": ...}``."""
    try:
        return metrics_for(result)
    except NotScorableError as exc:
        return {"error": str(exc), "status": str(result.status), "reason": result.reason}


def run_outputs(
    result: RunResult,
    out_dir: Path,
    *,
    plots: bool = True,
    metrics: dict[str, Any] | None = None,
    progress: bool = False,
) -> list[str]:
    """Write ``metrics.json`` (``metrics``, by default :func:`run_metrics`) and (``plots``)
    the single-run figures into the run folder (``progress``: a bar over them).

    Returns the file names written (for the summary line).
    """
    from quadsim.analysis.metrics import write_metrics

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_metrics(run_metrics(result) if metrics is None else metrics, out_dir / "metrics.json")
    if not plots:
        return ["metrics.json"]
    figures = plot_run(result, out_dir / "plots", progress=progress)
    return ["metrics.json", f"plots/ ({len(figures)} PNG)"]


def record_run(
    result: RunResult,
    document: dict[str, Any],
    out_dir: Path,
    *,
    plots: bool = True,
    metrics: dict[str, Any] | None = None,
    progress: bool = False,
) -> list[str]:
    """A run folder's outputs but the marker: ``telemetry.npz``, ``run.json``, then
    :func:`run_outputs` (with ``metrics``); the caller seals the folder after any further
    output (:func:`quadsim.sinks.run_folder.seal`). Returns the names beyond the first two."""
    from quadsim.sinks.outputs import write_run

    write_run(result, document, out_dir, complete=False)
    return run_outputs(result, out_dir, plots=plots, metrics=metrics, progress=progress)


def _value(x: Any) -> float | None:
    return None if x is None else float(x)


def table_rows(metrics: dict[str, dict[str, Any]]) -> list[tuple[str, dict[str, float | None]]]:
    """(row label, value per controller) for every metric row of the comparison table.

    A null value (never settled, never recovered, never levelled) ranks worst.
    """
    first = next(iter(metrics.values()))
    rows: list[tuple[str, dict[str, float | None]]] = []

    def add(label: str, getter) -> None:
        rows.append((label, {c: _value(getter(m)) for c, m in metrics.items()}))

    for ch in first["channels"]:
        unit = CHANNEL_UNITS.get(ch, "")
        for key, label in _CHANNEL_KEYS:
            if key == "overshoot_percent" and first["channels"][ch]["response"] != "step":
                continue
            suffix = "" if "[" in label else f" [{unit}]"
            add(f"{ch}: {label}{suffix}", lambda m, ch=ch, key=key: m["channels"][ch][key])
    for i, win in enumerate(first["windows"]):
        head = f"window {i + 1} ({win['start_s']:g}-{win['end_s']:g} s)"
        for ch in win["channels"]:
            for key, label in _WINDOW_KEYS:
                suffix = "" if "[" in label else f" [{CHANNEL_UNITS.get(ch, '')}]"
                add(
                    f"{head} {ch}: {label}{suffix}",
                    lambda m, i=i, ch=ch, key=key: (m["windows"][i]["channels"].get(ch) or {}).get(
                        key
                    ),
                )
    add("rotor effort [N² s]", lambda m: m["control"]["effort_N2s"])
    if first["control"]["saturation_time_s"] is not None:
        add("rotor saturation time [s]", lambda m: m["control"]["saturation_time_s"])
    if first.get("takeoff") is not None:
        for key, label in _TAKEOFF_KEYS:
            add(label, lambda m, key=key: (m.get("takeoff") or {}).get(key))
    return rows


def _best(values: dict[str, float | None]) -> set[str]:
    finite = {c: v for c, v in values.items() if v is not None and math.isfinite(v)}
    if len(values) < 2 or not finite:
        return set()
    low = min(finite.values())
    if all(v == low for v in finite.values()) and len(finite) == len(values):
        return set()  # a tie everywhere marks nothing
    return {c for c, v in finite.items() if v <= low + 1e-12 * max(1.0, abs(low))}


def _fmt(v: float | None) -> str:
    if v is None:
        return "—"
    if v == 0.0:
        return "0"
    return f"{v:.4g}" if 1e-3 <= abs(v) < 1e5 else f"{v:.3e}"


def markdown_table(
    scenario: Scenario, metrics: dict[str, dict[str, Any]], command: str | None = None
) -> str:
    """The comparison as markdown: a header and one column per controller."""
    names = list(metrics)
    lines = [
        f"# Comparison: {scenario.name}",
        "",
        f"{scenario.description.strip()}",
        "",
        f"Seed {scenario.seed}, parameters `{scenario.controller.parameters}`, "
        f"{scenario.vehicle.actuators} actuators, {scenario.duration:g} s. "
        "**Bold**: best (smallest) in the row; — : never settled / recovered (ranks worst).",
    ]
    if command:
        lines += ["", f"Regenerate: `{command}`"]
    status = [
        f"{m['run']['status']}" + (f" ({m['run']['reason']})" if m["run"]["reason"] else "")
        for m in metrics.values()
    ]
    lines += [
        "",
        "| metric | " + " | ".join(f"`{n}`" for n in names) + " |",
        "|---|" + "---:|" * len(names),
        "| run status | " + " | ".join(status) + " |",
    ]
    for label, values in table_rows(metrics):
        best = _best(values)
        cells = [f"**{_fmt(values[n])}**" if n in best else _fmt(values[n]) for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _write_csv(path: Path, metrics: dict[str, dict[str, Any]]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["metric", *metrics])
        for label, values in table_rows(metrics):
            w.writerow([label, *("" if v is None else repr(v) for v in values.values())])


def compare(
    scenario_name_or_path: str | Path,
    controllers: Sequence[str],
    *,
    overrides: Sequence[str] = (),
    variants: Mapping[str, Sequence[str]] | None = None,
    out_dir: Path,
    plots: bool = True,
    overwrite: bool = False,
    progress: bool = False,
) -> Comparison:
    """Run the scenario once per controller; write each run's folder, table, CSV and plots.

    Parameters
    ----------
    scenario_name_or_path:
        Packaged scenario name or YAML path.
    controllers:
        Registered controller names (``controllers.registry.CONTROLLERS``), >= 1, distinct.
    overrides:
        ``KEY.PATH=VALUE`` scenario overrides applied to every run (not
        ``controller.name``).
    variants:
        Optional named sets of extra overrides (e.g. ``{"no-ground-effect":
        ["vehicle.ground_effect.enabled=false"]}``): every controller is then also run once
        per variant, labelled ``controller/variant``, so one table shows a model option's
        effect beside the controllers'.
    out_dir:
        Output folder (created); each run's folder is ``out_dir/runs/<label>`` with ``/``
        written ``--``. Every one is claimed (:func:`quadsim.sinks.run_folder.claim`)
        before anything runs.
    plots:
        Also write the figures (overlaid, and each run's own).
    overwrite:
        Replace runs already in ``out_dir/runs`` (else ConfigError before anything runs).
    progress:
        Draw a bar over the finished runs on stderr.
    """
    from controllers.registry import CONTROLLERS
    from quadsim.analysis.plots import plot_runs
    from quadsim.config.scenario import load_scenario
    from quadsim.errors import did_you_mean
    from quadsim.sim.controller_factory import build_scenario_step_controller
    from quadsim.sim.run import run_one
    from quadsim.sinks import run_folder
    from quadsim.sinks.progress import runs_bar

    if not controllers or len(set(controllers)) != len(controllers):
        raise ConfigError(
            f"--controllers needs distinct names, got {list(controllers)}", source="command line"
        )
    for c in controllers:
        if c not in CONTROLLERS:
            raise ConfigError(
                f"unknown controller '{c}'{did_you_mean(c, CONTROLLERS)}; available: "
                f"{', '.join(CONTROLLERS)}",
                source="--controllers",
            )
    out_dir = Path(out_dir)
    jobs: dict[str, tuple[str, list[str]]] = {c: (c, list(overrides)) for c in controllers}
    for name, extra in (variants or {}).items():
        for c in controllers:
            jobs[f"{c}/{name}"] = (c, [*overrides, *extra])
    loaded = {
        label: load_scenario(scenario_name_or_path, overrides=[*ov, f"controller.name={c}"])
        for label, (c, ov) in jobs.items()
    }
    run_dirs = {label: out_dir / "runs" / label.replace("/", "--") for label in jobs}
    results: dict[str, RunResult] = {}
    with ExitStack() as claims:
        built = {}
        for label, (sc, _) in loaded.items():
            built[label] = build_scenario_step_controller([sc])
            needed = run_folder.telemetry_bytes(
                sc.n_control_steps, len(built[label].internal_names)
            )
            claims.enter_context(
                run_folder.claim(run_dirs[label], overwrite=overwrite, needed_bytes=needed)
            )
        with runs_bar(len(jobs), enabled=progress, desc="compare") as bar:
            for label, (sc, document) in loaded.items():
                result = run_one(sc, built[label], name=jobs[label][0])
                record_run(result, document, run_dirs[label], plots=plots)
                run_folder.seal(run_dirs[label], str(result.status))
                results[label] = result
                bar.update()
    metrics = {c: metrics_for(r) for c, r in results.items()}
    scenario = next(iter(results.values())).scenario
    sets = "".join(f" --set {o}" for o in overrides)
    sets += "".join(f" --variant {n}:{o}" for n, extra in (variants or {}).items() for o in extra)
    command = f"quadsim compare {scenario_name_or_path} --controllers {','.join(controllers)}{sets}"
    text = markdown_table(scenario, metrics, command)
    (out_dir / "comparison.md").write_text(text, encoding="utf-8")
    _write_csv(out_dir / "comparison.csv", metrics)
    files = [out_dir / "comparison.md", out_dir / "comparison.csv"]
    if plots:
        overlaid = [(c, r.telemetry) for c, r in results.items()]
        files += plot_runs(overlaid, scenario, out_dir, progress=progress)
    return Comparison(scenario, results, metrics, run_dirs, text, tuple(files))


# ---------------------------------------------------------------------------- CLI glue
def add_compare_command(sub: argparse._SubParsersAction) -> None:
    """Add ``quadsim compare SCENARIO --controllers a,b [--set K=V] [--out DIR]``."""
    p = sub.add_parser(
        "compare", help="run one scenario with several controllers; metrics table and plots"
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="packaged name or .yaml path")
    p.add_argument(
        "--controllers",
        default="ladrc,ap-adrc,rbf-adrc,pid",
        help="comma-separated controller names (default: all four)",
    )
    p.add_argument("--seed", type=int, help="override the seed")
    p.add_argument("--duration", type=float, help="override the duration, s")
    p.add_argument("--parameters", help="parameter set name or YAML path")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override any scenario key (repeatable)",
    )
    p.add_argument(
        "--out", type=Path, help="output folder (default runs/compare/<scenario>/<time>)"
    )
    p.add_argument(
        "--variant",
        action="append",
        default=[],
        metavar="NAME:KEY.PATH=VALUE",
        help="also run every controller with this override, labelled controller/NAME "
        "(repeat with the same NAME for several keys), e.g. "
        "no-ge:vehicle.ground_effect.enabled=false",
    )
    p.add_argument(
        "--no-plots", action="store_true", help="table, CSV and run folders without figures"
    )
    p.add_argument(
        "--overwrite", action="store_true", help="replace the runs already in --out/runs"
    )


def run_compare(args: argparse.Namespace) -> int:
    """Run ``quadsim compare``; prints the table; exit 0 if every run finished ``ok``."""
    from quadsim.sinks.outputs import default_run_dir
    from quadsim.sinks.progress import wanted

    overrides = list(args.set)
    for key, value in (
        ("seed", args.seed),
        ("duration", args.duration),
        ("controller.parameters", args.parameters),
    ):
        if value is not None:
            overrides.append(f"{key}={value}")
    names = [c.strip() for c in args.controllers.split(",") if c.strip()]
    variants: dict[str, list[str]] = {}
    for text in args.variant:
        name, sep, assignment = text.partition(":")
        if not sep or not name or "=" not in assignment:
            raise ConfigError(
                f"got {text!r}, expected NAME:KEY.PATH=VALUE, e.g. "
                "no-ge:vehicle.ground_effect.enabled=false",
                source="--variant",
            )
        variants.setdefault(name, []).append(assignment)
    stem = Path(args.scenario).stem
    out = args.out or default_run_dir(stem, root=Path("runs") / "compare")
    result = compare(
        args.scenario,
        names,
        overrides=overrides,
        variants=variants,
        out_dir=out,
        plots=not args.no_plots,
        overwrite=args.overwrite,
        progress=wanted(args.quiet),
    )
    print(result.markdown)
    figures = len(result.files) - 2
    print(
        f"outputs    {out}/ (comparison.md, comparison.csv, {figures} figures; runs/: "
        f"{', '.join(p.name for p in result.run_dirs.values())}, each for 'quadsim render', "
        "'view' and 'export')"
    )
    ok = all(str(r.status) == "ok" for r in result.results.values())
    return 0 if ok else 1
