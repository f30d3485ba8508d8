"""The quadrotor cascade of Qiao et al. 2022, Fig. 2, around six SISO channels.

**Reference implementation.** QuadrotorCascade here is the slow, readable scalar form the
compiled kernel (``controllers.kernel``, what production runs) is tested against
(``controllers.reference``).

One :meth:`QuadrotorCascade.update` does, in this order:

1. **Position loops** (every ``position_decimation`` calls): channels ``x, y, z`` track the
   reference position from the measured one and return virtual accelerations ``u`` (m/s^2,
   world frame; plant ``y'' = f + b0 u``). ``Hx = u_x``, ``Hy = u_y``, ``Hz = u_z + g``.
2. **Attitude targets** (Eqs. 10-12, ``controllers.targets``): roll and pitch targets and
   collective ``H1`` from ``H`` and the measured yaw; thrust ``F = m H1``.
3. **Attitude loops**: channels ``roll, pitch, yaw`` track (phi_d, theta_d, psi_d) from
   the measured Euler angles and return angular accelerations (rad/s^2).
4. **Torques**: ``tau = diag(p1, p2, p3) u``. This is Eq. 9 with the small-angle
   simplification that Euler-angle accelerations equal body angular accelerations (the
   Euler-rate to body-rate map is the identity at phi = theta = 0); the neglected terms
   (gyroscopic products, the rate map away from level) are left to the observers as part
   of the total disturbance.
5. **Mixer** (``controllers.mixer``) to rotor forces, saturating with its priority order.

**Feeding back what was applied.** The observers must see the control actually applied
(docs/paper.md, section 2). After the mixer the achieved wrench ``A @ forces`` is computed and

* ``roll, pitch, yaw`` get ``apply(tau_achieved_i / p_i)``, exact;
* ``z`` gets the vertical acceleration the achieved thrust gives at the measured attitude,
  ``F_achieved cos(phi) cos(theta) / m - g``. It equals ``u_z`` whenever nothing saturated
  and the vertical floor and tilt compensation bound of ``controllers.targets`` were inactive;
* ``x, y`` get the horizontal acceleration the achieved thrust gives along the measured
  body z axis, ``F_achieved (R e3)_{x,y} / m`` (Eq. 4). Feeding the demand instead would
  make the attitude loop's lag look like a disturbance that depends on ``u`` itself: the
  observer's ``z3`` then cancels part of the command and the saturated loop limit-cycles
  (measured on a take-off through a crosswind gust).

**Yaw wrap.** The cascade keeps a continuous (unwrapped) copy of the measured yaw, so a
measurement jumping from +pi to -pi is no step for the yaw observer, and feeds the yaw
channel the reference ``psi_u + wrap(psi_d - psi_u)``: the yaw error seen by the channel
is always in (-pi, pi], i.e. the vehicle turns the short way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Protocol, TypeVar

import numpy as np

from controllers.interface import Measurement, Reference
from controllers.landing import (
    LandingConfig,
    LandingPhase,
    approach_blend,
    descent_profile,
    descent_ready,
    in_contact,
    touchdown_lead,
)
from controllers.mixer import Mixer
from controllers.names import ATTITUDE_CHANNELS, POSITION_CHANNELS
from controllers.takeoff import (
    TakeoffConfig,
    TakeoffPhase,
    breakout_ramp,
    foot_slip,
    leashed,
    pivot_collective_cap,
    pivot_duration,
    pivot_feet,
    pivot_level,
    pivot_levers,
    pivot_moment_collective,
    pivot_normal,
    pivot_reference,
    pivot_rotation,
    pivot_step,
    pivot_torques,
    setdown_fade,
    slip_governor,
    slip_relief,
    slope_angle,
)
from controllers.targets import attitude_targets
from controllers.vehicle import VehicleParams

__all__ = [
    "ATTITUDE_CHANNELS",
    "POSITION_CHANNELS",
    "QuadrotorCascade",
    "SisoChannel",
    "check_cascade",
    "rebased_offset",
    "takeover_offset",
]

_PIVOT_LAW = (
    TakeoffPhase.PIVOT,
    TakeoffPhase.ABORTED_SLID,
    TakeoffPhase.ABORTED_CANNOT_LEVEL,
)
"""Phases flown by ``QuadrotorCascade._pivot_update`` (the slope pivot and its set-down)."""
_LANDING_FLIGHT = (LandingPhase.APPROACH, LandingPhase.DESCENT)
"""Landing phases flown by the flight cascade on the landing reference."""
_LANDING_GROUND = (LandingPhase.TOUCHDOWN, LandingPhase.LANDED)
"""Landing phases flown by ``QuadrotorCascade._settle``."""


class SisoChannel(Protocol):
    """One single-input single-output loop (``AdrcChannel`` or ``PidChannel``).

    Per sample the cascade calls :meth:`update` then :meth:`apply`; :meth:`internals` may
    be read after that.
    """

    dt: float
    """Sample time, s."""
    internal_names: tuple[str, ...]

    def reset(self, y0: float, reference0: float, ydot0: float = 0.0) -> None:
        """Return to the initial state with output ``y0`` (rate ``ydot0``) and reference
        ``reference0``."""
        ...

    def update(
        self,
        reference: float,
        y: float,
        reference_rate: float = 0.0,
        reference_accel: float = 0.0,
    ) -> float:
        """Control ``u`` for this sample (plant ``y'' = f + b0 u``); ``reference_rate`` and
        ``reference_accel`` are the reference's derivatives (feed-forward where used)."""
        ...

    def apply(self, u_applied: float) -> None:
        """The ``u`` really applied after downstream saturation."""
        ...

    def internals(self) -> np.ndarray:
        """Current values of :attr:`internal_names`."""
        ...


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to (-pi, pi], rad."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


Offset = TypeVar("Offset", float, np.ndarray)


def rebased_offset(
    o0: Offset, v0: Offset, t: Offset, bandwidth: float
) -> tuple[Offset, Offset, Offset]:
    """Offset, rate and acceleration (m, m/s, m/s^2) at ``t`` s after ``o(0) = o0``,
    ``o'(0) = v0``.

    The critically damped decay ``o'' = -2 w o' - w^2 o``, ``w = bandwidth`` (rad/s):
    ``o = (o0 + c t) exp(-w t)``, ``c = v0 + w o0``. Floats, or arrays (elementwise, the
    batched cascade).
    """
    w = bandwidth
    decay = np.exp(-w * t)  # numpy's exp for floats too: the batched cascade's, bit for bit
    if not isinstance(t, np.ndarray):
        decay = float(decay)
    c = v0 + w * o0
    o = o0 + c * t
    rate = c - w * o
    return o * decay, rate * decay, -w * (c + rate) * decay


def takeover_offset(
    o0: Offset, v0: Offset, t: Offset, takeoff: TakeoffConfig
) -> tuple[Offset, Offset, Offset]:
    """The x/y reference offset (m, m/s, m/s^2) ``t`` s after take-over from the drift
    ``o0``, ``v0`` (``controllers.takeoff``, ``FLYING``): :func:`rebased_offset` at
    ``takeoff.hold_bandwidth`` for ``takeoff.hold_time``, then re-based where it is and
    decaying at ``takeoff.return_bandwidth``. Floats or arrays (elementwise).
    """
    hold = takeoff.hold_time
    if not isinstance(t, np.ndarray):  # one world: only the stage it is in
        if t < hold:
            return rebased_offset(o0, v0, t, takeoff.hold_bandwidth)
        o_hold, v_hold, _ = rebased_offset(o0, v0, hold, takeoff.hold_bandwidth)
        return rebased_offset(o_hold, v_hold, t - hold, takeoff.return_bandwidth)
    early = rebased_offset(o0, v0, np.minimum(t, hold), takeoff.hold_bandwidth)
    o_hold, v_hold, _ = rebased_offset(o0, v0, np.full_like(t, hold), takeoff.hold_bandwidth)
    late = rebased_offset(o_hold, v_hold, np.maximum(t - hold, 0.0), takeoff.return_bandwidth)
    return tuple(np.where(t < hold, e, x) for e, x in zip(early, late, strict=True))


def check_cascade(
    *, dt: float, max_tilt: float, min_vertical_accel: float, position_decimation: int
) -> None:
    """Raise ``ValueError`` for a cascade setting outside its range (see
    :class:`QuadrotorCascade`)."""
    if not dt > 0.0:
        raise ValueError(f"dt must be > 0 s, got {dt}")
    if int(position_decimation) != position_decimation or position_decimation < 1:
        raise ValueError(f"position_decimation must be an integer >= 1, got {position_decimation}")
    if not 0.0 < max_tilt < 0.5 * math.pi:
        raise ValueError(f"max_tilt must lie in (0, pi/2) rad, got {max_tilt}")
    if not min_vertical_accel > 0.0:
        raise ValueError(f"min_vertical_accel must be > 0 m/s^2, got {min_vertical_accel}")


def _checked(channels: Mapping[str, SisoChannel], names: tuple[str, ...], kind: str) -> tuple:
    if set(channels) != set(names):
        raise ValueError(f"{kind} channels must be exactly {list(names)}, got {sorted(channels)}")
    return tuple(channels[n] for n in names)


class QuadrotorCascade:
    """Position loops, attitude targets, attitude loops and mixer (Qiao et al. 2022, Fig. 2).

    Implements :class:`controllers.interface.VehicleController`.

    Parameters
    ----------
    params:
        Nominal vehicle model (mass, inertia, geometry) the controller believes in.
    dt:
        Sample time of the attitude loops and of :meth:`update`, s.
    position:
        Channels ``"x", "y", "z"``; their ``u`` is in m/s^2. They run every
        ``position_decimation`` samples and must be built with sample time
        ``position_decimation * dt``.
    attitude:
        Channels ``"roll", "pitch", "yaw"``; their ``u`` is in rad/s^2.
    thrust_min, thrust_max:
        Per-rotor thrust limits, N (infinite: ideal actuator).
    max_tilt:
        Largest thrust tilt from vertical the targets may ask for, rad.
    min_vertical_accel:
        Floor on ``Hz``, m/s^2 (see ``controllers.targets``).
    position_decimation:
        Attitude samples per position sample, >= 1.
    takeoff:
        Ground-phase parameters (``controllers.takeoff``); used when ``on_ground``.
    on_ground:
        The vehicle starts resting on a deck (an autopilot's land detector says "landed"
        at arming): the cascade starts in the ``IDLE`` take-off phase instead of flying.
    landing:
        Landing on the deck (``controllers.landing``), or None: never lands.
    landing_offset:
        m, the reference's position relative to the deck's top-surface centre from
        ``landing.start`` on (``controllers.landing``, "What the controller knows").
    """

    def __init__(
        self,
        *,
        params: VehicleParams,
        dt: float,
        position: Mapping[str, SisoChannel],
        attitude: Mapping[str, SisoChannel],
        thrust_min: float,
        thrust_max: float,
        max_tilt: float,
        min_vertical_accel: float = 1.0,
        position_decimation: int = 1,
        takeoff: TakeoffConfig | None = None,
        on_ground: bool = False,
        landing: LandingConfig | None = None,
        landing_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        check_cascade(
            dt=dt,
            max_tilt=max_tilt,
            min_vertical_accel=min_vertical_accel,
            position_decimation=position_decimation,
        )
        self.dt = float(dt)
        self.params = params
        self.max_tilt = float(max_tilt)
        self.min_vertical_accel = float(min_vertical_accel)
        self.position_decimation = int(position_decimation)
        self.takeoff = takeoff or TakeoffConfig()
        self.on_ground = bool(on_ground)
        self.landing = landing
        self.landing_offset = tuple(float(v) for v in landing_offset)
        self.mixer = Mixer(params, thrust_min=thrust_min, thrust_max=thrust_max)
        self._x, self._y, self._z = _checked(position, POSITION_CHANNELS, "position")
        self._roll, self._pitch, self._yaw = _checked(attitude, ATTITUDE_CHANNELS, "attitude")
        self._channels = (self._x, self._y, self._z, self._roll, self._pitch, self._yaw)
        for name, ch in zip(POSITION_CHANNELS + ATTITUDE_CHANNELS, self._channels, strict=True):
            expected = self.dt * (self.position_decimation if name in POSITION_CHANNELS else 1)
            if not math.isclose(ch.dt, expected, rel_tol=1e-9):
                raise ValueError(
                    f"channel '{name}' has sample time {ch.dt} s but runs every {expected} s "
                    f"(dt = {self.dt} s, position_decimation = {self.position_decimation})"
                )
        self._inertia = tuple(float(p) for p in params.inertia)
        names = [
            f"{channel}.{signal}"
            for channel, ch in zip(
                POSITION_CHANNELS + ATTITUDE_CHANNELS, self._channels, strict=True
            )
            for signal in ch.internal_names
        ]
        self.internal_names: tuple[str, ...] = (
            *names,
            "thrust",
            "roll_target",
            "pitch_target",
            "phase",
        )
        """Channel signals prefixed by channel (``"x.z3"``), then the demanded collective
        thrust ``m H1`` before the mixer (N), the roll and pitch targets (rad) and the
        take-off or landing phase (``controllers.takeoff.TakeoffPhase``: 0 idle, 1 spooled,
        2 flying, 3-5 pivot; ``controllers.landing.LandingPhase``: 6-9)."""
        self._own = np.zeros(4)
        self._phase = TakeoffPhase.FLYING
        self._spool_height = 0.0
        self._held_attitude = (0.0, 0.0)
        self._blend = 0.0
        self._offset = ((0.0, 0.0), (0.0, 0.0))
        self._offset_time = 0.0
        self._step = 0
        self._h = (0.0, 0.0, params.gravity)
        self._yaw_unwrapped = 0.0
        # slope pivot (takeoff.mode "pivot"): resting pose, pivot feet, ramp and monitors
        self._rest_position = (0.0, 0.0, 0.0)
        self._rest_euler = (0.0, 0.0, 0.0)
        self._pivot_feet: tuple[tuple[float, float, float], ...] = ()
        self._pivot_levers = (0.0, 1.0)
        self._pivot_normal = (0.0, -1.0)
        self._pivot_duration = 0.0
        self._pivot_slope = 0.0
        self._ramp_start = (0.0, 0.0)
        self._ramp_end = (0.0, 0.0)
        self._pivot_time = 0.0
        self._level_held = 0.0
        self._slip = 0.0
        self._pose: tuple[float, ...] = ()
        """Filtered (x, y, z, roll, pitch, yaw) for the slip monitor; empty until the first
        sample on the deck."""
        # landing (controllers.landing): phase start time, filtered deck rate and
        # acceleration, the collective at touchdown
        self._land_time = 0.0
        self._deck_rate = 0.0
        self._deck_accel = 0.0
        self._touchdown_thrust = 0.0

    def reset(self, measurement: Measurement, reference: Reference) -> None:
        """Reset every channel from the initial measurement; roll/pitch references start level."""
        self._pose = ()
        self._reset(measurement, reference)

    def _reset(self, measurement: Measurement, reference: Reference) -> None:
        """:meth:`reset` but keeping the slip monitor's filtered pose (ground phase)."""
        pos = measurement.position.tolist()
        vel = measurement.velocity.tolist()
        roll, pitch, yaw = measurement.euler.tolist()
        droll, dpitch, dyaw = measurement.euler_rates.tolist()
        for ch, i in zip((self._x, self._y, self._z), range(3), strict=True):
            ch.reset(pos[i], float(reference.position[i]), vel[i])
        self._roll.reset(roll, 0.0, droll)
        self._pitch.reset(pitch, 0.0, dpitch)
        self._yaw_unwrapped = yaw
        self._yaw.reset(yaw, yaw + wrap_angle(reference.yaw - yaw), dyaw)
        self._own[:] = 0.0
        self._step = 0
        self._h = (0.0, 0.0, self.params.gravity)
        self._phase = TakeoffPhase.IDLE if self.on_ground else TakeoffPhase.FLYING
        self._own[3] = self._phase
        self._blend = 0.0
        self._offset = ((0.0, 0.0), (0.0, 0.0))
        self._offset_time = 0.0

    def _ground_phase(self, measurement: Measurement, reference: Reference) -> np.ndarray | None:
        """Advance the take-off state machine; return rotor forces while ``IDLE``, else None."""
        pos = measurement.position
        roll, pitch, _ = (float(a) for a in measurement.euler)
        idle = np.full(4, max(self.mixer.thrust_min, 0.0))
        if self._phase in (TakeoffPhase.ABORTED_SLID, TakeoffPhase.ABORTED_CANNOT_LEVEL):
            if self._pivot_time < self._pivot_duration + self.takeoff.abort_time:
                return None  # setting down: flown by _pivot_update
            aborted = self._phase  # latched: rotors idle, channels held at the measurement
            self._reset(measurement, reference)
            self._phase = aborted
            return idle
        if self._phase is TakeoffPhase.PIVOT:
            return None  # flown by _pivot_update
        if self._phase is TakeoffPhase.IDLE:
            if self.takeoff.mode == "pivot":
                self._filter_pose(measurement)
            height = self._pose[2] if self.takeoff.mode == "pivot" else float(pos[2])
            if float(reference.position[2]) - height <= self.takeoff.spool_threshold:
                self._reset(measurement, reference)
                return idle
            self._reset(measurement, reference)
            if self.takeoff.mode == "pivot":
                self._begin_pivot(measurement)
                return idle if self._phase is not TakeoffPhase.PIVOT else None
            self._phase = TakeoffPhase.SPOOLED
            self._spool_height = float(pos[2])
            self._held_attitude = (roll, pitch)
        climbed = float(pos[2]) - self._spool_height
        self._blend = min(max(climbed / self.takeoff.clearance, 0.0), 1.0)
        if self._blend >= 1.0:
            self._phase = TakeoffPhase.FLYING
        # SPOOLED: horizontal loops stay re-initialised (on the measured drift velocity, so
        # they take over knowing it); the attitude blends from the deck's to the targets'.
        # The drift (position and velocity off the reference) becomes the x/y reference
        # offset that returns to zero after take-over (``takeover_offset``).
        vel = measurement.velocity
        self._x.reset(float(pos[0]), float(reference.position[0]), float(vel[0]))
        self._y.reset(float(pos[1]), float(reference.position[1]), float(vel[1]))
        self._offset = tuple(
            (float(pos[i] - reference.position[i]), float(vel[i] - reference.velocity[i]))
            for i in range(2)
        )
        self._offset_time = 0.0
        return None

    def _filter_pose(self, measurement: Measurement) -> None:
        """First-order filter (``takeoff.slip_filter``) of position and attitude for the
        slip monitor: 2 mm position noise reads as 0.3 mm (``controllers.takeoff``). The
        yaw is unwrapped against the filtered one, so a vehicle resting at +-pi (noise
        wrapping its measured yaw) filters a continuous angle."""
        x, y, z = measurement.position.tolist()
        roll, pitch, yaw = measurement.euler.tolist()
        if not self._pose:
            self._pose = (x, y, z, roll, pitch, yaw)
            return
        yaw = self._pose[5] + wrap_angle(yaw - self._pose[5])
        pose = (x, y, z, roll, pitch, yaw)
        gain = self.dt / (self.takeoff.slip_filter + self.dt)
        self._pose = tuple(p + gain * (m - p) for p, m in zip(self._pose, pose, strict=True))

    def _begin_pivot(self, measurement: Measurement) -> None:
        """Enter ``PIVOT`` from rest (``controllers.takeoff``, "Slope pivot"): record the
        resting pose (the deck's attitude), the feet to pivot about and the ramp length;
        refuse a slope beyond ``max_slope`` (``ABORTED_CANNOT_LEVEL``)."""
        tk = self.takeoff
        self._filter_pose(measurement)  # the resting pose: filtered over the idle period
        roll, pitch, yaw = self._pose[3:]
        slope = slope_angle(roll, pitch)
        self._rest_position = self._pose[:3]
        self._rest_euler = (roll, pitch, yaw)
        self._pivot_feet = pivot_feet(roll, pitch, tk.foot, tk.pair_tilt)
        self._pivot_normal = pivot_normal(roll, pitch, self._pivot_feet)
        a = self.mixer.matrix
        rotors = tuple((-float(a[2, i]), float(a[1, i])) for i in range(4))
        self._pivot_levers = pivot_levers(self._pivot_normal, self._pivot_feet, rotors)
        self._pivot_duration = pivot_duration(slope, tk.pivot_rate, tk.pivot_min_time)
        self._pivot_slope = slope
        self._ramp_start = (roll, pitch)
        self._ramp_end = (0.0, 0.0)
        self._pivot_time = 0.0
        self._level_held = 0.0
        self._slip = 0.0
        weight = self.params.weight
        breakout = pivot_moment_collective(
            slope, 0.0, weight, *self._pivot_levers, tk.foot[1] + tk.foot[2]
        )
        held = pivot_collective_cap(slope, 0.0, weight, tk.pivot_friction, tk.pivot_hold)
        ok = slope <= tk.max_slope and breakout <= held  # else the feet could not hold it
        self._phase = TakeoffPhase.PIVOT if ok else TakeoffPhase.ABORTED_CANNOT_LEVEL
        if not ok:  # refused before any thrust: nothing to set down
            self._pivot_time = math.inf

    def _pivot_update(self, measurement: Measurement, reference: Reference) -> np.ndarray:
        """One ``PIVOT`` sample: rotor forces (4,), N.

        The roll/pitch channels track the minimum-jerk ramp from the deck's attitude to
        level (``pivot_reference``, with its rate and acceleration as feed-forward); the
        collective demand is ``pivot_collective`` of the weight, mixed with attitude
        priority (``pivot_mixer``), so the thrust goes to the lifting side and the vehicle
        turns about its uphill feet. The position channels stay re-initialised on the
        measurement. Then ``pivot_step`` decides: stay, lift off (``SPOOLED``) or abort.
        """
        tk = self.takeoff
        params = self.params
        pos = measurement.position.tolist()
        vel = measurement.velocity.tolist()
        roll, pitch, yaw_measured = measurement.euler.tolist()
        self._yaw_unwrapped += wrap_angle(yaw_measured - self._yaw_unwrapped)
        yaw = self._yaw_unwrapped
        for ch, i in zip((self._x, self._y, self._z), range(3), strict=True):
            ch.reset(pos[i], float(reference.position[i]), vel[i])
        pivoting = self._phase is TakeoffPhase.PIVOT
        roll_ref, roll_rate, roll_acc, pitch_ref, pitch_rate, pitch_acc = pivot_reference(
            self._ramp_start, self._ramp_end, self._pivot_time, self._pivot_duration
        )
        if pivoting:
            lead_roll = leashed(roll_ref, roll, tk.pivot_lead)
            lead_pitch = leashed(pitch_ref, pitch, tk.pivot_lead)
            if lead_roll != roll_ref:  # on the leash: no feed-forward of a ramp not followed
                roll_ref, roll_rate, roll_acc = lead_roll, 0.0, 0.0
            if lead_pitch != pitch_ref:
                pitch_ref, pitch_rate, pitch_acc = lead_pitch, 0.0, 0.0
        p1, p2, p3 = self._inertia
        yaw_ref = yaw + wrap_angle(reference.yaw - yaw)
        tau_x = p1 * self._roll.update(roll_ref, roll, roll_rate, roll_acc)
        tau_y = p2 * self._pitch.update(pitch_ref, pitch, pitch_rate, pitch_acc)
        tau_z = p3 * self._yaw.update(yaw_ref, yaw, reference.yaw_rate, reference.yaw_accel)
        n = self._pivot_normal
        pair = len(self._pivot_feet) == 2
        tau_x, tau_y, tau_z = pivot_torques(tau_x, tau_y, tau_z, n, pair)
        rotation = pivot_rotation(self._rest_euler, (roll, pitch, yaw_measured))
        cap = pivot_collective_cap(
            self._pivot_slope, rotation, params.weight, tk.pivot_friction, tk.pivot_hold
        )
        moment = pivot_moment_collective(
            self._pivot_slope,
            rotation,
            params.weight,
            *self._pivot_levers,
            tk.foot[1] + tk.foot[2],
        )
        cap = min(cap, tk.pivot_margin * moment)
        if pivoting:
            governor = slip_governor(self._slip, tk.slip_yield, tk.slip_limit)  # friction spent
            cap *= slip_relief(governor, self._pivot_slope, rotation)
            cap *= breakout_ramp(self._pivot_time, tk.breakout_time)
        else:
            cap *= setdown_fade(
                self._pivot_time, self._pivot_duration, rotation, self._pivot_slope, tk.abort_time
            )
        if tk.pivot_mixer == "airmode":
            demand = min(tk.pivot_collective * params.weight, cap)
            forces = self.mixer.mix_airmode(np.array([demand, tau_x, tau_y, tau_z]), cap)
        else:  # the flight mixer at the friction-limited collective
            forces = self.mixer.mix(np.array([cap, tau_x, tau_y, tau_z]))
        f_achieved, tx_achieved, ty_achieved, tz_achieved = self.mixer.allocate(forces).tolist()
        self._roll.apply(tx_achieved / p1)
        self._pitch.apply(ty_achieved / p2)
        self._yaw.apply(tz_achieved / p3)

        self._filter_pose(measurement)
        self._slip = foot_slip(
            self._rest_position,
            self._rest_euler,
            self._pose[:3],
            self._pose[3:],
            self._pivot_feet,
            tk.foot[2],
        )
        level = pivot_level(roll, pitch, n, pair, tk.level_tolerance)
        near_level = pivot_level(roll, pitch, n, pair, tk.liftoff_lean)
        self._level_held = self._level_held + self.dt if level else 0.0
        self._pivot_time += self.dt
        self._own[0] = f_achieved
        self._own[1] = roll_ref
        self._own[2] = pitch_ref
        if not pivoting:
            return forces
        phase = pivot_step(
            elapsed=self._pivot_time,
            duration=self._pivot_duration,
            level_held=self._level_held,
            slip=self._slip,
            vertical_velocity=vel[2],
            takeoff=tk,
            near_level=near_level,
        )
        if phase is TakeoffPhase.SPOOLED:
            # Lift-off: the altitude loop starts clean; the attitude loops keep running (their
            # observers hold the uphill feet's contact moment, which fades as the thrust
            # takes the weight); the attitude targets blend from level.
            self._z.reset(pos[2], float(reference.position[2]), vel[2])
            self._spool_height = pos[2]
            self._held_attitude = (0.0, 0.0)
            self._step = 0
        elif phase is not TakeoffPhase.PIVOT:  # abort: set down along the ramp reversed
            self._ramp_start = (roll_ref, pitch_ref)
            self._ramp_end = (self._rest_euler[0], self._rest_euler[1])
            self._pivot_time = 0.0
        self._phase = phase
        self._own[3] = phase
        return forces

    def _landing_phase(
        self, t: float, measurement: Measurement, reference: Reference
    ) -> Reference | np.ndarray | None:
        """Advance the landing (``controllers.landing``): the landing reference while
        ``APPROACH`` / ``DESCENT``, rotor forces (4,) N while ``TOUCHDOWN`` / ``LANDED``,
        None when not landing."""
        lc = self.landing
        if lc is None:
            return None
        if self._phase is TakeoffPhase.FLYING and t >= lc.start:
            self._phase = LandingPhase.APPROACH
            self._land_time = t
            self._deck_rate = float(reference.velocity[2])
            self._deck_accel = float(reference.acceleration[2])
        if self._phase in _LANDING_GROUND:
            return self._settle(t, measurement, reference)
        if self._phase not in _LANDING_FLIGHT:
            return None
        gain = self.dt / (lc.deck_filter + self.dt)
        self._deck_rate += gain * (float(reference.velocity[2]) - self._deck_rate)
        self._deck_accel += gain * (float(reference.acceleration[2]) - self._deck_accel)
        ox, oy, oz = self.landing_offset
        top = lc.rest_height + lc.approach_height
        elapsed = t - self._land_time
        if self._phase is LandingPhase.APPROACH:
            waited = elapsed - lc.approach_time - lc.hold_time
            lead = touchdown_lead(lc.approach_height, lc.descent_speed, lc.descent_ramp)
            quiet = descent_ready(self._deck_rate, self._deck_accel, lead, lc.quiet_rate)
            if waited >= 0.0 and (quiet or waited >= lc.wait_max):
                self._phase = LandingPhase.DESCENT
                self._land_time = t
                elapsed = 0.0
        if self._phase is LandingPhase.APPROACH:
            s, ds, dds = approach_blend(elapsed, lc.approach_time)
            d = (-ox * s, -oy * s, (top - oz) * s)
            dv = (-ox * ds, -oy * ds, (top - oz) * ds)
            da = (-ox * dds, -oy * dds, (top - oz) * dds)
        else:
            bottom = lc.rest_height - lc.push_depth
            h, rate, accel = descent_profile(
                elapsed, top, bottom, lc.descent_speed, lc.descent_ramp
            )
            d, dv, da = (-ox, -oy, h - oz), (0.0, 0.0, rate), (0.0, 0.0, accel)
        pos, vel, acc = (
            np.array([float(v[i]) + e[i] for i in range(3)])
            for v, e in (
                (reference.position, d),
                (reference.velocity, dv),
                (reference.acceleration, da),
            )
        )
        z = float(measurement.position[2])
        height = z - (float(reference.position[2]) - oz) - lc.rest_height
        if self._phase is LandingPhase.DESCENT and in_contact(
            height, z - float(pos[2]), float(measurement.velocity[2]) - self._deck_rate, lc
        ):
            self._phase = LandingPhase.TOUCHDOWN
            self._land_time = t
            self._touchdown_thrust = float(self._own[0])
            return self._settle(t, measurement, reference)
        self._own[3] = self._phase
        return Reference(
            pos,
            reference.yaw,
            velocity=vel,
            yaw_rate=reference.yaw_rate,
            acceleration=acc,
            yaw_accel=reference.yaw_accel,
        )

    def _settle(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """One ``TOUCHDOWN`` / ``LANDED`` sample: rotor forces (4,), N. Every channel is
        re-initialised on the measurement; no torque; the collective drops to
        ``settle_start`` of the touchdown demand and falls linearly to zero over
        ``settle_time``, then rotors idle (``LANDED``)."""
        lc = self.landing
        phase = self._phase
        self._reset(measurement, reference)
        self._phase = phase
        if phase is LandingPhase.TOUCHDOWN:
            elapsed = t - self._land_time
            kept = self._touchdown_thrust * lc.settle_start
            thrust = kept * max(0.0, 1.0 - elapsed / lc.settle_time)
            if elapsed >= lc.settle_time:
                self._phase = LandingPhase.LANDED
            forces = self.mixer.mix(np.array([thrust, 0.0, 0.0, 0.0]))
            self._own[0] = thrust
        else:
            forces = np.full(4, max(self.mixer.thrust_min, 0.0))
        self._own[3] = self._phase
        return forces

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Rotor forces (4,), N, rotor order 1..4, for time ``t`` (s; the law uses it only
        for the landing's timing, ``controllers.landing``)."""
        landing = self._landing_phase(t, measurement, reference)
        if isinstance(landing, np.ndarray):
            return landing
        if landing is not None:
            reference = landing
        elif self._phase is not TakeoffPhase.FLYING:
            idle = self._ground_phase(measurement, reference)
            self._own[3] = self._phase
            if idle is not None:
                return idle
            if self._phase in _PIVOT_LAW:  # PIVOT, or setting down after an abort
                return self._pivot_update(measurement, reference)
        params = self.params
        pos = measurement.position.tolist()
        roll, pitch, yaw_measured = measurement.euler.tolist()
        self._yaw_unwrapped += wrap_angle(yaw_measured - self._yaw_unwrapped)
        yaw = self._yaw_unwrapped

        run_position = self._step % self.position_decimation == 0
        self._step += 1
        if run_position:
            ref = reference.position.tolist()
            vel = reference.velocity.tolist()
            acc = reference.acceleration.tolist()
            for i in range(2):  # ground-phase drift, returned to the reference smoothly
                offset, rate, accel = takeover_offset(
                    *self._offset[i], self._offset_time, self.takeoff
                )
                ref[i] += offset
                vel[i] += rate
                acc[i] += accel
            self._offset_time += self.dt * self.position_decimation
            hx = self._x.update(ref[0], pos[0], vel[0], acc[0])
            hy = self._y.update(ref[1], pos[1], vel[1], acc[1])
            hz = self._z.update(ref[2], pos[2], vel[2], acc[2])
            hz += params.gravity
            self._h = (hx, hy, hz)
        target = attitude_targets(
            *self._h,
            yaw,
            roll,
            pitch,
            max_tilt=self.max_tilt,
            min_vertical_accel=self.min_vertical_accel,
        )
        thrust = params.mass * target.collective
        roll_ref, pitch_ref = target.roll, target.pitch
        if self._phase is TakeoffPhase.SPOOLED:
            held_roll, held_pitch = self._held_attitude
            roll_ref = held_roll + self._blend * (roll_ref - held_roll)
            pitch_ref = held_pitch + self._blend * (pitch_ref - held_pitch)

        p1, p2, p3 = self._inertia
        yaw_ref = yaw + wrap_angle(reference.yaw - yaw)
        tau_x = p1 * self._roll.update(roll_ref, roll)
        tau_y = p2 * self._pitch.update(pitch_ref, pitch)
        tau_z = p3 * self._yaw.update(yaw_ref, yaw, reference.yaw_rate, reference.yaw_accel)
        forces = self.mixer.mix(np.array([thrust, tau_x, tau_y, tau_z]))

        f_achieved, tx_achieved, ty_achieved, tz_achieved = self.mixer.allocate(forces).tolist()
        self._roll.apply(tx_achieved / p1)
        self._pitch.apply(ty_achieved / p2)
        self._yaw.apply(tz_achieved / p3)
        if run_position:
            # What the achieved thrust does along the MEASURED body z axis (R e3 of Eq. 4):
            # the attitude loop's lag is then part of the plant input the observers see,
            # not a u-dependent "disturbance" that would close a positive loop through z3.
            accel = f_achieved / params.mass
            cr, sr = math.cos(roll), math.sin(roll)
            cp, sp = math.cos(pitch), math.sin(pitch)
            cy, sy = math.cos(yaw), math.sin(yaw)
            self._x.apply(accel * (cy * sp * cr + sy * sr))
            self._y.apply(accel * (sy * sp * cr - cy * sr))
            self._z.apply(accel * cp * cr - params.gravity)

        self._own[0] = thrust
        self._own[1] = roll_ref
        self._own[2] = pitch_ref
        return forces

    def internals(self) -> np.ndarray:
        """Values of :attr:`internal_names`, shape (len(internal_names),)."""
        return np.concatenate([ch.internals() for ch in self._channels] + [self._own])
