"""The per-step physics arithmetic of N worlds, compiled once (numba ``@njit(cache=True)``).

Every function works on arrays with a leading world axis (N >= 1) read from, or written
into, the MuJoCo state of a :class:`quadsim.sim.plant.Plant` (one ``MjData`` or a
``mujoco.batch.Batch``): the single run is the case N = 1 of the same code.

* :func:`measure`: the vehicle state as the controller contract's packed (N, 15) rows,
  position, velocity, Z-Y-X Euler angles (Qiao et al. 2022, Eq. 1), their rates
  ``W(phi, theta) omega`` and the body rates;
* the deck joints' state and the feed-forward ``M_deck qdd_deck`` (:func:`act`);
* :func:`contact_forces`: deck and floor normal forces from ``qfrc_constraint``;
* :func:`obstacle_top`, :func:`rotor_rays` and :func:`ground_effect_wrench`: the
  Cheeseman-Bennett ground effect (``quadsim.physics.ground_effect``, Eq. 1);
* :func:`liftoff_update`: the lift-off detector's hysteresis rule;
* the run's health checks, one code per world (:data:`HEALTH`, :func:`after_step`);
* :func:`surface_ray`: the exact ray distance to the floor plane and the deck boxes (what
  ``mj_ray`` returns for them, without the kinematics);
* :func:`observe`, :func:`act` and :func:`after_step`: one control period of the plant in
  three calls on preallocated arrays (:mod:`quadsim.sim.plant` packs them; their column
  layouts are the ``P_*``, ``S_*``, ``F_*`` and ``I_*`` constants below).

The fused kernels call the small ones, and two array kernels of their own modules:
:func:`quadsim.physics.channel_wrench.channel_wrench_into` (body-frame channel
accelerations) and :func:`quadsim.physics.aerodynamics.aerodynamic_force_into` (the wind's
force). numba keys a cached function on its own source file only (a caller would keep a
stale compiled copy of an edited callee in another file), so every function here is cached
in a folder named by a hash of all of :data:`SOURCES` (:data:`_JIT`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers.kernel.jit import JitFamily, source_cache
from quadsim.physics import aerodynamics, channel_wrench, rotation_kernels
from quadsim.physics.aerodynamics import aerodynamic_force_into
from quadsim.physics.channel_wrench import FRAME_BODY, channel_wrench_into

__all__ = [
    "BELOW_FLOOR",
    "FLOOR_FORCE_EPS",
    "HEALTH",
    "ROW_WIDTH",
    "SOURCES",
    "act",
    "after_step",
    "contact_forces",
    "ground_effect_wrench",
    "liftoff_update",
    "measure",
    "observe",
    "obstacle_top",
    "rotor_rays",
    "surface_ray",
    "thrust_factor",
    "wrap",
]

SOURCES = (
    *(Path(m.__file__).resolve() for m in (aerodynamics, channel_wrench, rotation_kernels)),
    Path(__file__).resolve(),
)
"""The source files of the compiled code of this module (its cache key)."""

_CACHE = source_cache(Path(__file__).resolve().parent, "kernels", SOURCES)


_JIT = JitFamily(_CACHE)
"""The decorators of this module's compiled code, cached in :data:`_CACHE`."""
_jit, _jit_internal, _jit_inline = _JIT.jit, _JIT.internal, _JIT.inline


BELOW_FLOOR = -0.1
"""m: a COM this far below the floor plane (z = 0) has gone through it (a crash)."""

FLOOR_FORCE_EPS = 1e-9
"""N: a floor normal force above this is a floor contact (the sum :func:`contact_forces`
reads is 0 to round-off without floor contacts)."""

HEALTH = ("ok", "non-finite", "distance", "speed", "warning", "floor strike", "below floor")
"""What each health code (:func:`_health_one`) means, in the order the checks run."""

TIME_EPS = 1e-9
"""s; sample times like ``k * dt`` carry rounding, so a hold of exactly ``hold_time`` may
come out a few ulps short."""


@_jit_inline
def wrap(angle: float) -> float:
    """``angle`` (rad) wrapped into (-pi, pi]: ``pi - ((pi - angle) mod 2 pi)``."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


@_jit
def measure(qpos: np.ndarray, qvel: np.ndarray, qadr: int, vadr: int, out: np.ndarray) -> None:
    """Packed true state of every world into ``out`` (N, 15).

    ``qpos`` (N, nq) and ``qvel`` (N, nv) hold the free joint at ``qadr`` (position,
    quaternion w, x, y, z) and ``vadr`` (world velocity, body rates p, q, r). The rotation
    matrix entries of the normalised quaternion give ``phi = atan2(R21, R22)``,
    ``theta = asin(-R20)``, ``psi = atan2(R10, R00)``; the Euler rates are
    ``[p + (sin phi q + cos phi r) tan theta, cos phi q - sin phi r,
    (sin phi q + cos phi r) / cos theta]`` (singular at theta = +-pi/2).
    """
    for i in range(qpos.shape[0]):
        _measure_one(i, qpos, qvel, qadr, vadr, out[i])


@_jit_inline
def _measure_one(
    i: int, qpos: np.ndarray, qvel: np.ndarray, qadr: int, vadr: int, out: np.ndarray
) -> None:
    """World ``i`` of :func:`measure` into its (15,) row ``out``."""
    w, x, y, z = qpos[i, qadr + 3], qpos[i, qadr + 4], qpos[i, qadr + 5], qpos[i, qadr + 6]
    s = 2.0 / (w * w + x * x + y * y + z * z)
    r00 = 1.0 - s * (y * y + z * z)
    r10 = s * (x * y + w * z)
    r20 = s * (x * z - w * y)
    r21 = s * (y * z + w * x)
    r22 = 1.0 - s * (x * x + y * y)
    roll = math.atan2(r21, r22)
    pitch = math.asin(min(max(-r20, -1.0), 1.0))
    yaw = math.atan2(r10, r00)
    p, q, r = qvel[i, vadr + 3], qvel[i, vadr + 4], qvel[i, vadr + 5]
    sf, cf = math.sin(roll), math.cos(roll)
    spin = sf * q + cf * r
    for j in range(3):
        out[j] = qpos[i, qadr + j]
        out[3 + j] = qvel[i, vadr + j]
        out[12 + j] = qvel[i, vadr + 3 + j]
    out[6], out[7], out[8] = roll, pitch, yaw
    out[9] = p + spin * math.tan(pitch)
    out[10] = cf * q - sf * r
    out[11] = spin / math.cos(pitch)


@_jit_internal
def _drive_deck_one(
    i: int,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qfrc_applied: np.ndarray,
    mass: np.ndarray,
    index: np.ndarray,
    deck: np.ndarray,
) -> None:
    """Write world ``i``'s deck state into its joints and the generalized force
    ``M_deck @ accel`` that makes it accelerate within the step (models/README.md, "Deck").

    ``deck`` (9,): pose, rate, acceleration of (heave, roll, pitch). ``mass`` (N, nM) is
    ``data.M`` (lower-triangle CSR); ``index[I_MASS:]`` the (3, 3) addresses of the deck
    block, -1 at its structural zeros (the deck is its own kinematic tree, so the block is
    all of ``M``'s coupling of the deck joints).
    """
    for a in range(3):
        qpos[i, index[I_DECK_QPOS + a]] = deck[a]
        dof = index[I_DECK_DOF + a]
        qvel[i, dof] = deck[3 + a]
        f = 0.0
        for b in range(3):
            adr = index[I_MASS + 3 * a + b]
            if adr >= 0:
                f += mass[i, adr] * deck[6 + b]
        qfrc_applied[i, dof] = f


@_jit
def contact_forces(
    qpos: np.ndarray,
    qfrc_constraint: np.ndarray,
    vadr: int,
    deck_qpos: np.ndarray,
    deck_dof: np.ndarray,
    deck_enabled: np.ndarray,
    deck_out: np.ndarray,
    floor_out: np.ndarray,
) -> None:
    """Deck and floor normal forces (N,) N on the vehicle after a step.

    From the constraint forces MuJoCo left in the data (RK4: its last stage): the
    translational part of the free joint's ``qfrc_constraint`` is the net world-frame
    contact force on the vehicle (floor and deck); the deck heave joint's entry is minus
    the deck contacts' world z force, so the floor's (vertical) normal force is their z
    sum. The deck's normal force is the net force projected on the deck normal
    ``R_y(theta) R_x(phi) e_z`` less the floor's share, where the deck joints feel any
    constraint force (0 elsewhere). This equals the sum of ``mj_contactForce`` normals to
    ~1e-10 N when every vehicle contact is on the deck's top face; the floor's friction is
    neglected when the vehicle touches floor and deck at once.
    """
    for i in range(qpos.shape[0]):
        deck_out[i], floor_out[i] = _contact_one(
            i, qpos, qfrc_constraint, vadr, deck_qpos, deck_dof, deck_enabled[i]
        )


@_jit_internal
def _contact_one(
    i: int,
    qpos: np.ndarray,
    qfrc_constraint: np.ndarray,
    vadr: int,
    deck_qpos: np.ndarray,
    deck_dof: np.ndarray,
    deck_enabled: bool,
) -> tuple[float, float]:
    """World ``i`` of :func:`contact_forces`: (deck, floor) normal force, N."""
    nx, ny, nz = (
        qfrc_constraint[i, vadr],
        qfrc_constraint[i, vadr + 1],
        qfrc_constraint[i, vadr + 2],
    )
    floor = nz + qfrc_constraint[i, deck_dof[0]]
    roll, pitch = qpos[i, deck_qpos[1]], qpos[i, deck_qpos[2]]
    cr = math.cos(roll)
    ex, ey, ez = math.sin(pitch) * cr, -math.sin(roll), math.cos(pitch) * cr
    touching = False
    for a in range(3):
        touching = touching or qfrc_constraint[i, deck_dof[a]] != 0.0
    deck = ex * nx + ey * ny + ez * nz - ez * floor
    return (deck if (deck_enabled and touching) else 0.0), floor


@_jit_internal
def _box_top(r0: float, r1: float, r2: float, box: np.ndarray) -> float:
    """Highest point above the deck origin of ``box`` (centre x, y, z, half sizes x, y, z in
    the deck frame) for the deck attitude's bottom row ``(r0, r1, r2)``."""
    cx, cy, cz, hx, hy, hz = box[0], box[1], box[2], box[3], box[4], box[5]
    return r0 * cx + r1 * cy + r2 * cz + hx * abs(r0) + hy * abs(r1) + hz * abs(r2)


@_jit
def obstacle_top(
    qpos: np.ndarray,
    deck_qpos: np.ndarray,
    deck_z0: np.ndarray,
    static_top: np.ndarray,
    deck_reach: np.ndarray,
    boxes: np.ndarray,
    out: np.ndarray,
) -> None:
    """An upper bound (N,) on the world z of every point of every geom not on the vehicle.

    From the deck joints' ``qpos`` (no kinematics): the deck origin is its rest height
    ``deck_z0`` plus the heave, its attitude ``R = Ry(theta) Rx(phi)`` with bottom row
    ``(-sin theta, cos theta sin phi, cos theta cos phi)``; a box (centre ``c``, half sizes
    ``h``; ``boxes`` (N, B, 6) in the deck frame) reaches at most
    ``R_3 . c + sum_j h_j |R_3j|`` above the origin, any other deck geom ``deck_reach``;
    static geoms ``static_top`` (inf where the scene holds geometry this does not cover).
    """
    for i in range(qpos.shape[0]):
        heave, roll, pitch = qpos[i, deck_qpos[0]], qpos[i, deck_qpos[1]], qpos[i, deck_qpos[2]]
        r0 = -math.sin(pitch)
        r1 = math.cos(pitch) * math.sin(roll)
        r2 = math.cos(pitch) * math.cos(roll)
        origin = deck_z0[i] + heave
        top = max(static_top[i], origin + deck_reach[i])
        for b in range(boxes.shape[1]):
            top = max(top, origin + _box_top(r0, r1, r2, boxes[i, b]))
        out[i] = top


@_jit_internal
def _rotor_rays_one(
    i: int, qpos: np.ndarray, qadr: int, site_pos: np.ndarray, sites: np.ndarray, axis: np.ndarray
) -> None:
    """World ``i`` of :func:`rotor_rays` (``sites`` (4, 3) and ``axis`` (3,) its rows)."""
    w, x, y, z = qpos[i, qadr + 3], qpos[i, qadr + 4], qpos[i, qadr + 5], qpos[i, qadr + 6]
    s = 2.0 / (w * w + x * x + y * y + z * z)
    R = np.empty((3, 3))
    R[0, 0] = 1.0 - s * (y * y + z * z)
    R[0, 1] = s * (x * y - w * z)
    R[0, 2] = s * (x * z + w * y)
    R[1, 0] = s * (x * y + w * z)
    R[1, 1] = 1.0 - s * (x * x + z * z)
    R[1, 2] = s * (y * z - w * x)
    R[2, 0] = s * (x * z - w * y)
    R[2, 1] = s * (y * z + w * x)
    R[2, 2] = 1.0 - s * (x * x + y * y)
    for a in range(3):
        axis[a] = R[a, 2]
    for k in range(4):
        for a in range(3):
            sites[k, a] = (
                qpos[i, qadr + a]
                + (R[a, 0] * site_pos[i, k, 0] + R[a, 1] * site_pos[i, k, 1])
                + R[a, 2] * site_pos[i, k, 2]
            )


@_jit
def rotor_rays(
    qpos: np.ndarray, qadr: int, site_pos: np.ndarray, sites: np.ndarray, axis: np.ndarray
) -> None:
    """World positions ``sites`` (N, 4, 3) of the rotor sites (``site_pos`` (N, 4, 3) in
    the body frame) and the body z axis ``axis`` (N, 3): the rays' origins and minus their
    direction."""
    for i in range(qpos.shape[0]):
        _rotor_rays_one(i, qpos, qadr, site_pos, sites[i], axis[i])


@_jit
def thrust_factor(z: float, rotor_radius: float, max_factor: float, max_height: float) -> float:
    """``T_ge / T = 1 / (1 - (R / 4z)^2)`` (Cheeseman & Bennett 1955, Eq. 8) at rotor height
    ``z`` (m; inf or NaN: no surface / degenerate), clipped to ``max_factor`` near the
    surface and exactly 1 above ``max_height``."""
    if z > max_height:
        return 1.0
    if not z > 0.0:
        return max_factor
    ratio = rotor_radius / (4.0 * z)
    denom = 1.0 - ratio * ratio
    return 1.0 / denom if denom > 1.0 / max_factor else max_factor


@_jit
def ground_effect_wrench(
    dist: np.ndarray,
    thrust: np.ndarray,
    qpos: np.ndarray,
    qadr: int,
    sites: np.ndarray,
    axis: np.ndarray,
    rotor_radius: np.ndarray,
    max_factor: np.ndarray,
    max_height: np.ndarray,
    near: np.ndarray,
    wrench: np.ndarray,
) -> None:
    """Add the extra thrust ``T_i (f_i - 1) b3`` of the four rotors of the ``near`` worlds
    (indices into the world axis) to ``wrench`` (N, 6), as a world-frame force and its
    torque ``(p_i - p_com) x dT_i b3`` about the COM.

    ``dist`` (len(near), 4) m, the ray lengths (negative: no hit); ``thrust`` (N, 4) the
    rotor forces out of ground effect; ``sites``/``axis`` from :func:`rotor_rays`.
    """
    for m in range(near.shape[0]):
        i = near[m]
        _ground_effect_one(
            i, dist[m], thrust[i], qpos, qadr, sites[i], axis[i], rotor_radius[i],
            max_factor[i], max_height[i], wrench[i],
        )  # fmt: skip


@_jit_internal
def _ground_effect_one(
    i: int,
    dist: np.ndarray,
    thrust: np.ndarray,
    qpos: np.ndarray,
    qadr: int,
    sites: np.ndarray,
    axis: np.ndarray,
    rotor_radius: float,
    max_factor: float,
    max_height: float,
    wrench: np.ndarray,
) -> None:
    """World ``i`` of :func:`ground_effect_wrench`: ``dist`` (4,), ``thrust`` (4,), ``sites``
    (4, 3), ``axis`` (3,) and ``wrench`` (6,) its rows."""
    ax, ay, az = axis[0], axis[1], axis[2]
    for k in range(4):
        d = dist[k]
        z = d if d >= 0.0 else math.inf
        f = thrust_factor(z, rotor_radius, max_factor, max_height)
        extra = thrust[k] * (f - 1.0)
        fx, fy, fz = extra * ax, extra * ay, extra * az
        rx = sites[k, 0] - qpos[i, qadr]
        ry = sites[k, 1] - qpos[i, qadr + 1]
        rz = sites[k, 2] - qpos[i, qadr + 2]
        wrench[0] += fx
        wrench[1] += fy
        wrench[2] += fz
        wrench[3] += ry * fz - rz * fy
        wrench[4] += rz * fx - rx * fz
        wrench[5] += rx * fy - ry * fx


@_jit
def liftoff_update(
    t: float,
    force: np.ndarray,
    active: np.ndarray,
    threshold: np.ndarray,
    hold_time: np.ndarray,
    low_since: np.ndarray,
    airborne: np.ndarray,
    liftoff_time: np.ndarray,
    recontacts: np.ndarray,
) -> None:
    """One sample ``t`` (s) of the deck normal force (N,) for the ``active`` worlds.

    A world has lifted off once its force has stayed at or below ``threshold`` for
    ``hold_time`` (``liftoff_time`` is the start of that window); a rise above the
    threshold after a lift-off counts a re-contact and returns it to "in contact".
    ``low_since`` and ``liftoff_time`` are NaN when unset.
    """
    for i in range(force.shape[0]):
        if active[i]:
            airborne[i], low_since[i], liftoff_time[i], recontacts[i] = _liftoff_one(
                t, force[i], threshold[i], hold_time[i], low_since[i], bool(airborne[i]),
                liftoff_time[i], recontacts[i],
            )  # fmt: skip


@_jit_internal
def _liftoff_one(
    t: float,
    force: float,
    threshold: float,
    hold_time: float,
    low_since: float,
    airborne: bool,
    liftoff_time: float,
    recontacts: int,
) -> tuple[bool, float, float, int]:
    """One world of :func:`liftoff_update`: the new (airborne, low_since, liftoff_time,
    recontacts)."""
    if force <= threshold:
        if math.isnan(low_since):
            low_since = t
        if not airborne and t - low_since >= hold_time - TIME_EPS:
            airborne = True
            liftoff_time = low_since
    else:
        if not math.isnan(low_since) and not math.isnan(liftoff_time):
            recontacts += 1
        low_since = math.nan
        airborne = False
    return airborne, low_since, liftoff_time, recontacts


@_jit_internal
def _health_one(
    i: int,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qadr: int,
    vadr: int,
    envelope: bool,
    params: np.ndarray,
    warned: bool,
    airborne: bool,
    floor_force: float,
    state: np.ndarray,
) -> int:
    """The first failed check of world ``i`` (index into :data:`HEALTH`, 0 = healthy).

    Every period: a non-finite state. With ``envelope`` (every ``HEALTH_CHECK_EVERY``
    periods) also: distance from the origin > ``max_distance``, speed > ``max_speed``, a
    MuJoCo warning (``warned``), a floor contact after lift-off, the COM below
    :data:`BELOW_FLOOR`. ``state`` (its row) receives the distance and speed the reasons
    quote; ``params`` is its row of limits.
    """
    finite = True
    for j in range(qpos.shape[1]):
        finite = finite and math.isfinite(qpos[i, j])
    for j in range(qvel.shape[1]):
        finite = finite and math.isfinite(qvel[i, j])
    if not finite:
        return 1
    if not envelope:
        return 0
    px, py, pz = qpos[i, qadr], qpos[i, qadr + 1], qpos[i, qadr + 2]
    vx, vy, vz = qvel[i, vadr], qvel[i, vadr + 1], qvel[i, vadr + 2]
    distance = math.sqrt(px * px + py * py + pz * pz)
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    state[S_DISTANCE], state[S_SPEED] = distance, speed
    if distance > params[P_MAX_DISTANCE]:
        return 2
    if speed > params[P_MAX_SPEED]:
        return 3
    if warned:
        return 4
    if airborne and floor_force > FLOOR_FORCE_EPS:
        return 5
    if pz < BELOW_FLOOR:
        return 6
    return 0


# ------------------------------------------------------------------ one control period
# Columns of the packed arrays the fused kernels share with quadsim.sim.plant.Plant.
I_QADR, I_VADR, I_BODY = 0, 1, 2
"""``index`` (int64): free joint's qpos and dof address, vehicle body id, ..."""
I_DECK_QPOS, I_DECK_DOF, I_ACTUATOR, I_MASS, I_ANALYTIC = 3, 6, 9, 13, 22
"""... deck (heave, roll, pitch) qpos addresses (3) and dofs (3), rotor actuators (4), the
deck block of ``data.M`` (9, :func:`_drive_deck_one`), 1 if ``surfaces`` is all the
geometry a ground-effect ray can hit (else the plant casts ``mj_ray``)."""
INDEX_WIDTH = 23

P_THRESHOLD, P_HOLD_TIME, P_MAX_DISTANCE, P_MAX_SPEED, P_DECK_ENABLED = 0, 1, 2, 3, 4
"""``params`` (N, PARAM_WIDTH) per-world constants: lift-off threshold (N) and hold time
(s), envelope limits (m, m/s), deck enabled (0/1), ..."""
P_DECK_Z0, P_STATIC_TOP, P_DECK_REACH, P_GROUND_EFFECT, P_ROTOR_RADIUS = 5, 6, 7, 8, 9
"""... deck rest height, static geoms' top, other deck geoms' reach (m,
:func:`obstacle_top`), ground effect on (0/1), rotor radius (m), ..."""
P_MAX_FACTOR, P_MAX_HEIGHT, P_CLEAR_HEIGHT, P_N_STEPS, P_NOISE = 10, 11, 12, 13, 14
"""... clip and cut-off of Eq. 1, COM clearance out of reach (m), control periods of the
run, sensor noise on (0/1), ..."""
P_ORIGIN, P_DECK_XY, P_SCALE, P_AERODYNAMICS, P_AERO = 15, 18, 20, 26, 27
"""... the reference origin (3, m), the deck body's rest x, y (2, m), the channel scale
``(m, m, m, p1, p2, p3)`` of the true vehicle (6, kg, kg m^2; body-frame channel
accelerations), the aerodynamic model on (0/1) and its ``(k_T, c_x, c_y, c_z)`` (4,
``quadsim.physics.aerodynamics.coefficients``)."""
PARAM_WIDTH = 31

S_DECK_FORCE, S_FLOOR_FORCE, S_LOW_SINCE, S_LIFTOFF_TIME = 0, 1, 2, 3
"""``state`` (N, STATE_WIDTH) float state: deck and floor normal force of the last step
(N), lift-off detector's low-since and lift-off time (s, NaN unset), ..."""
S_DISTANCE, S_SPEED, S_WRENCH, S_NEAR, S_DISTURBANCE = 4, 5, 6, 12, 13
"""... distance and speed the health reasons quote, the wrench written to ``xfrc_applied``
(6), 1 where the plant must still add the ground effect by ``mj_ray``, the disturbance part
of that wrench (6: table wrench, body-frame channel accelerations and aerodynamic force;
what telemetry records as the disturbance)."""
STATE_WIDTH = 19

F_AIRBORNE, F_RECONTACTS, F_CODE, F_BAD = 0, 1, 2, 3
"""``flags`` (N, FLAG_WIDTH) int64: lifted off (0/1), re-contacts, health code
(:data:`HEALTH`), non-finite rotor command (0/1)."""
FLAG_WIDTH = 4

G_KIND, G_POS, G_SIZE, G_MAT = 0, 1, 4, 7
"""``surfaces`` (N, G, SURFACE_WIDTH) rows: kind (:data:`PLANE`, :data:`DECK_BOX`,
:data:`HIDDEN_DECK_BOX`, 0 unused), position (3), size (3) and frame (9, row-major, local
to world) of a plane fixed in the world, or centre (3) and half sizes (3) of an upright box
in the deck frame."""
SURFACE_WIDTH = 16
PLANE, DECK_BOX, HIDDEN_DECK_BOX = 1, 2, -2
"""Surface kinds; a hidden (invisible) deck box bounds :func:`obstacle_top` but no ray hits
it (``mj_ray`` skips invisible geoms)."""

ROW_WIDTH = 56
"""Float columns of one telemetry row (``quadsim.sim.telemetry.COLUMNS`` but ``time`` and
``airborne``, in order), as :func:`act` writes them."""

MIN_VAL = 1e-15
"""MuJoCo's ``mjMINVAL``: a ray direction component below it is parallel to a face."""


@_jit_inline
def _ray_local(
    pnt: np.ndarray, vec: np.ndarray, pos: np.ndarray, mat: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    """The ray ``pnt + x vec`` in the frame at ``pos`` with axes ``mat`` (3, 3): its origin
    and direction there."""
    dx, dy, dz = pnt[0] - pos[0], pnt[1] - pos[1], pnt[2] - pos[2]
    return (
        mat[0, 0] * dx + mat[1, 0] * dy + mat[2, 0] * dz,
        mat[0, 1] * dx + mat[1, 1] * dy + mat[2, 1] * dz,
        mat[0, 2] * dx + mat[1, 2] * dy + mat[2, 2] * dz,
        mat[0, 0] * vec[0] + mat[1, 0] * vec[1] + mat[2, 0] * vec[2],
        mat[0, 1] * vec[0] + mat[1, 1] * vec[1] + mat[2, 1] * vec[2],
        mat[0, 2] * vec[0] + mat[1, 2] * vec[1] + mat[2, 2] * vec[2],
    )


@_jit_inline
def _ray_plane(
    px: float, py: float, pz: float, vx: float, vy: float, vz: float, size: np.ndarray
) -> float:
    """MuJoCo's ``ray_plane`` in the plane's frame: its front face (+z) only, within the
    rendered rectangle ``size[:2]`` (<= 0: unbounded); -1 if missed."""
    if vz > -MIN_VAL:
        return -1.0
    x = -pz / vz
    if x < 0.0:
        return -1.0
    p0, p1 = px + x * vx, py + x * vy
    if (size[0] <= 0.0 or abs(p0) <= size[0]) and (size[1] <= 0.0 or abs(p1) <= size[1]):
        return x
    return -1.0


@_jit_inline
def _ray_box(
    lpnt: tuple[float, float, float], lvec: tuple[float, float, float], half: np.ndarray
) -> float:
    """MuJoCo's ``ray_box`` in the box frame: the nearest face hit, -1 if missed."""
    x = -1.0
    for a in range(3):
        if abs(lvec[a]) <= MIN_VAL:
            continue
        b, c = (a + 1) % 3, (a + 2) % 3
        for side in (-1.0, 1.0):
            sol = (side * half[a] - lpnt[a]) / lvec[a]
            if sol >= 0.0:
                p0, p1 = lpnt[b] + sol * lvec[b], lpnt[c] + sol * lvec[c]
                if abs(p0) <= half[b] and abs(p1) <= half[c] and (x < 0.0 or sol < x):
                    x = sol
    return x


@_jit
def surface_ray(
    pnt: np.ndarray,
    vec: np.ndarray,
    surfaces: np.ndarray,
    deck_origin: np.ndarray,
    deck_frame: np.ndarray,
) -> float:
    """Distance along ``vec`` (3,) from ``pnt`` (3,) to the nearest of ``surfaces`` (G,
    SURFACE_WIDTH; one world's rows) with the deck body at ``deck_origin`` (3,) in
    attitude ``deck_frame`` (3, 3), -1 if none is hit: ``mj_ray`` for planes and boxes
    (an upright deck box's frame is the deck's, shifted by its centre)."""
    best = -1.0
    deck = _ray_local(pnt, vec, deck_origin, deck_frame)
    for g in range(surfaces.shape[0]):
        row = surfaces[g]
        kind = row[G_KIND]
        if kind == PLANE:
            px, py, pz, vx, vy, vz = _ray_local(
                pnt, vec, row[G_POS : G_POS + 3], row[G_MAT:].reshape(3, 3)
            )
            x = _ray_plane(px, py, pz, vx, vy, vz, row[G_SIZE : G_SIZE + 3])
        elif kind == DECK_BOX:
            lpnt = (deck[0] - row[G_POS], deck[1] - row[G_POS + 1], deck[2] - row[G_POS + 2])
            x = _ray_box(lpnt, (deck[3], deck[4], deck[5]), row[G_SIZE : G_SIZE + 3])
        else:
            continue
        if x >= 0.0 and (best < 0.0 or x < best):
            best = x
    return best


@_jit_internal
def _deck_pose(
    i: int,
    qpos: np.ndarray,
    index: np.ndarray,
    params: np.ndarray,
    origin: np.ndarray,
    frame: np.ndarray,
) -> None:
    """World ``i``'s deck body origin (3,) and attitude ``Ry(theta) Rx(phi)`` (3, 3) into
    ``origin`` and ``frame``."""
    heave = qpos[i, index[I_DECK_QPOS]]
    roll, pitch = qpos[i, index[I_DECK_QPOS + 1]], qpos[i, index[I_DECK_QPOS + 2]]
    origin[0], origin[1] = params[i, P_DECK_XY], params[i, P_DECK_XY + 1]
    origin[2] = params[i, P_DECK_Z0] + heave
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    frame[0, 0], frame[0, 1], frame[0, 2] = cp, sp * sr, sp * cr
    frame[1, 0], frame[1, 1], frame[1, 2] = 0.0, cr, -sr
    frame[2, 0], frame[2, 1], frame[2, 2] = -sp, cp * sr, cp * cr


@_jit_internal
def _out_of_reach(
    i: int, qpos: np.ndarray, index: np.ndarray, params: np.ndarray, surfaces: np.ndarray
) -> bool:
    """Every rotor of world ``i`` is more than ``max_height`` above every surface
    (:func:`obstacle_top` over the deck boxes of ``surfaces``)."""
    heave = qpos[i, index[I_DECK_QPOS]]
    roll, pitch = qpos[i, index[I_DECK_QPOS + 1]], qpos[i, index[I_DECK_QPOS + 2]]
    r0 = -math.sin(pitch)
    r1 = math.cos(pitch) * math.sin(roll)
    r2 = math.cos(pitch) * math.cos(roll)
    origin = params[i, P_DECK_Z0] + heave
    top = max(params[i, P_STATIC_TOP], origin + params[i, P_DECK_REACH])
    for g in range(surfaces.shape[1]):
        if abs(surfaces[i, g, G_KIND]) == DECK_BOX:
            top = max(top, origin + _box_top(r0, r1, r2, surfaces[i, g, G_POS : G_SIZE + 3]))
    return qpos[i, index[I_QADR] + 2] - params[i, P_CLEAR_HEIGHT] > top


@_jit_internal
def _disturbance_one(
    i: int,
    kk: int,
    j: int,
    qpos: np.ndarray,
    qvel: np.ndarray,
    actuator_force: np.ndarray,
    physics: np.ndarray,
    index: np.ndarray,
    params: np.ndarray,
    channel: np.ndarray,
    aero: np.ndarray,
    total: np.ndarray,
    wrench: np.ndarray,
) -> None:
    """Add to world ``i``'s ``wrench`` (6,) the attitude-dependent disturbances of physics
    step ``j`` of table period ``kk``: the body-frame channel accelerations
    (``physics[..., 15:21]``, ``tau_w = R diag(p) alpha``, :func:`channel_wrench_into`) and,
    with the aerodynamic model on, its force on the air-relative velocity ``v - wind``
    (``physics[..., 21:24]``; :func:`aerodynamic_force_into` at the current attitude and
    velocity and the rotors' total thrust of the previous step, as the ground effect).
    ``channel`` (1, 6), ``aero`` (1, 3) and ``total`` (1,) are scratch."""
    qadr, vadr = index[I_QADR], index[I_VADR]
    quat = qpos[i : i + 1, qadr + 3 : qadr + 7]
    accel = physics[i : i + 1, kk, j, 15:21]
    pushed = False
    for a in range(6):
        if accel[0, a] != 0.0:
            pushed = True
    if pushed:
        channel_wrench_into(
            channel, accel, params[i : i + 1, P_SCALE : P_SCALE + 6], quat, FRAME_BODY
        )
        for a in range(6):
            wrench[a] += channel[0, a]
    if params[i, P_AERODYNAMICS] != 0.0:
        total[0] = 0.0
        for k in range(4):
            total[0] += actuator_force[i, index[I_ACTUATOR + k]]
        aerodynamic_force_into(
            aero, quat, qvel[i : i + 1, vadr : vadr + 3], physics[i : i + 1, kk, j, 21:24],
            total, params[i : i + 1, P_AERO : P_AERO + 4],
        )  # fmt: skip
        for a in range(3):
            wrench[a] += aero[0, a]


@_jit_internal
def _before_step(
    j: int,
    kk: int,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qfrc_applied: np.ndarray,
    xfrc_applied: np.ndarray,
    mass: np.ndarray,
    actuator_force: np.ndarray,
    physics: np.ndarray,
    index: np.ndarray,
    params: np.ndarray,
    state: np.ndarray,
    alive: np.ndarray,
    surfaces: np.ndarray,
    site_pos: np.ndarray,
) -> bool:
    """Physics step ``j`` of table period ``kk``, before MuJoCo steps: the deck joints, the
    disturbance wrench plus the ground effect of the worlds within reach into
    ``xfrc_applied``. True if some world still needs the ground effect by ``mj_ray``
    (``index[I_ANALYTIC]`` 0; ``state[:, S_NEAR]`` marks them, their wrench is written
    without it)."""
    qadr, body = index[I_QADR], index[I_BODY]
    analytic = index[I_ANALYTIC] != 0
    need_rays = False
    sites, axis, dist, thrust = np.empty((4, 3)), np.empty(3), np.empty(4), np.empty(4)
    origin, frame, down = np.empty(3), np.empty((3, 3)), np.empty(3)
    channel, aero, total = np.empty((1, 6)), np.empty((1, 3)), np.empty(1)
    for i in range(qpos.shape[0]):
        row = physics[i, kk, j]
        _drive_deck_one(i, qpos, qvel, qfrc_applied, mass, index, row)
        wrench = state[i, S_WRENCH : S_WRENCH + 6]
        for a in range(6):
            wrench[a] = row[9 + a]
        _disturbance_one(
            i, kk, j, qpos, qvel, actuator_force, physics, index, params, channel, aero,
            total, wrench,
        )  # fmt: skip
        for a in range(6):
            state[i, S_DISTURBANCE + a] = wrench[a]
        state[i, S_NEAR] = 0.0
        if (
            params[i, P_GROUND_EFFECT] != 0.0
            and alive[i]
            and not _out_of_reach(i, qpos, index, params, surfaces)
        ):
            if analytic:
                _rotor_rays_one(i, qpos, qadr, site_pos, sites, axis)
                _deck_pose(i, qpos, index, params, origin, frame)
                for a in range(3):
                    down[a] = -axis[a]
                for k in range(4):
                    dist[k] = surface_ray(sites[k], down, surfaces[i], origin, frame)
                    thrust[k] = actuator_force[i, index[I_ACTUATOR + k]]
                _ground_effect_one(
                    i, dist, thrust, qpos, qadr, sites, axis, params[i, P_ROTOR_RADIUS],
                    params[i, P_MAX_FACTOR], params[i, P_MAX_HEIGHT], wrench,
                )  # fmt: skip
            else:
                state[i, S_NEAR] = 1.0
                need_rays = True
        for a in range(6):
            xfrc_applied[i, body, a] = wrench[a]
    return need_rays


@_jit
def observe(
    kk: int,
    j: int,
    qpos: np.ndarray,
    qvel: np.ndarray,
    index: np.ndarray,
    params: np.ndarray,
    noise: np.ndarray,
    truth: np.ndarray,
    measured: np.ndarray,
    reference_table: np.ndarray,
    reference: np.ndarray,
) -> None:
    """What the controllers see at table period ``kk``: the true state ``truth`` (N, 15)
    (:func:`measure`), plus noise sample ``j`` of ``noise`` (N, J, 15) where
    ``params[:, P_NOISE]`` (the noisy yaw wrapped) into ``measured``, and the reference
    (N, 12) with its origin added into ``reference``."""
    qadr, vadr = index[I_QADR], index[I_VADR]
    for i in range(qpos.shape[0]):
        _measure_one(i, qpos, qvel, qadr, vadr, truth[i])
        on = params[i, P_NOISE] != 0.0
        for c in range(15):
            measured[i, c] = truth[i, c] + noise[i, j, c] if on else truth[i, c]
        if on:
            measured[i, 8] = wrap(measured[i, 8])
        for c in range(12):
            reference[i, c] = reference_table[i, kk, c]
        for a in range(3):
            reference[i, a] += params[i, P_ORIGIN + a]


@_jit_internal
def _put(out: np.ndarray, c: int, values: np.ndarray, start: int, count: int) -> int:
    """``values[start : start + count]`` into ``out[c:]``; the next free column."""
    for a in range(count):
        out[c + a] = values[start + a]
    return c + count


@_jit_internal
def _record(
    r: int,
    i: int,
    t: float,
    kk: int,
    command: np.ndarray,
    internals: np.ndarray,
    truth: np.ndarray,
    measured: np.ndarray,
    reference: np.ndarray,
    qpos: np.ndarray,
    actuator_force: np.ndarray,
    physics: np.ndarray,
    index: np.ndarray,
    state: np.ndarray,
    flags: np.ndarray,
    rows: np.ndarray,
    times: np.ndarray,
    airborne: np.ndarray,
    rows_internals: np.ndarray,
) -> None:
    """Telemetry row ``r`` of world ``i``: ``rows[r, i]`` (ROW_WIDTH,) in the order of
    ``quadsim.sim.telemetry.COLUMNS``, ``times``, ``airborne`` and ``rows_internals``."""
    out = rows[r, i]
    qadr = index[I_QADR]
    c = _put(out, 0, truth[i], 0, 6)  # position, velocity
    c = _put(out, c, qpos[i], qadr + 3, 4)  # quaternion
    c = _put(out, c, truth[i], 6, 9)  # euler, euler_rates, body_rates
    c = _put(out, c, measured[i], 0, 3)
    c = _put(out, c, measured[i], 6, 3)
    c = _put(out, c, measured[i], 3, 3)  # measured velocity
    c = _put(out, c, measured[i], 9, 6)  # measured euler_rates, body_rates
    c = _put(out, c, reference[i], 0, 4)  # reference position, yaw
    c = _put(out, c, command[i], 0, 4)
    for a in range(4):
        out[c + a] = actuator_force[i, index[I_ACTUATOR + a]]
    c = _put(out, c + 4, state[i], S_DISTURBANCE, 6)  # disturbance
    c = _put(out, c, physics[i, kk, 0], 0, 3)  # deck pose
    out[c] = state[i, S_DECK_FORCE]
    times[r, i] = t
    airborne[r, i] = flags[i, F_AIRBORNE] != 0
    for a in range(internals.shape[1]):
        rows_internals[r, i, a] = internals[i, a]


@_jit
def act(
    k: int,
    t: float,
    kk: int,
    r: int,
    command: np.ndarray,
    forces: np.ndarray,
    internals: np.ndarray,
    truth: np.ndarray,
    measured: np.ndarray,
    reference: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    ctrl: np.ndarray,
    qfrc_applied: np.ndarray,
    xfrc_applied: np.ndarray,
    mass: np.ndarray,
    actuator_force: np.ndarray,
    physics: np.ndarray,
    index: np.ndarray,
    params: np.ndarray,
    state: np.ndarray,
    flags: np.ndarray,
    alive: np.ndarray,
    periods: np.ndarray,
    surfaces: np.ndarray,
    site_pos: np.ndarray,
    rows: np.ndarray,
    times: np.ndarray,
    airborne: np.ndarray,
    rows_internals: np.ndarray,
) -> int:
    """Control period ``k`` (time ``t``, table period ``kk``) with the rotor ``command``
    (N, 4) and the ``forces`` (N, 4) the actuator faults made of it: worlds past their last
    period stop, worlds with a non-finite command stop with ``flags[:, F_BAD]``; the forces
    go to the actuators, ``periods`` of the running worlds become ``k + 1``, physics step 0
    is prepared (:func:`_before_step`) and telemetry row ``r`` is written (``r < 0``: not
    recorded; columns :func:`_record`, the disturbance that of step 0). Returns bit 1: some
    world got a bad command, bit 2: ``alive`` changed, bit 4: some world needs the ground
    effect by ``mj_ray``."""
    out = 0
    for i in range(qpos.shape[0]):
        if alive[i] and k >= params[i, P_N_STEPS]:
            alive[i] = False
            out |= 2
        finite = True
        for a in range(4):
            finite = finite and math.isfinite(command[i, a])
            ctrl[i, index[I_ACTUATOR + a]] = forces[i, a]
        if alive[i] and not finite:
            alive[i] = False
            flags[i, F_BAD] = 1
            out |= 3
        if alive[i]:
            periods[i] = k + 1
    if _before_step(
        0, kk, qpos, qvel, qfrc_applied, xfrc_applied, mass, actuator_force, physics, index,
        params, state, alive, surfaces, site_pos,
    ):  # fmt: skip
        out |= 4
    if r >= 0:
        for i in range(qpos.shape[0]):
            _record(
                r, i, t, kk, command, internals, truth, measured, reference, qpos,
                actuator_force, physics, index, state, flags, rows, times, airborne,
                rows_internals,
            )  # fmt: skip
    return out


@_jit
def after_step(
    j: int,
    last: bool,
    t: float,
    kk: int,
    envelope: bool,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qfrc_applied: np.ndarray,
    xfrc_applied: np.ndarray,
    mass: np.ndarray,
    qfrc_constraint: np.ndarray,
    actuator_force: np.ndarray,
    physics: np.ndarray,
    index: np.ndarray,
    params: np.ndarray,
    state: np.ndarray,
    flags: np.ndarray,
    alive: np.ndarray,
    warned: np.ndarray,
    surfaces: np.ndarray,
    site_pos: np.ndarray,
) -> int:
    """After physics step ``j`` (ending at time ``t``): the deck and floor normal forces
    (:func:`contact_forces`) and the lift-off detectors of the ``alive`` worlds; then the
    next step prepared (:func:`_before_step`; returns 4 if it needs ``mj_ray``), or after
    the ``last`` step of the period the health checks into ``flags[:, F_CODE]``
    (``envelope``, ``warned``: :func:`_health_one`; returns 1 if any failed)."""
    vadr, qadr = index[I_VADR], index[I_QADR]
    deck_qpos = index[I_DECK_QPOS : I_DECK_QPOS + 3]
    deck_dof = index[I_DECK_DOF : I_DECK_DOF + 3]
    failed = 0
    for i in range(qpos.shape[0]):
        s, f = state[i], flags[i]
        s[S_DECK_FORCE], s[S_FLOOR_FORCE] = _contact_one(
            i, qpos, qfrc_constraint, vadr, deck_qpos, deck_dof, params[i, P_DECK_ENABLED] != 0
        )
        if alive[i]:
            airborne, s[S_LOW_SINCE], s[S_LIFTOFF_TIME], f[F_RECONTACTS] = _liftoff_one(
                t, s[S_DECK_FORCE], params[i, P_THRESHOLD], params[i, P_HOLD_TIME],
                s[S_LOW_SINCE], f[F_AIRBORNE] != 0, s[S_LIFTOFF_TIME], f[F_RECONTACTS],
            )  # fmt: skip
            f[F_AIRBORNE] = 1 if airborne else 0
        if last:
            f[F_CODE] = 0
            if alive[i]:
                f[F_CODE] = _health_one(
                    i, qpos, qvel, qadr, vadr, envelope, params[i], warned[i],
                    f[F_AIRBORNE] != 0, s[S_FLOOR_FORCE], s,
                )  # fmt: skip
                if f[F_CODE] != 0:
                    failed = 1
    if last:
        return failed
    if _before_step(
        j + 1, kk, qpos, qvel, qfrc_applied, xfrc_applied, mass, actuator_force, physics,
        index, params, state, alive, surfaces, site_pos,
    ):  # fmt: skip
        return 4
    return 0
