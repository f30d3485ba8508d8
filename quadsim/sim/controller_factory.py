"""Build the controller a scenario names: registry name + parameter set + overrides.

Parameter sets are data files (``controllers/params/*.yaml``, or any YAML path). The
scenario's ``controller.overrides`` mapping is merged over the file before validation,
so ``--set controller.overrides.ladrc.x.kp=5`` changes one gain. The take-off's foot
geometry (``takeoff.foot``) is the simulated model's (:func:`quadsim.config.feet.model_feet`),
not a parameter.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from controllers.config import ParameterSet, parameter_set_from_mapping, params_dir
from controllers.interface import VehicleController
from controllers.kernel import build_compiled_controller
from controllers.registry import CONTROLLERS, build_controller
from controllers.schema import SchemaError
from quadsim import seeding
from quadsim.config.feet import model_feet
from quadsim.config.scenario import Scenario
from quadsim.config.schema import describe_folder, load_yaml
from quadsim.errors import ConfigError, did_you_mean
from quadsim.physics.from_scenario import thrust_limits, vehicle_params
from quadsim.sim.stepping import StepController

__all__ = [
    "build_scenario_controller",
    "build_scenario_step_controller",
    "load_parameter_set",
    "parameter_set_names",
]


def parameter_set_names() -> dict[str, str]:
    """Shipped parameter sets and their one-line descriptions."""
    return describe_folder(params_dir())


def _parameter_path(name_or_path: str) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or "/" in name_or_path:
        return candidate
    path = params_dir() / f"{name_or_path}.yaml"
    if not path.exists():
        names = [p.stem for p in params_dir().glob("*.yaml")]
        raise ConfigError(
            f"no parameter set named '{name_or_path}'{did_you_mean(name_or_path, names)}; "
            f"shipped sets are: {', '.join(sorted(names))} (or give a path to a .yaml file)",
            key="controller.parameters",
        )
    return path


def _merge(base: Any, overrides: Any) -> Any:
    if isinstance(base, dict) and isinstance(overrides, dict):
        out = copy.deepcopy(base)
        for key, value in overrides.items():
            out[key] = _merge(out[key], value) if key in out else copy.deepcopy(value)
        return out
    return copy.deepcopy(overrides)


_PARSED: dict[tuple[str, int | None, str], ParameterSet] = {}
"""Parsed parameter sets by (file, its modification time, repr of the overrides)."""
_PARSED_MAX = 256


def load_parameter_set(name_or_path: str, overrides: dict[str, Any] | None = None) -> ParameterSet:
    """Load a parameter set by shipped name or path, merge ``overrides``, validate.

    Parsed once per file version and overrides (the result is frozen): a batch of hundreds
    of worlds or a sweep reads each file once, and an edited file is read again.
    """
    path = _parameter_path(name_or_path)
    try:
        version = path.stat().st_mtime_ns
    except OSError:
        version = None  # load_yaml reports the missing file
    key = (str(path), version, repr(overrides))
    if key not in _PARSED:
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.clear()
        _PARSED[key] = _parse_parameter_set(path, overrides)
    return _PARSED[key]


def _parse_parameter_set(path: Path, overrides: dict[str, Any] | None) -> ParameterSet:
    document = load_yaml(path)
    source = str(path)
    if overrides:
        document = _merge(document, overrides)
        source += " (with controller.overrides)"
    if not isinstance(document, dict):
        raise ConfigError("expected a mapping of parameter-set keys", source=source)
    try:
        parameter_set = parameter_set_from_mapping(document, source=source)
    except SchemaError as exc:
        raise ConfigError(exc.detail, source=exc.source, key=exc.key) from None
    takeoff = dataclasses.replace(parameter_set.takeoff, foot=model_feet().takeoff_foot)
    return dataclasses.replace(parameter_set, takeoff=takeoff)


def build_scenario_controller(scenario: Scenario) -> VehicleController:
    """The controller named by ``scenario.controller``, for the scenario's vehicle."""
    spec = scenario.controller
    if spec.name not in CONTROLLERS:
        raise ConfigError(
            f"unknown controller '{spec.name}'{did_you_mean(spec.name, CONTROLLERS)}; "
            f"available: {', '.join(CONTROLLERS)}",
            key="controller.name",
        )
    parameter_set = load_parameter_set(spec.parameters, spec.overrides)
    lo, hi = thrust_limits(scenario)
    try:
        return build_controller(
            spec.name,
            params=vehicle_params(scenario),
            parameter_set=parameter_set,
            dt=scenario.control_dt,
            thrust_min=lo,
            thrust_max=hi,
            rng=seeding.stream(scenario.seed, seeding.CONTROLLER),
            on_ground=scenario.initial.on_deck,
            landing=scenario.landing,
            landing_offset=scenario.landing_offset,
        )
    except ValueError as exc:  # values that are valid alone but inconsistent together
        source = f"parameter set '{spec.parameters}'" + (
            " with controller.overrides" if spec.overrides else ""
        )
        if "* dt" in str(exc):  # a gain x period stability limit: the rate is what to change
            raise ConfigError(
                f"got {spec.rate:g} Hz, too slow for controller '{spec.name}' with {source} "
                f"({exc}, dt = 1/controller.rate = {scenario.control_dt:g} s); raise "
                "controller.rate",
                key="controller.rate",
            ) from None
        raise ConfigError(f"cannot build controller '{spec.name}': {exc}", source=source) from None


def build_scenario_step_controller(scenarios: Sequence[Scenario]) -> StepController:
    """One compiled controller (:class:`controllers.kernel.CompiledCascade`) for the worlds
    of ``scenarios``: world ``i`` flies as :func:`build_scenario_controller`
    ``(scenarios[i])`` would. Worlds may differ in controller, parameter set, overrides,
    vehicle, thrust limits, deck start and seed; they share the control period."""
    for s in scenarios:
        if s.controller.name not in CONTROLLERS:
            build_scenario_controller(s)  # raises the ConfigError naming the key
    first = scenarios[0]
    limits = [thrust_limits(s) for s in scenarios]
    try:
        return build_compiled_controller(
            [s.controller.name for s in scenarios],
            n_worlds=len(scenarios),
            params=[vehicle_params(s) for s in scenarios],
            parameter_set=[
                load_parameter_set(s.controller.parameters, s.controller.overrides)
                for s in scenarios
            ],
            dt=first.control_dt,
            thrust_min=[lo for lo, _ in limits],
            thrust_max=[hi for _, hi in limits],
            rngs=[seeding.stream(s.seed, seeding.CONTROLLER) for s in scenarios],
            on_ground=[s.initial.on_deck for s in scenarios],
            landing=[s.landing for s in scenarios],
            landing_offset=[s.landing_offset for s in scenarios],
        )
    except ValueError as exc:  # values that are valid alone but inconsistent together
        spec = first.controller
        source = f"parameter set '{spec.parameters}'" + (
            " with controller.overrides" if spec.overrides else ""
        )
        raise ConfigError(f"cannot build controller '{spec.name}': {exc}", source=source) from None
