"""The quadrotor cascade of Qiao et al. 2022, Fig. 2, compiled over a world axis.

:func:`step` advances every world one attitude sample, as
``controllers.cascade.QuadrotorCascade.update`` does for one: the take-off ground phase
(IDLE / SPOOLED / FLYING, ``controllers.takeoff``; in pivot mode PIVOT and the aborts,
``controllers.kernel.pivot``), the landing (APPROACH / DESCENT on the landing reference,
``controllers.kernel.landing``; TOUCHDOWN / LANDED, :func:`_settle`), the yaw unwrap, the
position loops every ``position_decimation`` samples with the two-stage take-over offset,
the attitude targets (Eqs. 10-12), the attitude loops, the torques of Eq. 9, the priority
mixer and the achieved-wrench feedback to the observers. :func:`reset` is
``QuadrotorCascade.reset``. Both finish by writing every world's internals (the columns
``F[w, F_INTERNALS:]`` name) into the internals buffer.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.kernel.blocks import attitude_targets, takeover_offset, wrap_angle
from controllers.kernel.channels import channel_apply, channel_reset, channel_update
from controllers.kernel.jit import kernel_inline, kernel_jit, kernel_jit_internal
from controllers.kernel.landing import landing_reference
from controllers.kernel.layout import (
    ABORTED_CANNOT_LEVEL,
    ABORTED_SLID,
    APPROACH,
    DESCENT,
    F_DECIMATION,
    F_INTERNALS,
    F_LANDING,
    F_ON_GROUND,
    F_PIVOT,
    FLYING,
    IDLE,
    LANDED,
    M_EULER,
    M_EULER_RATES,
    M_POSITION,
    M_VELOCITY,
    P_ABORT_TIME,
    P_CLEARANCE,
    P_COS_TILT,
    P_DT_POSITION,
    P_GRAVITY,
    P_HOLD_BANDWIDTH,
    P_HOLD_TIME,
    P_IDLE_THRUST,
    P_INERTIA,
    P_LAND_START,
    P_MASS,
    P_MIN_VERTICAL,
    P_RETURN_BANDWIDTH,
    P_SETTLE_START,
    P_SETTLE_TIME,
    P_SPOOL_THRESHOLD,
    P_TAN_TILT,
    PIVOT,
    R_ACCELERATION,
    R_POSITION,
    R_VELOCITY,
    R_YAW,
    R_YAW_ACCEL,
    R_YAW_RATE,
    REFERENCE_WIDTH,
    S_BLEND,
    S_DECK_ACCEL,
    S_DECK_RATE,
    S_H,
    S_HELD_PITCH,
    S_HELD_ROLL,
    S_LAND_TIME,
    S_OFFSET,
    S_OFFSET_TIME,
    S_PHASE,
    S_PITCH_TARGET,
    S_PIVOT_DURATION,
    S_PIVOT_TIME,
    S_POSE,
    S_POSE_SET,
    S_ROLL_TARGET,
    S_SPOOL_HEIGHT,
    S_STEP,
    S_THRUST,
    S_TOUCHDOWN_THRUST,
    S_YAW,
    SPOOLED,
    TOUCHDOWN,
)
from controllers.kernel.mixer import allocate, mix
from controllers.kernel.pivot import begin_pivot, filter_pose, pivot_update

__all__ = ["reset", "step"]

_IDLE, _PIVOT_LAW, _FLIGHT_LAW = 0, 1, 2
"""What flies a sample on the ground (:func:`_ground_phase`): rotors idle, the pivot law
(``controllers.kernel.pivot``), or the flight cascade (``SPOOLED``, ``FLYING``)."""


@kernel_jit_internal
def _reset_world(p: np.ndarray, s: np.ndarray, f: np.ndarray, m: np.ndarray, r: np.ndarray) -> None:
    """``QuadrotorCascade._reset``: every channel from the measurement ``m``, roll/pitch
    references level, the yaw reference the short way round; the slip monitor's filtered
    pose is kept (:func:`reset` clears it)."""
    for i in range(3):
        channel_reset(p, s, f, i, m[M_POSITION + i], r[R_POSITION + i], m[M_VELOCITY + i])
    channel_reset(p, s, f, 3, m[M_EULER], 0.0, m[M_EULER_RATES])
    channel_reset(p, s, f, 4, m[M_EULER + 1], 0.0, m[M_EULER_RATES + 1])
    yaw = m[M_EULER + 2]
    s[S_YAW] = yaw
    channel_reset(p, s, f, 5, yaw, yaw + wrap_angle(r[R_YAW] - yaw), m[M_EULER_RATES + 2])
    s[S_THRUST] = 0.0
    s[S_ROLL_TARGET] = 0.0
    s[S_PITCH_TARGET] = 0.0
    s[S_STEP] = 0.0
    s[S_H] = 0.0
    s[S_H + 1] = 0.0
    s[S_H + 2] = p[P_GRAVITY]
    s[S_PHASE] = IDLE if f[F_ON_GROUND] else FLYING
    s[S_BLEND] = 0.0
    for i in range(4):
        s[S_OFFSET + i] = 0.0
    s[S_OFFSET_TIME] = 0.0


@kernel_inline
def _spool(p: np.ndarray, s: np.ndarray, f: np.ndarray, m: np.ndarray, r: np.ndarray) -> int:
    """The IDLE sample (``QuadrotorCascade._ground_phase``): channels re-initialised, the
    pose filtered in pivot mode; at spool-up ``SPOOLED`` or, in pivot mode, the pivot
    begins. Returns :data:`_IDLE` (rotors idle), :data:`_PIVOT_LAW` or :data:`_FLIGHT_LAW`."""
    pivot = f[F_PIVOT] != 0
    if pivot:
        filter_pose(p, s, m)
    height = s[S_POSE + 2] if pivot else m[M_POSITION + 2]
    spools = r[R_POSITION + 2] - height > p[P_SPOOL_THRESHOLD]
    _reset_world(p, s, f, m, r)
    if not spools:
        return _IDLE
    if pivot:
        begin_pivot(p, s, m)
        return _PIVOT_LAW if s[S_PHASE] == PIVOT else _IDLE
    s[S_PHASE] = SPOOLED
    s[S_SPOOL_HEIGHT] = m[M_POSITION + 2]
    s[S_HELD_ROLL] = m[M_EULER]
    s[S_HELD_PITCH] = m[M_EULER + 1]
    return _FLIGHT_LAW


@kernel_jit_internal
def _ground_phase(p: np.ndarray, s: np.ndarray, f: np.ndarray, m: np.ndarray, r: np.ndarray) -> int:
    """Advance the take-off state machine (``QuadrotorCascade._ground_phase``); returns
    what flies this sample: :data:`_IDLE`, :data:`_PIVOT_LAW` (``PIVOT`` or the set-down
    after an abort) or :data:`_FLIGHT_LAW` (``SPOOLED``, ``FLYING``)."""
    phase = s[S_PHASE]
    if phase in (ABORTED_SLID, ABORTED_CANNOT_LEVEL):
        if s[S_PIVOT_TIME] < s[S_PIVOT_DURATION] + p[P_ABORT_TIME]:
            return _PIVOT_LAW  # setting down
        _reset_world(p, s, f, m, r)  # latched: rotors idle, channels held at the measurement
        s[S_PHASE] = phase
        return _IDLE
    if phase == PIVOT:
        return _PIVOT_LAW
    if phase == IDLE:
        law = _spool(p, s, f, m, r)
        if law != _FLIGHT_LAW:
            return law
    z = m[M_POSITION + 2]
    climbed = z - s[S_SPOOL_HEIGHT]
    blend = min(max(climbed / p[P_CLEARANCE], 0.0), 1.0)
    s[S_BLEND] = blend
    if blend >= 1.0:
        s[S_PHASE] = FLYING
    # Horizontal loops re-initialised on the measured drift, which becomes the x/y
    # reference offset that returns to zero after take-over.
    for i in range(2):
        x, v = m[M_POSITION + i], m[M_VELOCITY + i]
        channel_reset(p, s, f, i, x, r[R_POSITION + i], v)
        s[S_OFFSET + 2 * i] = x - r[R_POSITION + i]
        s[S_OFFSET + 2 * i + 1] = v - r[R_VELOCITY + i]
    s[S_OFFSET_TIME] = 0.0
    return _FLIGHT_LAW


@kernel_inline
def _position_loops(
    p: np.ndarray, s: np.ndarray, f: np.ndarray, m: np.ndarray, r: np.ndarray
) -> None:
    """x, y, z channels on the offset reference; stores H = (u_x, u_y, u_z + g)."""
    t = s[S_OFFSET_TIME]
    hold, w_hold, w_return = p[P_HOLD_TIME], p[P_HOLD_BANDWIDTH], p[P_RETURN_BANDWIDTH]
    for i in range(2):
        offset, rate, accel = takeover_offset(
            s[S_OFFSET + 2 * i], s[S_OFFSET + 2 * i + 1], t, hold, w_hold, w_return
        )
        s[S_H + i] = channel_update(
            p,
            s,
            f,
            i,
            r[R_POSITION + i] + offset,
            m[M_POSITION + i],
            r[R_VELOCITY + i] + rate,
            r[R_ACCELERATION + i] + accel,
        )
    s[S_OFFSET_TIME] = t + p[P_DT_POSITION]
    hz = channel_update(
        p, s, f, 2, r[R_POSITION + 2], m[M_POSITION + 2], r[R_VELOCITY + 2], r[R_ACCELERATION + 2]
    )
    s[S_H + 2] = hz + p[P_GRAVITY]


@kernel_jit_internal
def _settle(
    t: float,
    p: np.ndarray,
    s: np.ndarray,
    f: np.ndarray,
    m: np.ndarray,
    r: np.ndarray,
    forces: np.ndarray,
    wrench: np.ndarray,
) -> None:
    """One ``TOUCHDOWN`` / ``LANDED`` sample (``QuadrotorCascade._settle``): channels
    re-initialised, no torque, the collective ramped to zero, then rotors idle."""
    phase = s[S_PHASE]
    _reset_world(p, s, f, m, r)
    s[S_PHASE] = phase
    if phase == TOUCHDOWN:
        elapsed = t - s[S_LAND_TIME]
        kept = s[S_TOUCHDOWN_THRUST] * p[P_SETTLE_START]
        thrust = kept * max(0.0, 1.0 - elapsed / p[P_SETTLE_TIME])
        if elapsed >= p[P_SETTLE_TIME]:
            s[S_PHASE] = LANDED
        wrench[0] = thrust
        for i in range(1, 4):
            wrench[i] = 0.0
        mix(p, wrench, forces)
        s[S_THRUST] = thrust
    else:
        for i in range(4):
            forces[i] = p[P_IDLE_THRUST]


@kernel_jit_internal
def _landing_phase(
    t: float,
    p: np.ndarray,
    s: np.ndarray,
    f: np.ndarray,
    m: np.ndarray,
    r: np.ndarray,
    forces: np.ndarray,
    wrench: np.ndarray,
    land_ref: np.ndarray,
) -> int:
    """``QuadrotorCascade._landing_phase``: 0 not landing, 1 fly on ``land_ref``, 2 the
    settle wrote ``forces``."""
    if f[F_LANDING] == 0:
        return 0
    if s[S_PHASE] == FLYING and t >= p[P_LAND_START]:
        s[S_PHASE] = APPROACH
        s[S_LAND_TIME] = t
        s[S_DECK_RATE] = r[R_VELOCITY + 2]
        s[S_DECK_ACCEL] = r[R_ACCELERATION + 2]
    phase = s[S_PHASE]
    if phase in (TOUCHDOWN, LANDED):
        _settle(t, p, s, f, m, r, forces, wrench)
        return 2
    if phase not in (APPROACH, DESCENT):
        return 0
    landing_reference(t, p, s, m, r, land_ref)
    if s[S_PHASE] == TOUCHDOWN:
        _settle(t, p, s, f, m, r, forces, wrench)
        return 2
    return 1


@kernel_jit_internal
def _step_world(
    t: float,
    p: np.ndarray,
    s: np.ndarray,
    f: np.ndarray,
    m: np.ndarray,
    r: np.ndarray,
    forces: np.ndarray,
    wrench: np.ndarray,
    land_ref: np.ndarray,
) -> None:
    """``QuadrotorCascade.update`` of one world at time ``t``: rotor forces (4,) N into
    ``forces`` (``wrench``: (4,), ``land_ref``: (``REFERENCE_WIDTH``,) scratch)."""
    landing = _landing_phase(t, p, s, f, m, r, forces, wrench, land_ref)
    if landing == 2:
        return
    if landing == 1:
        r = land_ref
    elif s[S_PHASE] != FLYING:
        law = _ground_phase(p, s, f, m, r)
        if law == _IDLE:
            for i in range(4):
                forces[i] = p[P_IDLE_THRUST]
            return
        if law == _PIVOT_LAW:
            pivot_update(p, s, f, m, r, forces, wrench)
            return
    roll, pitch = m[M_EULER], m[M_EULER + 1]
    s[S_YAW] += wrap_angle(m[M_EULER + 2] - s[S_YAW])
    yaw = s[S_YAW]
    run_position = s[S_STEP] % f[F_DECIMATION] == 0.0
    s[S_STEP] += 1.0
    if run_position:
        _position_loops(p, s, f, m, r)
    roll_ref, pitch_ref, collective = attitude_targets(
        s[S_H],
        s[S_H + 1],
        s[S_H + 2],
        yaw,
        roll,
        pitch,
        p[P_TAN_TILT],
        p[P_COS_TILT],
        p[P_MIN_VERTICAL],
    )
    mass, gravity = p[P_MASS], p[P_GRAVITY]
    thrust = mass * collective
    if s[S_PHASE] == SPOOLED:
        held_roll, held_pitch, blend = s[S_HELD_ROLL], s[S_HELD_PITCH], s[S_BLEND]
        roll_ref = held_roll + blend * (roll_ref - held_roll)
        pitch_ref = held_pitch + blend * (pitch_ref - held_pitch)

    p1, p2, p3 = p[P_INERTIA], p[P_INERTIA + 1], p[P_INERTIA + 2]
    yaw_ref = yaw + wrap_angle(r[R_YAW] - yaw)
    wrench[0] = thrust
    wrench[1] = p1 * channel_update(p, s, f, 3, roll_ref, roll, 0.0, 0.0)
    wrench[2] = p2 * channel_update(p, s, f, 4, pitch_ref, pitch, 0.0, 0.0)
    wrench[3] = p3 * channel_update(p, s, f, 5, yaw_ref, yaw, r[R_YAW_RATE], r[R_YAW_ACCEL])
    mix(p, wrench, forces)

    # Achieved wrench back to the observers (controllers.cascade module docstring).
    allocate(p, forces, wrench)
    channel_apply(s, 3, wrench[1] / p1)
    channel_apply(s, 4, wrench[2] / p2)
    channel_apply(s, 5, wrench[3] / p3)
    if run_position:
        accel = wrench[0] / mass
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        cy, sy = math.cos(yaw), math.sin(yaw)
        channel_apply(s, 0, accel * (cy * sp * cr + sy * sr))
        channel_apply(s, 1, accel * (sy * sp * cr - cy * sr))
        channel_apply(s, 2, accel * cp * cr - gravity)
    s[S_THRUST] = thrust
    s[S_ROLL_TARGET] = roll_ref
    s[S_PITCH_TARGET] = pitch_ref


@kernel_inline
def _write_internals(s: np.ndarray, f: np.ndarray, out: np.ndarray) -> None:
    for k in range(out.shape[0]):
        column = f[F_INTERNALS + k]
        out[k] = s[column] if column >= 0 else np.nan


@kernel_jit
def reset(
    meas: np.ndarray,
    ref: np.ndarray,
    P: np.ndarray,
    S: np.ndarray,
    F: np.ndarray,
    internals_out: np.ndarray,
) -> None:
    """Reset every world from its measurement ``meas`` (N, 15) and reference ``ref``
    (N, 12); writes ``internals_out`` (N, K)."""
    for w in range(S.shape[0]):
        S[w, S_POSE_SET] = 0.0
        _reset_world(P[w], S[w], F[w], meas[w], ref[w])
        _write_internals(S[w], F[w], internals_out[w])


@kernel_jit
def step(
    t: float,
    meas: np.ndarray,
    ref: np.ndarray,
    P: np.ndarray,
    S: np.ndarray,
    F: np.ndarray,
    forces_out: np.ndarray,
    internals_out: np.ndarray,
) -> None:
    """One control sample of every world at time ``t`` (s; not used by the law): rotor
    forces (N, 4) into ``forces_out``, internals (N, K) into ``internals_out``."""
    wrench = np.empty(4)
    land_ref = np.empty(REFERENCE_WIDTH)
    for w in range(S.shape[0]):
        _step_world(t, P[w], S[w], F[w], meas[w], ref[w], forces_out[w], wrench, land_ref)
        _write_internals(S[w], F[w], internals_out[w])
