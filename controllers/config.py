"""Controller parameter sets: frozen dataclasses and a strict builder from plain mappings.

A parameter set is a data file (``controllers/params/<name>.yaml``) holding everything the
registry (``controllers.registry``) needs to build any of its controllers for one vehicle:
per-channel LADRC gains (Qiao et al. 2022, Table 2 columns), AP-ADRC adaptation, RBF
network settings, PID gains, output limits and the attitude-target limits. Layout::

    name: tuned                  # must equal the file's stem
    source: "..."                # where the numbers come from
    reconstruction: false        # true: read from the garbled Table 2 (docs/paper.md, section 3)
    description: "..."
    position_decimation: 1       # attitude samples per position sample
    limits:
      max_tilt: 0.35             # rad
      min_vertical_accel: 1.0    # m/s^2
      output: {x: {u_min: .., u_max: ..}, y: .., z: .., roll: .., pitch: .., yaw: ..}
    ladrc:      {x: {kp, kd, b0, omega_o, r, h0, td, observer}, ... all six channels}
    pid:        {x: {kp, ki, kd, derivative_tau}, ... all six channels}
    adaptation: {x: {gamma_p, ...}, ... all six channels}
    network:    {roll: {hidden, ...}, pitch: .., yaw: ..}
    takeoff:    {clearance, spool_threshold, hold_bandwidth, hold_time, return_bandwidth, ...}

``takeoff.foot`` is not a key: the feet are the vehicle model's, which a simulator fills in
(``quadsim.sim.controller_factory`` reads them from the MJCF); a set built here carries
:class:`controllers.takeoff.TakeoffConfig`'s default, the shipped model's feet.

The output limits of ``limits.output`` are written into both the LADRC and the PID gains
of their channel. Every key is required and unknown keys are refused: the builder raises
``ValueError`` naming the dotted key path (``"ladrc.x.kpp"``) and the allowed keys. PyYAML
is imported lazily by :func:`load_parameter_set`, so importing this module costs numpy only.
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Generic, TypeVar

from controllers.adaptive import AdaptiveGainConfig
from controllers.channel import AdrcGains
from controllers.names import ATTITUDE_CHANNELS, CHANNELS, POSITION_CHANNELS
from controllers.pid import PidGains
from controllers.rbf import RbfConfig
from controllers.takeoff import TakeoffConfig

__all__ = [
    "ATTITUDE_CHANNELS",
    "CHANNELS",
    "POSITION_CHANNELS",
    "AttitudeSet",
    "ChannelSet",
    "Limits",
    "OutputLimits",
    "ParameterSet",
    "load_parameter_set",
    "parameter_set_from_mapping",
    "parameter_set_names",
    "params_dir",
]

T = TypeVar("T")


@dataclass(frozen=True)
class ChannelSet(Generic[T]):
    """One value per channel of the cascade."""

    x: T
    y: T
    z: T
    roll: T
    pitch: T
    yaw: T

    def __getitem__(self, channel: str) -> T:
        """The value of ``channel`` (one of :data:`CHANNELS`)."""
        if channel not in CHANNELS:
            raise KeyError(channel)
        return getattr(self, channel)


@dataclass(frozen=True)
class AttitudeSet(Generic[T]):
    """One value per attitude channel."""

    roll: T
    pitch: T
    yaw: T

    def __getitem__(self, channel: str) -> T:
        """The value of ``channel`` (one of :data:`ATTITUDE_CHANNELS`)."""
        if channel not in ATTITUDE_CHANNELS:
            raise KeyError(channel)
        return getattr(self, channel)


@dataclass(frozen=True)
class OutputLimits:
    """Limits of one channel's output u (m/s^2 for position, rad/s^2 for attitude)."""

    u_min: float
    """Lower limit, units of u."""
    u_max: float
    """Upper limit, units of u."""


@dataclass(frozen=True)
class Limits:
    """Limits of the cascade outside the channels (``controllers.targets``)."""

    max_tilt: float
    """Largest tilt of the thrust from vertical the targets may ask for, rad."""
    min_vertical_accel: float
    """Floor on the vertical virtual acceleration Hz, m/s^2."""
    output: ChannelSet[OutputLimits]
    """Per-channel output limits (also inside :attr:`ParameterSet.ladrc` and ``.pid``)."""


@dataclass(frozen=True)
class ParameterSet:
    """Everything the registry needs to build its controllers (module docstring)."""

    name: str
    """The set's name; a shipped file is named ``<name>.yaml``."""
    source: str
    """Where the numbers come from (paper table, reconstruction, tuning run)."""
    reconstruction: bool
    """True when read from the garbled Table 2 (docs/paper.md, section 3)."""
    description: str
    """One line for listings."""
    position_decimation: int
    """Attitude samples per position sample, >= 1."""
    limits: Limits
    ladrc: ChannelSet[AdrcGains]
    """TD + LESO + PD gains per channel, output limits included."""
    pid: ChannelSet[PidGains]
    """PID gains per channel, output limits included."""
    adaptation: ChannelSet[AdaptiveGainConfig]
    """AP-ADRC gain adaptation per channel (the registry uses x, y, z)."""
    network: AttitudeSet[RbfConfig]
    """RBF-ADRC robust network per attitude channel."""
    takeoff: TakeoffConfig
    """Ground phase for take-off from a deck (``controllers.takeoff``)."""


def _keys_error(path: str, message: str, allowed: typing.Iterable[str]) -> ValueError:
    return ValueError(f"{path}: {message}; allowed keys: {', '.join(allowed)}")


def _mapping(data: Any, path: str, keys: tuple[str, ...]) -> Mapping[str, Any]:
    """Check ``data`` is a mapping with exactly ``keys``; errors name the key path."""
    label = path or "parameter set"
    if not isinstance(data, Mapping):
        raise ValueError(f"{label}: expected a mapping with keys {', '.join(keys)}, got {data!r}")
    for key in data:
        if key not in keys:
            close = difflib.get_close_matches(str(key), keys, n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise _keys_error(_join(path, str(key)), f"unknown key{hint}", keys)
    missing = [key for key in keys if key not in data]
    if missing:
        raise _keys_error(label, f"missing key(s) {', '.join(missing)}", keys)
    return data


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _scalar(value: Any, kind: Any, path: str) -> Any:
    """Convert one YAML scalar to the annotated type ``kind``, or raise naming ``path``."""
    origin = typing.get_origin(kind)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(kind)
        if value is None and type(None) in options:
            return None
        (kind,) = [k for k in options if k is not type(None)]
    if kind is bool:
        if isinstance(value, bool):
            return value
    elif kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif kind is float:
        if isinstance(value, int | float) and not isinstance(value, bool):
            return float(value)
    elif kind is str:
        if isinstance(value, str):
            return value
    elif typing.get_origin(kind) is tuple:
        items = typing.get_args(kind)
        if isinstance(value, list | tuple) and len(value) == len(items):
            return tuple(
                _scalar(v, k, f"{path}[{i}]")
                for i, (v, k) in enumerate(zip(value, items, strict=True))
            )
    else:
        raise TypeError(f"{path}: no YAML conversion for type {kind!r}")
    name = getattr(kind, "__name__", str(kind))
    raise ValueError(f"{path}: expected {name}, got {value!r}")


def _record(cls: type[T], data: Any, path: str, **given: Any) -> T:
    """Build the frozen dataclass ``cls`` from ``data`` plus the fields in ``given``."""
    hints = typing.get_type_hints(cls)
    keys = tuple(f.name for f in fields(cls) if f.name not in given)
    data = _mapping(data, path, keys)
    values = {key: _scalar(data[key], hints[key], _join(path, key)) for key in keys}
    try:
        return cls(**values, **given)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from exc


def _per_channel(data: Any, path: str, names: tuple[str, ...], build: Any) -> dict[str, Any]:
    data = _mapping(data, path, names)
    return {name: build(data[name], _join(path, name), name) for name in names}


def parameter_set_from_mapping(data: Mapping[str, Any]) -> ParameterSet:
    """Build a :class:`ParameterSet` from a plain mapping (e.g. ``yaml.safe_load`` output).

    Raises
    ------
    ValueError
        On a missing or unknown key, a value of the wrong type, or a value the component
        dataclasses refuse; the message starts with the dotted key path.
    """
    top = tuple(f.name for f in fields(ParameterSet))
    data = _mapping(data, "", top)
    limits = _mapping(data["limits"], "limits", tuple(f.name for f in fields(Limits)))
    output = _per_channel(
        limits["output"], "limits.output", CHANNELS, lambda d, p, _: _record(OutputLimits, d, p)
    )
    for name, lim in output.items():
        if not lim.u_min < lim.u_max:
            raise ValueError(f"limits.output.{name}: need u_min < u_max, got {lim}")
    max_tilt = _scalar(limits["max_tilt"], float, "limits.max_tilt")
    if not 0.0 < max_tilt < 0.5 * math.pi:
        raise ValueError(f"limits.max_tilt: must lie in (0, pi/2) rad, got {max_tilt}")
    min_vertical = _scalar(limits["min_vertical_accel"], float, "limits.min_vertical_accel")
    if not min_vertical > 0.0:
        raise ValueError(f"limits.min_vertical_accel: must be > 0 m/s^2, got {min_vertical}")
    decimation = _scalar(data["position_decimation"], int, "position_decimation")
    if decimation < 1:
        raise ValueError(f"position_decimation: must be >= 1, got {decimation}")

    def limited(cls: type) -> Any:
        def build(d: Any, p: str, name: str) -> Any:
            return _record(cls, d, p, u_min=output[name].u_min, u_max=output[name].u_max)

        return build

    return ParameterSet(
        name=_scalar(data["name"], str, "name"),
        source=_scalar(data["source"], str, "source"),
        reconstruction=_scalar(data["reconstruction"], bool, "reconstruction"),
        description=_scalar(data["description"], str, "description"),
        position_decimation=decimation,
        limits=Limits(max_tilt, min_vertical, ChannelSet(**output)),
        ladrc=ChannelSet(**_per_channel(data["ladrc"], "ladrc", CHANNELS, limited(AdrcGains))),
        pid=ChannelSet(**_per_channel(data["pid"], "pid", CHANNELS, limited(PidGains))),
        adaptation=ChannelSet(
            **_per_channel(
                data["adaptation"],
                "adaptation",
                CHANNELS,
                lambda d, p, _: _record(AdaptiveGainConfig, d, p),
            )
        ),
        network=AttitudeSet(
            **_per_channel(
                data["network"],
                "network",
                ATTITUDE_CHANNELS,
                lambda d, p, _: _record(RbfConfig, d, p),
            )
        ),
        takeoff=_record(TakeoffConfig, data["takeoff"], "takeoff", foot=TakeoffConfig.foot),
    )


def params_dir() -> Path:
    """The folder of the shipped parameter sets (``controllers/params``)."""
    return Path(__file__).resolve().parent / "params"


def parameter_set_names() -> tuple[str, ...]:
    """Names of the shipped parameter sets, sorted."""
    return tuple(sorted(p.stem for p in params_dir().glob("*.yaml")))


def load_parameter_set(name_or_path: str | Path) -> ParameterSet:
    """Load a shipped parameter set by name (``"tuned"``) or any YAML file by path.

    A string without a path separator or ``.yaml`` suffix is a shipped name. Raises
    ``ValueError`` for an unknown name (listing the shipped ones) or a bad file (prefixed
    with the file name), ``FileNotFoundError`` for a missing path.
    """
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or "/" in text or text.endswith((".yaml", ".yml")):
        path = Path(name_or_path)
    else:
        names = parameter_set_names()
        if text not in names:
            close = difflib.get_close_matches(text, names, n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ValueError(
                f"unknown parameter set '{text}'{hint}; shipped sets: {', '.join(names)}"
            )
        path = params_dir() / f"{text}.yaml"
    import yaml  # lazily: keep ``import controllers`` numpy-only

    with open(path, encoding="utf-8") as handle:
        data = yaml.safe_load(handle)
    try:
        return parameter_set_from_mapping(data)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from exc
