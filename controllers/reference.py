"""The scalar reference cascade: slow, readable Python objects the compiled kernel is
tested against.

Production controllers come from ``controllers.registry.build_controller`` and
``controllers.kernel.build_compiled_controller`` (one compiled implementation over a
world axis). The objects built here -- :class:`controllers.cascade.QuadrotorCascade`
around :class:`controllers.channel.AdrcChannel` (TD, LESO, PD law, AP-ADRC adaptation, RBF
network) or :class:`controllers.pid.PidChannel` channels, and the
:class:`controllers.mixer.Mixer` -- implement the same equations one sample, one channel
and one world at a time, written for reading; ``tests/controllers`` checks the kernel
against them sample by sample. Nothing in production builds them.
"""

from __future__ import annotations

import numpy as np

from controllers.cascade import QuadrotorCascade, SisoChannel
from controllers.channel import AdrcChannel
from controllers.config import ParameterSet
from controllers.pid import PidChannel
from controllers.settings import LandingConfig
from controllers.spec import CHANNEL_NAMES, CascadeSpec, ChannelSpec, cascade_spec
from controllers.vehicle import VehicleParams

__all__ = ["build_reference_controller", "reference_cascade"]


def _channel(spec: ChannelSpec, dt: float, name: str) -> SisoChannel:
    g = spec.gains
    if spec.is_pid:
        return PidChannel(
            dt=dt,
            kp=g.kp,
            ki=g.ki,
            kd=g.kd,
            derivative_tau=g.derivative_tau,
            u_min=g.u_min,
            u_max=g.u_max,
            name=name,
        )
    return AdrcChannel(g, dt=dt, adaptation=spec.adaptation, network=spec.network, name=name)


def reference_cascade(spec: CascadeSpec, dt: float) -> QuadrotorCascade:
    """The scalar :class:`QuadrotorCascade` of ``spec`` at attitude sample time ``dt`` (s)."""
    spec.check(dt)
    channels = {
        name: _channel(channel, spec.channel_dt(name, dt), name)
        for name, channel in zip(CHANNEL_NAMES, spec.channels, strict=True)
    }
    return QuadrotorCascade(
        params=spec.params,
        dt=dt,
        position={n: channels[n] for n in CHANNEL_NAMES[:3]},
        attitude={n: channels[n] for n in CHANNEL_NAMES[3:]},
        thrust_min=spec.thrust_min,
        thrust_max=spec.thrust_max,
        max_tilt=spec.max_tilt,
        min_vertical_accel=spec.min_vertical_accel,
        position_decimation=spec.position_decimation,
        takeoff=spec.takeoff,
        on_ground=spec.on_ground,
        landing=spec.landing,
        landing_offset=spec.landing_offset,
    )


def build_reference_controller(
    name: str,
    *,
    params: VehicleParams,
    parameter_set: ParameterSet,
    dt: float,
    thrust_min: float,
    thrust_max: float,
    rng: np.random.Generator | None = None,
    on_ground: bool = False,
    landing: LandingConfig | None = None,
    landing_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> QuadrotorCascade:
    """The scalar reference of ``controllers.registry.build_controller`` with the same
    arguments (``controllers.spec.cascade_spec`` for their meaning)."""
    spec = cascade_spec(
        name,
        params=params,
        parameter_set=parameter_set,
        thrust_min=thrust_min,
        thrust_max=thrust_max,
        rng=rng,
        on_ground=on_ground,
        landing=landing,
        landing_offset=landing_offset,
    )
    return reference_cascade(spec, dt)
