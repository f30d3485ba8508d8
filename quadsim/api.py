"""The public Python API: load a scenario, run it, read its telemetry, score and compare.

Everything here is re-exported by ``quadsim`` (lazily, so ``import quadsim`` stays cheap)::

    import quadsim

    result = quadsim.run("tilted_deck", overrides=["deck.roll_deg=10"], seed=3)
    z = quadsim.arrays(result)["position"][:, 2]          # m, one row per controller step
    scores = quadsim.evaluate(result)                      # quadsim.analysis.metrics schema
    runs = quadsim.compare_controllers("hover", ["ladrc", "pid"], duration=5.0)

A scenario is a packaged name, a YAML path, a mapping (the parsed YAML) or a
:class:`~quadsim.config.scenario.Scenario`. A controller is ``None`` (the scenario's own), a
registered name (``controllers.registry.CONTROLLERS``), any object following
:class:`controllers.interface.VehicleController`, or a callable ``factory(scenario) ->
VehicleController`` (e.g. a user's class wrapped in a lambda), called once per run.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from controllers.interface import VehicleController
from quadsim.analysis.score import score
from quadsim.config.scenario import Scenario, load_scenario
from quadsim.disturbances import DISTURBANCES
from quadsim.sim import run as sim
from quadsim.sim.result import RunResult
from quadsim.sim.telemetry import COMPACT, FULL, Telemetry, TelemetryOptions
from quadsim.sinks.export import export_telemetry, flat_columns

if TYPE_CHECKING:
    import pandas

__all__ = [
    "ControllerLike",
    "ScenarioLike",
    "arrays",
    "compare_controllers",
    "dataframe",
    "evaluate",
    "export",
    "load",
    "register_disturbance",
    "run",
    "run_many",
]

ScenarioLike = str | Path | Mapping[str, Any] | Scenario
"""A packaged scenario name, a YAML path, a parsed mapping, or a loaded Scenario."""

ControllerLike = None | str | VehicleController | Callable[[Scenario], VehicleController]
"""``None`` (the scenario's controller), a registered name, an instance, or a factory."""


def _override_list(overrides: Any) -> list[str]:
    """``overrides`` as a list of ``KEY.PATH=VALUE`` strings: one string stands for itself;
    anything but strings is a TypeError naming the parameter."""
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, bytes | Mapping) or not isinstance(overrides, Iterable):
        raise TypeError(
            f"overrides: expected a 'KEY.PATH=VALUE' string or a list of them, got "
            f"{type(overrides).__name__} {overrides!r:.200}"
        )
    items = list(overrides)
    bad = [o for o in items if not isinstance(o, str)]
    if bad:
        raise TypeError(
            f"overrides: expected 'KEY.PATH=VALUE' strings, got {type(bad[0]).__name__} "
            f"{bad[0]!r:.200}"
        )
    return items


def _seed_list(seeds: Any) -> list[int]:
    """``seeds`` as a non-empty list of integers; TypeError or ValueError naming it."""
    if isinstance(seeds, str | bytes | Mapping) or not isinstance(seeds, Iterable):
        raise TypeError(
            f"seeds: expected a sequence of integers (one world per seed, e.g. range(3)), got "
            f"{type(seeds).__name__} {seeds!r:.200}"
        )
    items = list(seeds)
    bad = [s for s in items if isinstance(s, bool) or not isinstance(s, int | np.integer)]
    if bad:
        raise TypeError(f"seeds: expected integers, got {type(bad[0]).__name__} {bad[0]!r:.200}")
    if not items:
        raise ValueError("seeds: expected at least one seed, got none")
    return [int(s) for s in items]


def _load(
    scenario: ScenarioLike,
    overrides: Sequence[str],
    seed: int | None,
    duration: float | None,
) -> tuple[Scenario, dict[str, Any] | None]:
    overrides = _override_list(overrides)
    extra = [f"{k}={v}" for k, v in (("seed", seed), ("duration", duration)) if v is not None]
    if isinstance(scenario, Scenario):
        if overrides:
            raise TypeError(
                "overrides need the scenario's document: pass its name, path or mapping, or "
                "use dataclasses.replace on the Scenario"
            )
        changes = {k: v for k, v in (("seed", seed), ("duration", duration)) if v is not None}
        return dataclasses.replace(scenario, **changes), None
    source = dict(scenario) if isinstance(scenario, Mapping) else scenario
    return load_scenario(source, overrides=[*overrides, *extra])


def load(
    scenario: ScenarioLike,
    *,
    overrides: str | Sequence[str] = (),
    seed: int | None = None,
    duration: float | None = None,
) -> Scenario:
    """Load and validate a scenario, applying ``KEY.PATH=VALUE`` overrides (as ``--set``).

    ``seed`` and ``duration`` (s) are shorthands for the overrides of the same keys.
    Raises :class:`quadsim.errors.ConfigError` naming the bad key and value.
    """
    return _load(scenario, overrides, seed, duration)[0]


def _controller(
    scenario: Scenario, controller: VehicleController | Callable[[Scenario], VehicleController]
) -> tuple[VehicleController, str]:
    if isinstance(controller, VehicleController) and not isinstance(controller, type):
        return controller, type(controller).__name__
    if callable(controller):
        built = controller(scenario)
        if not isinstance(built, VehicleController):
            raise TypeError(
                f"the controller factory returned {type(built).__name__}, which lacks the "
                "VehicleController interface (dt, internal_names, reset, update, internals)"
            )
        return built, type(built).__name__
    raise TypeError(
        f"controller must be None, a registered name, a VehicleController or a factory, got "
        f"{type(controller).__name__}"
    )


def run(
    scenario: ScenarioLike,
    *,
    controller: ControllerLike = None,
    overrides: str | Sequence[str] = (),
    seed: int | None = None,
    duration: float | None = None,
    out: Path | str | None = None,
) -> RunResult:
    """Run one scenario to its end (or first failure) and return the result.

    Parameters
    ----------
    scenario:
        Name, path, mapping or Scenario (:data:`ScenarioLike`).
    controller:
        See :data:`ControllerLike`; a name is applied as ``controller.name=<name>``.
    overrides:
        ``KEY.PATH=VALUE`` strings, exactly as ``quadsim scenario --set`` (or one such
        string).
    seed, duration:
        Shorthands for the ``seed`` and ``duration`` (s) overrides.
    out:
        If given, the run folder (``telemetry.npz``, ``run.json``) is written there, as the
        CLI writes it (needs a scenario given by name, path or mapping).

    Returns
    -------
    :class:`quadsim.sim.result.RunResult`; ``status`` says whether it ran to the end.
    """
    overrides = _override_list(overrides)
    if isinstance(controller, str):
        overrides = [*overrides, f"controller.name={controller}"]
        controller = None
    sc, document = _load(scenario, overrides, seed, duration)
    if controller is None:  # the scenario's own: compiled, straight through the loop
        result = sim.run([sc])[0]
    else:
        built, name = _controller(sc, controller)
        result = sim.run([sc], built, names=[name])[0]
    if out is not None:
        if document is None:
            raise TypeError("out= needs the scenario's document: pass its name, path or mapping")
        from quadsim.sinks.outputs import write_run

        write_run(result, document, Path(out))
    return result


def run_many(
    scenario: ScenarioLike,
    *,
    seeds: Sequence[int],
    controller: str | None = None,
    overrides: str | Sequence[str] = (),
    duration: float | None = None,
    telemetry: str | TelemetryOptions = "compact",
    nthread: int = 0,
    progress: bool | None = None,
) -> list[RunResult]:
    """Run one scenario for each of ``seeds``, all worlds stepped together.

    The worlds are the N worlds of one loop over one ``mujoco.batch.Batch``
    (:func:`quadsim.sim.run.run`); world ``i`` equals ``run(scenario, seed=seeds[i], ...)``
    to round-off (in full telemetry). Faults, sensor noise, ``pid`` and every registered
    controller run; a combination that cannot share one batch raises a ValueError saying
    why.

    Parameters
    ----------
    seeds:
        One world per seed, in this order.
    controller, overrides, duration:
        As :func:`run` (a registered controller name only).
    telemetry:
        ``"compact"`` (float32, no controller internals: 256 worlds x 12 s in ~0.6 GiB),
        ``"full"`` (float64 with internals, as a single run records) or
        :class:`quadsim.sim.telemetry.TelemetryOptions` (e.g. ``every=10`` rows).
    nthread:
        Threads of the batch (0: all CPUs).
    progress:
        Draw a bar of the simulated time on stderr (tqdm; none for under 3 s simulated).
        None (default): only when stderr is a terminal, so logs, pipes and notebooks stay
        clean.

    Returns
    -------
    list of RunResult, one per seed.
    """
    overrides = _override_list(overrides)
    if controller is not None:
        overrides = [*overrides, f"controller.name={controller}"]
    scenarios = [_load(scenario, overrides, seed, duration)[0] for seed in _seed_list(seeds)]
    options = {"compact": COMPACT, "full": FULL}.get(telemetry, telemetry)  # type: ignore[arg-type]
    if not isinstance(options, TelemetryOptions):
        raise ValueError(
            f"telemetry must be 'compact', 'full' or TelemetryOptions, got {telemetry!r}"
        )
    from quadsim.sinks.progress import progress_bar, shown_by_default

    shown = shown_by_default() if progress is None else progress
    duration = max((s.duration for s in scenarios), default=0.0)
    with progress_bar(duration, enabled=shown) as bar:
        update = bar if shown else None  # no callback: the compiled loop runs unchunked
        return sim.run(scenarios, telemetry=options, nthread=nthread, progress=update)


def _telemetry(source: RunResult | Telemetry) -> Telemetry:
    return source.telemetry if isinstance(source, RunResult) else source


def arrays(source: RunResult | Telemetry, *, flat: bool = False) -> dict[str, np.ndarray]:
    """Telemetry as named numpy arrays, cut to the rows recorded.

    ``flat=False``: the columns of :data:`quadsim.sim.telemetry.COLUMNS` with their shapes
    (``position`` is (rows, 3)) plus ``internals`` (rows, k). ``flat=True``: 1-D columns
    named as in the CSV export (``position_x``, ``internal.x.z3``; :mod:`quadsim.sinks.export`).
    """
    tel = _telemetry(source)
    if flat:
        return {name: values for name, (values, _) in flat_columns(tel).items()}
    return tel.trimmed()


def dataframe(source: RunResult | Telemetry) -> pandas.DataFrame:
    """Telemetry as a pandas DataFrame of the flat columns; units in ``df.attrs["units"]``.

    Needs pandas (not a dependency of quadsim).
    """
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("quadsim.dataframe needs pandas: pip install pandas") from None
    flat = flat_columns(_telemetry(source))
    frame = pd.DataFrame({name: values for name, (values, _) in flat.items()})
    frame.attrs["units"] = {name: unit for name, (_, unit) in flat.items()}
    return frame


def evaluate(result: RunResult, **options: Any) -> dict[str, Any]:
    """Metrics of a run: :func:`quadsim.analysis.score.score` (the scenario's disturbance
    windows cut to the time simulated, thrust limits, contact threshold and, when it starts
    on the deck, deck frame); ``options`` are passed on (e.g. ``band=0.02``)."""
    return score(result, **options)


def compare_controllers(
    scenario: ScenarioLike,
    controllers: Sequence[ControllerLike] | Mapping[str, ControllerLike],
    *,
    overrides: str | Sequence[str] = (),
    seed: int | None = None,
    duration: float | None = None,
) -> dict[str, RunResult]:
    """Run the same scenario (same seed, deck and gusts) once per controller.

    ``controllers`` is a sequence (labelled by name, or by class name for instances and
    factories, made unique with ``#2``...) or a mapping label -> controller. Returns the
    results by label, in the order given; score them with :func:`evaluate`.
    """
    if isinstance(controllers, Mapping):
        items = list(controllers.items())
    else:
        items = []
        for c in controllers:
            label = c if isinstance(c, str) else "scenario" if c is None else _label(c)
            taken = {k for k, _ in items}
            unique, i = label, 2
            while unique in taken:
                unique, i = f"{label}#{i}", i + 1
            items.append((unique, c))
    return {
        label: run(scenario, controller=c, overrides=overrides, seed=seed, duration=duration)
        for label, c in items
    }


def _label(controller: Any) -> str:
    if isinstance(controller, type):
        return controller.__name__
    if isinstance(controller, VehicleController):
        return type(controller).__name__
    return getattr(controller, "__name__", type(controller).__name__)


def export(source: RunResult | Telemetry, path: Path | str, format: str = "csv") -> Path:
    """Write telemetry as CSV, MATLAB .mat or Parquet (:mod:`sinks.export`); returns path."""
    run_info: dict[str, Any] = {}
    if isinstance(source, RunResult):
        sc = source.scenario
        run_info = {"scenario": sc.name, "seed": sc.seed, "controller": source.controller_name}
    return export_telemetry(_telemetry(source), path, format, run=run_info)


def register_disturbance(name: str, cls: type) -> None:
    """Make a user disturbance class available as ``type: <name>`` in scenario entries.

    ``cls`` is a frozen dataclass with ``start``/``end`` and the disturbance protocol of
    :mod:`quadsim.disturbances` (``bind(...)`` returning a bound copy, ``wrench(t) -> (6,)``
    in the world frame). Subclassing :class:`quadsim.disturbances.ConstantWrench` gives
    the window, onset and binding for free. Re-registering the same class is allowed.
    """
    if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
        raise TypeError(f"{cls!r} is not a dataclass type")
    missing = [m for m in ("bind", "wrench", "start", "end") if not hasattr(cls, m)]
    if missing:
        raise TypeError(f"{cls.__name__} lacks {', '.join(missing)} (see quadsim.disturbances)")
    if DISTURBANCES.get(name, cls) is not cls:
        raise ValueError(f"disturbance type {name!r} is already registered")
    DISTURBANCES[name] = cls
