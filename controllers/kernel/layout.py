"""Where everything sits in the kernel's arrays, defined once.

The kernel works on four arrays with a leading world axis of length N:

``P`` (N, n_params) float64
    Per-world parameters, written once by ``controllers.kernel.pack``: the vehicle
    (``P_MASS`` ..), the cascade limits, the take-off ground phase and slope pivot, then
    six channel blocks of ``PC_SIZE`` (``P_CHANNELS + c * PC_SIZE + PC_*``, channels x, y,
    z, roll, pitch, yaw), then three network blocks (roll, pitch, yaw) of
    :func:`network_params` floats: the initial weights and the leakage pull.
``S`` (N, n_state) float64
    Per-world state: the cascade's (``S_*``), six channel blocks of ``SC_SIZE``
    (``S_CHANNELS + c * SC_SIZE + SC_*``, ADRC and PID signals share the block), then three
    network blocks of :func:`network_state` floats.
``F`` (N, n_flags) int64
    Per-world switches: position decimation, on-deck start, network size, pivot take-off
    and its mixer, per-channel kind (PID or ADRC), TD, observer form, adaptation and
    network on/off
    (``F_CHANNELS + c * FC_SIZE + FC_*``), then from ``F_INTERNALS`` the ``S`` offset of
    every column of the internals buffer (-1: NaN, a signal this world does not have).
``meas`` (N, 15) and ``ref`` (N, 12) float64
    The packed measurement and reference, columns ``M_*`` and ``R_*``.

Networks are H hidden units wide (equal across a batch); their blocks are 8 H (``P``) and
5 H + 5 (``S``) floats. The constants are plain module-level ints, so the compiled code
reads them as compile-time constants.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "ADRC_SIGNALS",
    "MEASUREMENT_WIDTH",
    "OWN_SIGNALS",
    "PID_SIGNALS",
    "REFERENCE_WIDTH",
    "Layout",
]

# ---- packed measurement (N, 15) and reference (N, 12) ----
M_POSITION = 0  # (3,) m, world frame
M_VELOCITY = 3  # (3,) m/s
M_EULER = 6  # (3,) rad, roll, pitch, yaw (Z-Y-X)
M_EULER_RATES = 9  # (3,) rad/s
M_BODY_RATES = 12  # (3,) rad/s, body frame (not used by the law)
MEASUREMENT_WIDTH = 15
R_POSITION = 0  # (3,) m
R_YAW = 3  # rad
R_VELOCITY = 4  # (3,) m/s
R_YAW_RATE = 7  # rad/s
R_ACCELERATION = 8  # (3,) m/s^2
R_YAW_ACCEL = 11  # rad/s^2
REFERENCE_WIDTH = 12

# ---- P: per-world parameters ----
P_MASS = 0  # kg (nominal)
P_GRAVITY = 1  # m/s^2
P_INERTIA = 2  # (3,) p1, p2, p3, kg m^2
P_ALLOCATION = 5  # (16,) A, row-major: rotor thrusts -> [F, tau_x, tau_y, tau_z]
P_MIXER = 21  # (16,) A^-1, row-major
P_THRUST_MIN = 37  # N per rotor
P_THRUST_MAX = 38  # N per rotor
P_IDLE_THRUST = 39  # N per rotor while IDLE, max(thrust_min, 0)
P_TAN_TILT = 40  # tan(max_tilt)
P_COS_TILT = 41  # cos(max_tilt)
P_MIN_VERTICAL = 42  # m/s^2
P_DT_POSITION = 43  # s, position-loop sample time dt * position_decimation
P_CLEARANCE = 44  # m
P_SPOOL_THRESHOLD = 45  # m
P_HOLD_BANDWIDTH = 46  # rad/s
P_HOLD_TIME = 47  # s
P_RETURN_BANDWIDTH = 48  # rad/s
# slope pivot (takeoff.mode pivot, controllers.takeoff): the TakeoffConfig fields of the name
P_DT = 49  # s, attitude sample time
P_WEIGHT = 50  # N, nominal m g
P_PIVOT_RATE = 51  # rad/s
P_PIVOT_MIN_TIME = 52  # s
P_PIVOT_LEAD = 53  # rad
P_PIVOT_COLLECTIVE = 54  # fraction of the weight
P_PIVOT_FRICTION = 55
P_PIVOT_HOLD = 56  # fraction of the weight
P_LEVEL_TOLERANCE = 57  # rad
P_PIVOT_SETTLE = 58  # s
P_PIVOT_TIMEOUT = 59  # s
P_SLIP_LIMIT = 60  # m
P_SLIP_GAIN = 61  # dt / (slip_filter + dt), the pose filter's gain
P_MAX_SLOPE = 62  # rad
P_HEAVE_RISE_LIMIT = 63  # m/s
P_HEAVE_WAIT = 64  # s
P_ABORT_TIME = 65  # s
P_FOOT = 66  # (3,) foot span, depth, radius, m
# landing (controllers.landing.LandingConfig fields of the name)
P_LAND_START = 69  # s
P_LAND_OFFSET = 70  # (3,) m, the reference relative to the deck centre
P_APPROACH_HEIGHT = 73  # m
P_APPROACH_TIME = 74  # s
P_LAND_HOLD = 75  # s, hold_time
P_DESCENT_SPEED = 76  # m/s
P_DESCENT_RAMP = 77  # s
P_QUIET_RATE = 78  # m/s
P_LAND_WAIT = 79  # s, wait_max
P_PUSH_DEPTH = 80  # m
P_CONTACT_ERROR = 81  # m
P_CONTACT_RATE = 82  # m/s
P_SETTLE_TIME = 83  # s
P_DECK_GAIN = 84  # dt / (deck_filter + dt), the deck filter's gain
P_REST_HEIGHT = 85  # m
P_SETTLE_START = 86  # fraction of the touchdown collective
P_CONTACT_BAND = 87  # m
P_PIVOT_MARGIN = 88  # multiple of the least collective that turns the vehicle on its feet
P_SLIP_YIELD = 89  # m: the slide from which the collective cap shrinks
P_PAIR_TILT = 90  # rad: resting tilt along the uphill feet's line below which both pivot
P_LIFTOFF_LEAN = 91  # rad: sliding this near level lifts off at once
P_BREAKOUT_TIME = 92  # s: the pivot's collective cap rises from zero over this long
P_CHANNELS = 93
(
    PC_DT,  # s, the channel's sample time
    PC_KP0,  # designed Kp, 1/s^2 (PID: unused)
    PC_KD0,  # designed Kd, 1/s
    PC_B0,
    PC_L1,  # LESO gains (controllers.leso.observer_gains)
    PC_L2,
    PC_L3,
    PC_HALF_T2,  # dt^2 / 2
    PC_B0_T,  # b0 dt
    PC_B0_HALF_T2,  # b0 dt^2 / 2
    PC_R,  # TD speed factor
    PC_H0,  # TD filter factor, s
    PC_U_MIN,  # output limits (ADRC and PID)
    PC_U_MAX,
    PC_GAMMA_P_KP0,  # AP-ADRC: gamma_p Kp0
    PC_GAMMA_D_KD0,  # gamma_d Kd0
    PC_SIGMA_P,
    PC_SIGMA_D,
    PC_KP_MIN,
    PC_KP_MAX,
    PC_KD_MIN,
    PC_KD_MAX,
    PC_DEADZONE1,  # e_deadzone
    PC_DEADZONE2,  # wn e_deadzone
    PC_SCALE1,  # e_scale
    PC_SCALE2,  # wn e_scale
    PC_NET_SCALE,  # RBF: output scale S
    PC_NET_RATE,  # learning_rate dt sign(b0)
    PC_NET_LEARNING_RATE,
    PC_NET_BOUND,  # weight bound B
    PC_NET_DECAY,  # 1 - learning_rate dt leakage
    PC_NET_LEAKAGE,
    PC_NET_INV_SCALE,  # (3,) 1 / input_scale
    _PC_NET_INV_SCALE_2,
    _PC_NET_INV_SCALE_3,
    PC_PID_KP,  # PID gains and derivative-filter pole
    PC_PID_KI,
    PC_PID_KD,
    PC_PID_POLE,
    PC_SIZE,
) = range(40)
P_NETWORKS = P_CHANNELS + 6 * PC_SIZE

# ---- S: per-world state ----
(
    S_PHASE,  # phase (TakeoffPhase 0-5, LandingPhase 6-9; "phase")
    S_SPOOL_HEIGHT,  # m
    S_HELD_ROLL,  # rad, attitude at spool-up
    S_HELD_PITCH,
    S_BLEND,  # SPOOLED attitude blend in [0, 1]
    S_OFFSET,  # (4,) take-over offset: x o0, x v0, y o0, y v0
    _S_OFFSET_2,
    _S_OFFSET_3,
    _S_OFFSET_4,
    S_OFFSET_TIME,  # s since take-over
    S_STEP,  # attitude samples since reset (an integer)
    S_H,  # (3,) virtual acceleration Hx, Hy, Hz, m/s^2
    _S_H_2,
    _S_H_3,
    S_YAW,  # rad, unwrapped measured yaw
    S_THRUST,  # N, internal "thrust"
    S_ROLL_TARGET,  # rad
    S_PITCH_TARGET,  # rad
    # slope pivot (controllers.cascade.QuadrotorCascade's _pose, _rest_*, _pivot_*, ...)
    S_POSE,  # (6,) filtered x, y, z, roll, pitch, unwrapped yaw
    _S_POSE_2,
    _S_POSE_3,
    _S_POSE_4,
    _S_POSE_5,
    _S_POSE_6,
    S_POSE_SET,  # 1.0 once S_POSE holds a sample (0.0: "empty", after reset)
    S_REST,  # (6,) resting pose: x, y, z, roll, pitch, yaw
    _S_REST_2,
    _S_REST_3,
    _S_REST_4,
    _S_REST_5,
    _S_REST_6,
    S_PIVOT_FEET,  # (4,) mask of the pivot feet (controllers.kernel.takeoff)
    _S_PIVOT_FEET_2,
    _S_PIVOT_FEET_3,
    _S_PIVOT_FEET_4,
    S_PIVOT_DURATION,  # s, ramp length
    S_PIVOT_SLOPE,  # rad, resting tilt
    S_PIVOT_NORMAL,  # (2,) body-plane direction the pivot tips towards (pivot_normal)
    _S_PIVOT_NORMAL_2,
    S_PIVOT_PAIR,  # 1.0 when the pivot feet are a pair
    S_PIVOT_LEVERS,  # (2,) (a, L) of pivot_levers, m
    _S_PIVOT_LEVERS_2,
    S_RAMP,  # (4,) ramp start roll, pitch and end roll, pitch, rad
    _S_RAMP_2,
    _S_RAMP_3,
    _S_RAMP_4,
    S_PIVOT_TIME,  # s since the ramp began (inf: refused, nothing to set down)
    S_LEVEL_HELD,  # s
    S_SLIP,  # m, filtered foot slide
    # landing (QuadrotorCascade's _land_time, _deck_rate, _deck_accel, _touchdown_thrust)
    S_LAND_TIME,  # s, start of the current landing phase
    S_DECK_RATE,  # m/s, filtered deck vertical rate
    S_DECK_ACCEL,  # m/s^2, filtered deck vertical acceleration
    S_TOUCHDOWN_THRUST,  # N, collective demand at touchdown
    S_CHANNELS,
) = range(54)
(
    SC_V1,
    SC_V2,
    SC_Z1,
    SC_Z2,
    SC_Z3,
    SC_KP,
    SC_KD,
    SC_U,  # channel output (ADRC and PID)
    SC_U_APPLIED,  # control really applied (ADRC: to the LESO; PID: anti-windup)
    SC_U_ROBUST,
    SC_W_NORM,
    SC_YDOT0,  # rate at reset, for the LESO's first sample
    SC_FIRST,  # 1.0 until the first update after reset
    SC_Y_PREV,  # PID
    SC_INTEGRAL,
    SC_DERIVATIVE,  # filtered -ydot
    SC_ERROR,
    SC_DEMAND,
    SC_PENDING,  # integral increment not yet committed
    SC_KD_DERIVATIVE,  # kd * derivative (internal "derivative")
    SC_SIZE,
) = range(21)
S_NETWORKS = S_CHANNELS + 6 * SC_SIZE

# ---- F: per-world switches (flags) ----
F_DECIMATION = 0
F_ON_GROUND = 1
F_HIDDEN = 2
F_PIVOT = 3  # takeoff.mode pivot
F_AIRMODE = 4  # takeoff.pivot_mixer airmode
F_LANDING = 5  # a landing is configured (controllers.landing)
F_CHANNELS = 6
FC_PID, FC_TD, FC_ZOH, FC_ADAPTIVE, FC_NETWORK, FC_SIZE = range(6)
F_INTERNALS = F_CHANNELS + 6 * FC_SIZE

IDLE, SPOOLED, FLYING, PIVOT, ABORTED_SLID, ABORTED_CANNOT_LEVEL = 0.0, 1.0, 2.0, 3.0, 4.0, 5.0
"""Take-off phases as stored in ``S_PHASE`` (``controllers.takeoff.TakeoffPhase``)."""
APPROACH, DESCENT, TOUCHDOWN, LANDED = 6.0, 7.0, 8.0, 9.0
"""Landing phases as stored in ``S_PHASE`` (``controllers.landing.LandingPhase``)."""

ADRC_SIGNALS = {
    "v1": SC_V1,
    "v2": SC_V2,
    "z1": SC_Z1,
    "z2": SC_Z2,
    "z3": SC_Z3,
    "kp": SC_KP,
    "kd": SC_KD,
    "u": SC_U,
    "u_applied": SC_U_APPLIED,
    "u_robust": SC_U_ROBUST,
    "w_norm": SC_W_NORM,
}
"""ADRC channel signal -> offset in its ``S`` block."""
PID_SIGNALS = {
    "error": SC_ERROR,
    "integral": SC_INTEGRAL,
    "derivative": SC_KD_DERIVATIVE,
    "u": SC_U,
}
"""PID channel signal -> offset in its ``S`` block."""
OWN_SIGNALS = {
    "thrust": S_THRUST,
    "roll_target": S_ROLL_TARGET,
    "pitch_target": S_PITCH_TARGET,
    "phase": S_PHASE,
}
"""Cascade signal -> ``S`` offset."""


def network_params(hidden: int) -> int:
    """Floats of one network's ``P`` block: initial weights (4 H) and pull (4 H)."""
    return 8 * hidden


def network_state(hidden: int) -> int:
    """Floats of one network's ``S`` block: weights (4 H), x (3), h (H), t, primed."""
    return 5 * hidden + 5


@dataclass(frozen=True)
class Layout:
    """Array sizes for networks of ``hidden`` units and ``n_internals`` internals."""

    hidden: int
    n_internals: int

    @property
    def n_params(self) -> int:
        """Columns of ``P``."""
        return P_NETWORKS + 3 * network_params(self.hidden)

    @property
    def n_state(self) -> int:
        """Columns of ``S``."""
        return S_NETWORKS + 3 * network_state(self.hidden)

    @property
    def n_flags(self) -> int:
        """Columns of ``F``."""
        return F_INTERNALS + self.n_internals

    def channel_param(self, channel: int, field: int) -> int:
        """``P`` column of ``field`` (``PC_*``) of channel ``channel`` (0 x .. 5 yaw)."""
        return P_CHANNELS + channel * PC_SIZE + field

    def channel_state(self, channel: int, field: int) -> int:
        """``S`` column of ``field`` (``SC_*``) of channel ``channel``."""
        return S_CHANNELS + channel * SC_SIZE + field

    def channel_flag(self, channel: int, field: int) -> int:
        """``F`` column of ``field`` (``FC_*``) of channel ``channel``."""
        return F_CHANNELS + channel * FC_SIZE + field

    def network_param(self, k: int) -> int:
        """First ``P`` column of attitude network ``k`` (0 roll, 1 pitch, 2 yaw)."""
        return P_NETWORKS + k * network_params(self.hidden)

    def network_state(self, k: int) -> int:
        """First ``S`` column of attitude network ``k``."""
        return S_NETWORKS + k * network_state(self.hidden)
