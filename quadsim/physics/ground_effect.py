"""Ground effect near the deck: the Cheeseman–Bennett thrust increase of each rotor.

A rotor at height ``z`` above a surface, along its own axis, produces more thrust at the
same power than out of ground effect (Cheeseman & Bennett, "The effect of the ground on a
helicopter rotor in forward flight", ARC R&M 3021, 1955, Eq. 8, hover)::

    T_ge / T = 1 / (1 - (R / (4 z))^2)                                   (1)

with ``R`` the rotor radius. Each physics step, the plant (``quadsim.sim.plant``) casts a ray
from every rotor site along the vehicle's -z body axis (``mujoco.mj_ray``, the vehicle's
own geoms excluded, invisible geoms such as a disabled deck ignored) to find ``z_i``, and
returns the extra thrust ``T_i (f(z_i) - 1)`` of all four rotors as one world-frame force
and torque about the centre of mass, to be added to the disturbance wrench in
``xfrc_applied``. The reaction yaw moment is left unchanged (Eq. 1 is a thrust law).

Limits of the model, stated:

* ``f`` is clipped to ``max_factor`` (default 1.5, the value of Eq. 1 at ``z = 0.433 R``);
  Eq. 1 diverges at ``z = R / 4`` and is not meant for ``z < R / 2``.
* Above ``max_height`` (default 0.5 m = 3.8 R for the 0.13 m rotors of
  models/quadrotor.xml) the effect is switched off: ``f = 1`` exactly. Eq. 1 gives
  1.0042 there, so the thrust steps by 0.42 % when a rotor crosses that height.
* Rays that hit nothing (or only surfaces beyond ``max_height``) give ``f = 1``.

Out of reach, no ray is cast: when the lowest point a rotor site can be at (the COM height
minus the largest site distance from the COM) is more than ``max_height`` (plus a 1 mm
margin for the ray's round-off) above :meth:`quadsim.physics.world.World.obstacle_top`, every ray
travels further than ``max_height`` before it can hit anything, so every ``f_i = 1`` and
``T_i (f_i - 1) = 0`` exactly; the wrench is then zero without computing the kinematics or
casting the rays. Adding those (signed) zeros to a disturbance
wrench leaves it bit-for-bit unchanged, so the shortcut changes no result.

Where the scene allows (:func:`ray_surfaces`: every geom a ray can hit is a plane fixed in
the world or an upright box on the deck, the deck joints a z slide, a y hinge and an x
hinge at its origin, in that order: the packaged scenes), the plant intersects the rays
with those surfaces in its compiled step (:func:`quadsim.physics.kernels.surface_ray`, the
arithmetic of MuJoCo's ``ray_plane`` and ``ray_box`` on the deck pose from its joint
``qpos``), without ``mj_kinematics``; any other geometry (meshes, spheres, geoms on other
bodies, a tilted deck mount) falls back to ``mj_ray`` / ``Batch.ray``
(``tests/physics/test_surface_rays.py`` checks that both agree).

Frames and units: world z up, SI units; the wrench is [Fx, Fy, Fz, Tx, Ty, Tz] in N and
N m, world frame, at the vehicle COM (the body origin, ``quadsim.physics.world``).

The arithmetic is :mod:`quadsim.physics.kernels` (``thrust_factor``, ``rotor_rays``,
``ground_effect_wrench``), the same for the N worlds of a plant and for the one world of
:class:`GroundEffect`.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from quadsim.config.scenario import GroundEffectSpec
from quadsim.physics import kernels
from quadsim.physics.world import World

__all__ = [
    "RAY_MARGIN",
    "GroundEffect",
    "GroundEffectSpec",
    "ray_surfaces",
    "rotor_radius",
    "thrust_factor",
]

RAY_MARGIN = 1e-3
"""m, slack on the out-of-reach test for the round-off of the rays and the bound."""

_FACTOR = np.vectorize(kernels.thrust_factor, otypes=[float])


def thrust_factor(
    height: ArrayLike,
    rotor_radius: ArrayLike,
    *,
    max_factor: ArrayLike = 1.5,
    max_height: ArrayLike = 0.5,
) -> np.ndarray:
    """``T_ge / T`` of Eq. (1) at rotor heights ``height`` (m, any shape; inf = no surface),
    clipped to ``max_factor`` and exactly 1 above ``max_height``; the arguments broadcast
    (:func:`quadsim.physics.kernels.thrust_factor` element by element)."""
    return _FACTOR(height, rotor_radius, max_factor, max_height)


def rotor_radius(model: mujoco.MjModel, spec: GroundEffectSpec) -> float:
    """m: the spec's rotor radius, or the ``prop_1`` disc's of ``model`` when unset."""
    return float(model.geom("prop_1").size[0]) if spec.rotor_radius is None else spec.rotor_radius


def _visible(m: mujoco.MjModel, g: int) -> bool:
    """Whether ``mj_ray`` sees geom ``g`` (its material's alpha, else its own, non-zero)."""
    mat = int(m.geom_matid[g])
    alpha = m.mat_rgba[mat, 3] if mat >= 0 else m.geom_rgba[g, 3]
    return bool(alpha != 0.0)


def _deck_joints_standard(m: mujoco.MjModel, deck: int) -> bool:
    """The deck's joints are a z slide, a y hinge and an x hinge at its origin, in that
    order, and its body frame is upright (what the kernels assume of the deck pose)."""
    joints = np.flatnonzero(m.jnt_bodyid == deck)
    kinds = [int(m.jnt_type[j]) for j in joints]
    axes = [m.jnt_axis[j].tolist() for j in joints]
    slide, hinge = int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE)
    return (
        kinds == [slide, hinge, hinge]
        and axes == [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
        and not np.any(m.jnt_pos[joints])
        and np.array_equal(m.body_quat[deck], [1.0, 0.0, 0.0, 0.0])
    )


def ray_surfaces(m: mujoco.MjModel) -> tuple[np.recarray, bool]:
    """The surfaces of ``m`` for :func:`quadsim.physics.kernels.surface_ray`: (G,)
    :data:`quadsim.physics.kernels.SURFACE` records (every upright deck box, hidden ones
    marked, and every visible plane fixed in the world), and whether they are all the
    geometry a ground-effect ray can hit (module docstring; if not, the plant casts
    ``mj_ray``)."""
    vehicle, deck = m.body("quadrotor").id, m.body("deck").id
    analytic = _deck_joints_standard(m, deck)
    rows = []
    for g in range(m.ngeom):
        body, kind = int(m.geom_bodyid[g]), int(m.geom_type[g])
        if body == vehicle:
            continue
        visible = _visible(m, g)
        upright = np.array_equal(m.geom_quat[g], [1.0, 0.0, 0.0, 0.0])
        if body == deck and kind == mujoco.mjtGeom.mjGEOM_BOX and upright:
            box = kernels.DECK_BOX if visible else kernels.HIDDEN_DECK_BOX
            rows.append((box, m.geom_pos[g], m.geom_size[g], np.zeros((3, 3))))
        elif not visible:
            continue
        elif body == 0 and kind == mujoco.mjtGeom.mjGEOM_PLANE:
            mat = np.zeros(9)
            mujoco.mju_quat2Mat(mat, m.geom_quat[g])
            rows.append((kernels.PLANE, m.geom_pos[g], m.geom_size[g], mat.reshape(3, 3)))
        else:
            analytic = False
    surfaces = kernels.records(kernels.SURFACE, len(rows))
    for g, row in enumerate(rows):
        surfaces[g] = row
    return surfaces, analytic


class GroundEffect:
    """Per-rotor ground effect of one :class:`quadsim.physics.world.World` (N = 1 of the
    plant's kernels; for studies and tests of the model).

    Parameters
    ----------
    world:
        The world whose vehicle it acts on (reads sites ``rotor_1..4`` and geom ``prop_1``).
    spec:
        Radius, clip and cut-off (``enabled`` is the caller's business).
    """

    def __init__(self, world: World, spec: GroundEffectSpec | None = None):
        model = world.model
        spec = GroundEffectSpec() if spec is None else spec
        self.spec = spec
        self.rotor_radius = rotor_radius(model, spec)
        self._sites = np.array([model.site(f"rotor_{i}").id for i in range(1, 5)])
        self._body = model.body("quadrotor").id
        self._geomid = np.zeros(1, dtype=np.int32)
        self._qadr = world.vehicle_qpos_adr
        self._site_pos = model.site_pos[self._sites][None].copy()
        reach = float(np.max(np.linalg.norm(model.site_pos[self._sites], axis=1)))
        self._clear_height = reach + spec.max_height + RAY_MARGIN
        """m: the COM this far above :meth:`World.obstacle_top` puts every rotor out of reach."""

    def out_of_reach(self, world: World) -> bool:
        """Whether every rotor is certainly more than ``max_height`` above every surface now
        (then all factors are exactly 1; module docstring). Reads ``qpos`` only."""
        return world.data.qpos[self._qadr + 2] - self._clear_height > world.obstacle_top()

    def _rays(self, world: World) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(1, 4, 3) rotor sites, (1, 3) body z axis, (1, 4) ray lengths (-1: no hit)."""
        model, data = world.model, world.data
        sites, axis = np.zeros((1, 4, 3)), np.zeros((1, 3))
        kernels.rotor_rays(data.qpos[None], self._qadr, self._site_pos, sites, axis)
        mujoco.mj_kinematics(model, data)
        dist = np.array(
            [
                [
                    mujoco.mj_ray(model, data, p, -axis[0], None, 1, self._body, self._geomid)
                    for p in sites[0]
                ]
            ]
        )
        return sites, axis, dist

    def heights(self, world: World) -> np.ndarray:
        """Distance (m) from each rotor site along -body z to the first surface, shape (4,);
        ``inf`` where the ray hits nothing."""
        dist = self._rays(world)[2][0]
        return np.where(dist >= 0.0, dist, np.inf)

    def factors(self, world: World) -> np.ndarray:
        """``T_ge / T`` of each rotor now, shape (4,)."""
        s = self.spec
        return thrust_factor(
            self.heights(world),
            self.rotor_radius,
            max_factor=s.max_factor,
            max_height=s.max_height,
        )

    def wrench(self, world: World, rotor_forces: ArrayLike) -> np.ndarray:
        """Extra thrust of the four rotors as a world-frame wrench at the COM, shape (6,):
        ``sum_i dT_i b3`` and ``sum_i (p_i - p_com) x dT_i b3`` with ``dT_i = T_i (f_i - 1)``
        and ``b3`` the body z axis (:func:`quadsim.physics.kernels.ground_effect_wrench`).
        Zeros, without casting rays, when :meth:`out_of_reach`."""
        out = np.zeros((1, 6))
        if self.out_of_reach(world):
            return out[0]
        s = self.spec
        sites, axis, dist = self._rays(world)
        kernels.ground_effect_wrench(
            dist, np.asarray(rotor_forces, dtype=float)[None], world.data.qpos[None],
            self._qadr, sites, axis, np.array([self.rotor_radius]), np.array([s.max_factor]),
            np.array([s.max_height]), np.zeros(1, dtype=np.int64), out,
        )  # fmt: skip
        return out[0]
