"""The slope pivot take-off (``takeoff.mode: pivot``) of one world, compiled.

``QuadrotorCascade._filter_pose``, ``_begin_pivot`` and ``_pivot_update``
(``controllers.cascade``; docs/slope_takeoff.md): on the deck the pose is low-pass
filtered for the slip monitor; at spool-up the resting pose, the pivot feet and the ramp
are recorded; in ``PIVOT`` the roll/pitch channels track the leashed minimum-jerk ramp to
level under the friction-limited collective with the attitude-priority mixer, and
:func:`controllers.kernel.takeoff.pivot_step` decides lift-off or abort; after an abort
the same law sets the vehicle down along the ramp reversed, the cap holding the raised
side (``setdown_fade``), then fading out.
"""

from __future__ import annotations

import numpy as np

from controllers.kernel.blocks import wrap_angle
from controllers.kernel.channels import channel_apply, channel_reset, channel_update
from controllers.kernel.jit import kernel_jit_internal
from controllers.kernel.layout import (
    ABORTED_CANNOT_LEVEL,
    F_AIRMODE,
    M_EULER,
    M_POSITION,
    M_VELOCITY,
    P_ABORT_TIME,
    P_ALLOCATION,
    P_BREAKOUT_TIME,
    P_DT,
    P_FOOT,
    P_HEAVE_RISE_LIMIT,
    P_HEAVE_WAIT,
    P_INERTIA,
    P_LEVEL_TOLERANCE,
    P_LIFTOFF_LEAN,
    P_MAX_SLOPE,
    P_PAIR_TILT,
    P_PIVOT_COLLECTIVE,
    P_PIVOT_FRICTION,
    P_PIVOT_HOLD,
    P_PIVOT_LEAD,
    P_PIVOT_MARGIN,
    P_PIVOT_MIN_TIME,
    P_PIVOT_RATE,
    P_PIVOT_SETTLE,
    P_PIVOT_TIMEOUT,
    P_SLIP_GAIN,
    P_SLIP_LIMIT,
    P_SLIP_YIELD,
    P_WEIGHT,
    PIVOT,
    R_POSITION,
    R_YAW,
    R_YAW_ACCEL,
    R_YAW_RATE,
    S_HELD_PITCH,
    S_HELD_ROLL,
    S_LEVEL_HELD,
    S_PHASE,
    S_PITCH_TARGET,
    S_PIVOT_DURATION,
    S_PIVOT_FEET,
    S_PIVOT_LEVERS,
    S_PIVOT_NORMAL,
    S_PIVOT_PAIR,
    S_PIVOT_SLOPE,
    S_PIVOT_TIME,
    S_POSE,
    S_POSE_SET,
    S_RAMP,
    S_REST,
    S_ROLL_TARGET,
    S_SLIP,
    S_SPOOL_HEIGHT,
    S_STEP,
    S_THRUST,
    S_YAW,
    SPOOLED,
)
from controllers.kernel.mixer import allocate, mix, mix_airmode
from controllers.kernel.takeoff import (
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

__all__ = ["begin_pivot", "filter_pose", "pivot_update"]


@kernel_jit_internal
def filter_pose(p: np.ndarray, s: np.ndarray, m: np.ndarray) -> None:
    """First-order filter (``slip_filter``) of position and attitude for the slip monitor,
    the yaw unwrapped against the filtered one (``QuadrotorCascade._filter_pose``); the
    first sample after a reset sets it."""
    if s[S_POSE_SET] == 0.0:
        for i in range(3):
            s[S_POSE + i] = m[M_POSITION + i]
            s[S_POSE + 3 + i] = m[M_EULER + i]
        s[S_POSE_SET] = 1.0
        return
    gain = p[P_SLIP_GAIN]
    yaw = s[S_POSE + 5] + wrap_angle(m[M_EULER + 2] - s[S_POSE + 5])
    pose = (m[M_POSITION], m[M_POSITION + 1], m[M_POSITION + 2], m[M_EULER], m[M_EULER + 1], yaw)
    for i in range(6):
        s[S_POSE + i] += gain * (pose[i] - s[S_POSE + i])


@kernel_jit_internal
def _tipping(s: np.ndarray) -> tuple:
    """The direction the pivot tips towards (:func:`pivot_normal`) and whether the
    vehicle pivots on a foot pair, as :func:`begin_pivot` recorded them."""
    return s[S_PIVOT_NORMAL], s[S_PIVOT_NORMAL + 1], s[S_PIVOT_PAIR] != 0.0


@kernel_jit_internal
def begin_pivot(p: np.ndarray, s: np.ndarray, m: np.ndarray) -> None:
    """Enter ``PIVOT`` from rest (``QuadrotorCascade._begin_pivot``): the resting pose, the
    pivot feet and the ramp; a slope beyond ``max_slope`` is refused
    (``ABORTED_CANNOT_LEVEL``, with nothing to set down)."""
    filter_pose(p, s, m)  # the resting pose: filtered over the idle period
    roll, pitch = s[S_POSE + 3], s[S_POSE + 4]
    slope = slope_angle(roll, pitch)
    for i in range(6):
        s[S_REST + i] = s[S_POSE + i]
    mask = s[S_PIVOT_FEET : S_PIVOT_FEET + 4]
    pivot_feet(roll, pitch, p[P_FOOT], p[P_FOOT + 1], p[P_PAIR_TILT], mask)
    nx, ny = pivot_normal(roll, pitch, mask)
    s[S_PIVOT_NORMAL], s[S_PIVOT_NORMAL + 1] = nx, ny
    s[S_PIVOT_PAIR] = 1.0 if mask.sum() == 2.0 else 0.0
    s[S_PIVOT_LEVERS], s[S_PIVOT_LEVERS + 1] = pivot_levers(
        nx, ny, mask, p[P_FOOT], p[P_ALLOCATION : P_ALLOCATION + 16]
    )
    s[S_PIVOT_DURATION] = pivot_duration(slope, p[P_PIVOT_RATE], p[P_PIVOT_MIN_TIME])
    s[S_PIVOT_SLOPE] = slope
    s[S_RAMP], s[S_RAMP + 1], s[S_RAMP + 2], s[S_RAMP + 3] = roll, pitch, 0.0, 0.0
    s[S_PIVOT_TIME] = 0.0
    s[S_LEVEL_HELD] = 0.0
    s[S_SLIP] = 0.0
    weight = p[P_WEIGHT]
    breakout = pivot_moment_collective(
        slope, 0.0, weight, s[S_PIVOT_LEVERS], s[S_PIVOT_LEVERS + 1], p[P_FOOT + 1] + p[P_FOOT + 2]
    )
    held = pivot_collective_cap(slope, 0.0, weight, p[P_PIVOT_FRICTION], p[P_PIVOT_HOLD])
    if slope <= p[P_MAX_SLOPE] and breakout <= held:  # else the feet could not hold it
        s[S_PHASE] = PIVOT
    else:
        s[S_PHASE] = ABORTED_CANNOT_LEVEL
        s[S_PIVOT_TIME] = np.inf


@kernel_jit_internal
def _pivot_torques(
    p: np.ndarray, s: np.ndarray, f: np.ndarray, m: np.ndarray, r: np.ndarray, wrench: np.ndarray
) -> tuple:
    """The attitude channels on the (leashed) ramp into ``wrench[1:4]``; returns the roll
    and pitch references."""
    roll, pitch = m[M_EULER], m[M_EULER + 1]
    ramp = pivot_reference(
        s[S_RAMP], s[S_RAMP + 1], s[S_RAMP + 2], s[S_RAMP + 3], s[S_PIVOT_TIME], s[S_PIVOT_DURATION]
    )
    roll_ref, roll_rate, roll_acc, pitch_ref, pitch_rate, pitch_acc = ramp
    if s[S_PHASE] == PIVOT:
        lead = p[P_PIVOT_LEAD]
        lead_roll = leashed(roll_ref, roll, lead)
        lead_pitch = leashed(pitch_ref, pitch, lead)
        if lead_roll != roll_ref:  # on the leash: no feed-forward of a ramp not followed
            roll_ref, roll_rate, roll_acc = lead_roll, 0.0, 0.0
        if lead_pitch != pitch_ref:
            pitch_ref, pitch_rate, pitch_acc = lead_pitch, 0.0, 0.0
    yaw = s[S_YAW]
    yaw_ref = yaw + wrap_angle(r[R_YAW] - yaw)
    wrench[1] = p[P_INERTIA] * channel_update(p, s, f, 3, roll_ref, roll, roll_rate, roll_acc)
    wrench[2] = p[P_INERTIA + 1] * channel_update(
        p, s, f, 4, pitch_ref, pitch, pitch_rate, pitch_acc
    )
    wrench[3] = p[P_INERTIA + 2] * channel_update(
        p, s, f, 5, yaw_ref, yaw, r[R_YAW_RATE], r[R_YAW_ACCEL]
    )
    nx, ny, pair = _tipping(s)
    wrench[1], wrench[2], wrench[3] = pivot_torques(wrench[1], wrench[2], wrench[3], nx, ny, pair)
    return roll_ref, pitch_ref


@kernel_jit_internal
def pivot_update(
    p: np.ndarray,
    s: np.ndarray,
    f: np.ndarray,
    m: np.ndarray,
    r: np.ndarray,
    forces: np.ndarray,
    wrench: np.ndarray,
) -> None:
    """One ``PIVOT`` (or set-down) sample (``QuadrotorCascade._pivot_update``): rotor
    forces (4,) N into ``forces``; then the slip monitor, the level timer and, in
    ``PIVOT``, :func:`pivot_step`: stay, lift off (``SPOOLED``) or abort."""
    roll, pitch, yaw_measured = m[M_EULER], m[M_EULER + 1], m[M_EULER + 2]
    s[S_YAW] += wrap_angle(yaw_measured - s[S_YAW])
    for i in range(3):
        channel_reset(p, s, f, i, m[M_POSITION + i], r[R_POSITION + i], m[M_VELOCITY + i])
    pivoting = s[S_PHASE] == PIVOT
    roll_ref, pitch_ref = _pivot_torques(p, s, f, m, r, wrench)
    weight = p[P_WEIGHT]
    rotation = pivot_rotation(s[S_REST : S_REST + 6], roll, pitch, yaw_measured)
    cap = pivot_collective_cap(
        s[S_PIVOT_SLOPE], rotation, weight, p[P_PIVOT_FRICTION], p[P_PIVOT_HOLD]
    )
    moment = pivot_moment_collective(
        s[S_PIVOT_SLOPE],
        rotation,
        weight,
        s[S_PIVOT_LEVERS],
        s[S_PIVOT_LEVERS + 1],
        p[P_FOOT + 1] + p[P_FOOT + 2],
    )
    cap = min(cap, p[P_PIVOT_MARGIN] * moment)
    if pivoting:
        governor = slip_governor(s[S_SLIP], p[P_SLIP_YIELD], p[P_SLIP_LIMIT])  # friction spent
        cap *= slip_relief(governor, s[S_PIVOT_SLOPE], rotation)
        cap *= breakout_ramp(s[S_PIVOT_TIME], p[P_BREAKOUT_TIME])
    else:
        cap *= setdown_fade(
            s[S_PIVOT_TIME], s[S_PIVOT_DURATION], rotation, s[S_PIVOT_SLOPE], p[P_ABORT_TIME]
        )
    if f[F_AIRMODE]:
        wrench[0] = min(p[P_PIVOT_COLLECTIVE] * weight, cap)
        mix_airmode(p, wrench, cap, forces)
    else:  # the flight mixer at the friction-limited collective
        wrench[0] = cap
        mix(p, wrench, forces)
    allocate(p, forces, wrench)
    channel_apply(s, 3, wrench[1] / p[P_INERTIA])
    channel_apply(s, 4, wrench[2] / p[P_INERTIA + 1])
    channel_apply(s, 5, wrench[3] / p[P_INERTIA + 2])

    filter_pose(p, s, m)
    rest, pose = s[S_REST : S_REST + 6], s[S_POSE : S_POSE + 6]
    feet = s[S_PIVOT_FEET : S_PIVOT_FEET + 4]
    s[S_SLIP] = foot_slip(rest, pose, feet, p[P_FOOT], p[P_FOOT + 1], p[P_FOOT + 2])
    tolerance = p[P_LEVEL_TOLERANCE]
    nx, ny, pair = _tipping(s)
    level = pivot_level(roll, pitch, nx, ny, pair, tolerance)
    near_level = pivot_level(roll, pitch, nx, ny, pair, p[P_LIFTOFF_LEAN])
    s[S_LEVEL_HELD] = s[S_LEVEL_HELD] + p[P_DT] if level else 0.0
    s[S_PIVOT_TIME] += p[P_DT]
    s[S_THRUST] = wrench[0]
    s[S_ROLL_TARGET] = roll_ref
    s[S_PITCH_TARGET] = pitch_ref
    if not pivoting:
        return
    phase = pivot_step(
        s[S_PIVOT_TIME],
        s[S_PIVOT_DURATION],
        s[S_LEVEL_HELD],
        s[S_SLIP],
        m[M_VELOCITY + 2],
        p[P_SLIP_LIMIT],
        p[P_PIVOT_SETTLE],
        p[P_HEAVE_RISE_LIMIT],
        p[P_HEAVE_WAIT],
        p[P_PIVOT_TIMEOUT],
        near_level,
        p[P_SLIP_YIELD],
    )
    if phase == SPOOLED:
        # Lift-off: the altitude loop starts clean; the attitude loops keep running (their
        # observers hold the uphill feet's contact moment); the targets blend from level.
        z = m[M_POSITION + 2]
        channel_reset(p, s, f, 2, z, r[R_POSITION + 2], m[M_VELOCITY + 2])
        s[S_SPOOL_HEIGHT] = z
        s[S_HELD_ROLL] = 0.0
        s[S_HELD_PITCH] = 0.0
        s[S_STEP] = 0.0
    elif phase != PIVOT:  # abort: set down along the ramp reversed
        s[S_RAMP], s[S_RAMP + 1] = roll_ref, pitch_ref
        s[S_RAMP + 2], s[S_RAMP + 3] = s[S_REST + 3], s[S_REST + 4]
        s[S_PIVOT_TIME] = 0.0
    s[S_PHASE] = phase
