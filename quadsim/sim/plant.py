"""The plant: N worlds of physics, everything between the rotor commands and the state.

One :class:`Plant` holds, for N >= 1 worlds (arrays with a leading world axis): the
MuJoCo state (:mod:`quadsim.sim.backends`: one ``MjData`` or a ``mujoco.batch.Batch``),
the deck drive, the disturbances and the reference as time tables
(:class:`quadsim.sim.tables.TimeTables`), the ground effect, the deck contact force, the
lift-off detector and the health checks. Its per-step arithmetic is
:mod:`quadsim.physics.kernels` (compiled once, the same for either backend).

Per control period the loop calls :meth:`Plant.observe` (measurement and reference),
:meth:`Plant.act` (actuators, telemetry row, the first physics step prepared: deck joints,
disturbance plus ground-effect wrench) and :meth:`Plant.advance` (the physics steps of the
worlds still alive, after each the deck and floor contact forces, the lift-off detectors
and the next step's preparation; after the last the health checks): three compiled calls
(:func:`kernels.observe`, :func:`kernels.act`, :func:`kernels.after_step`) on arrays bound
once, plus ``mj_step`` / ``Batch.step``. Their packed columns are the ``kernels.P_*``
(:attr:`Plant.params`), ``S_*`` (:attr:`Plant.state`), ``F_*`` (:attr:`Plant.flags`) and
``I_*`` (:attr:`Plant.index`) constants.
"""

from __future__ import annotations

import copy
import math
from collections import OrderedDict
from collections.abc import Sequence

import mujoco
import numpy as np

from quadsim import seeding
from quadsim.config.scenario import Scenario
from quadsim.physics import kernels
from quadsim.physics.aerodynamics import coefficients
from quadsim.physics.from_scenario import (
    build_deck_motion,
    model_key,
    scenario_world,
    true_vehicle_params,
)
from quadsim.physics.ground_effect import RAY_MARGIN, ray_surfaces, rotor_radius
from quadsim.physics.sensors import SensorBank
from quadsim.physics.world import World
from quadsim.sim import compiled_loop
from quadsim.sim.backends import BatchBackend, DataBackend
from quadsim.sim.result import RunStatus
from quadsim.sim.tables import TABLE_PERIODS, TimeTables
from quadsim.sim.telemetry import Recorder

__all__ = ["HEALTH_CHECK_EVERY", "MODELS_KEPT", "Failure", "Plant", "compiled_model"]

HEALTH_CHECK_EVERY = 10
"""Controller periods between envelope and warning checks (finite-state checks run every
period)."""

_MJ_STEP = compiled_loop.mj_step_address()

Failure = tuple[int, RunStatus, str]
"""(world, status, reason quoting the limit crossed)."""

MODELS_KEPT = 8
"""Compiled models :func:`compiled_model` keeps per process (the most recently used)."""

_models: OrderedDict[str, mujoco.MjModel] = OrderedDict()


def compiled_model(scenario: Scenario) -> mujoco.MjModel:
    """A copy (``mj_copyModel``) of the scenario's compiled model, each plant its own.

    The model is compiled (:func:`quadsim.physics.from_scenario.scenario_world`, tens of
    ms) once per process and :func:`quadsim.physics.from_scenario.model_key`; the last
    :data:`MODELS_KEPT` are kept, so the runs of a sweep, a comparison or an
    environment's resets compile each model once, and a copy costs a few ms.
    """
    key = model_key(scenario)
    model = _models.pop(key, None)
    if model is None:
        model = scenario_world(scenario).model
    _models[key] = model
    while len(_models) > MODELS_KEPT:
        _models.popitem(last=False)
    return copy.copy(model)


def deck_mass_index(model: mujoco.MjModel, dofs: np.ndarray) -> np.ndarray:
    """Addresses in ``data.M`` (lower-triangle CSR) of the (3, 3) deck block, -1 at its
    structural zeros."""
    index = np.full((len(dofs), len(dofs)), -1, dtype=np.int64)
    for a, da in enumerate(dofs.tolist()):
        for b, db in enumerate(dofs.tolist()):
            row, col = max(da, db), min(da, db)
            start = model.M_rowadr[row]
            cols = model.M_colind[start : start + model.M_rownnz[row]].tolist()
            if col in cols:
                index[a, b] = start + cols.index(col)
    return index


def _initial_world(scenario: Scenario, world: World, deck) -> np.ndarray:
    """Put ``world`` in the scenario's initial deck and vehicle pose; returns the (3,)
    world point its reference is relative to."""
    s = scenario
    world.drive_deck(deck, 0.0)
    if s.initial.on_deck:
        world.place_vehicle_on_deck(yaw=math.radians(s.initial.euler_deg[2]))
    else:
        world.set_vehicle_pose(
            np.array(s.initial.position), np.radians(np.array(s.initial.euler_deg))
        )
    relative = s.reference.relative_to
    if relative == "start":
        return world.data.qpos[world.vehicle_qpos_adr : world.vehicle_qpos_adr + 3].copy()
    if relative in ("deck", "deck_tracked"):
        return world.deck_surface_pose()[0].copy()
    return np.zeros(3)


def _shared_period(scenarios: Sequence[Scenario]) -> tuple[float, float]:
    first = scenarios[0]
    for s in scenarios:
        if s.control_dt != first.control_dt or s.physics.timestep != first.physics.timestep:
            raise ValueError(
                f"every world of one plant must share the control period and physics step: "
                f"{s.name} has {s.control_dt:g} s / {s.physics.timestep:g} s, {first.name} "
                f"{first.control_dt:g} s / {first.physics.timestep:g} s; run them separately"
            )
    return first.control_dt, first.physics.timestep


class Plant:
    """The physics of N worlds, one per scenario, stepped together.

    Parameters
    ----------
    scenarios:
        One validated scenario per world; they must share the control period and physics
        step, and (for N > 1) compile to models of one MjData layout (seeds, deck motion,
        disturbances, sensors, faults, vehicle errors and durations may differ).
    batch:
        Step the worlds with ``mujoco.batch.Batch`` (default: for N > 1); ``False`` needs
        N = 1 and steps one ``MjData`` (:attr:`world`).
    nthread:
        Threads of the batch (0: all CPUs).
    """

    def __init__(
        self, scenarios: Sequence[Scenario], *, batch: bool | None = None, nthread: int = 0
    ):
        if not scenarios:
            raise ValueError("a plant needs at least one scenario")
        self.scenarios = tuple(scenarios)
        n = self.n = len(scenarios)
        self.dt, self.h = _shared_period(scenarios)
        self.substeps = scenarios[0].physics_steps_per_control
        batch = n > 1 if batch is None else batch
        if not batch and n > 1:
            raise ValueError(f"{n} worlds need the batch backend (batch=True)")
        models: dict[str, mujoco.MjModel] = {}
        worlds = []
        for s in scenarios:
            key = model_key(s)
            if key not in models:
                models[key] = compiled_model(s)
            worlds.append(World(models[key]))
        self.decks = [
            build_deck_motion(s.deck, seeding.stream(s.seed, seeding.DECK)) for s in scenarios
        ]
        self.disturbances = [_bound_disturbances(s) for s in scenarios]
        self.origin = np.array(
            [_initial_world(s, w, d) for s, w, d in zip(scenarios, worlds, self.decks, strict=True)]
        )
        self.world: World | None = None if batch else worlds[0]
        """The single backend's world (None for a batch)."""
        self.backend = BatchBackend(worlds, nthread) if batch else DataBackend(worlds[0])
        self.n_steps = np.array([s.n_control_steps for s in scenarios])
        self._constants(worlds[0].model, [w.model for w in worlds])
        self.state = np.zeros((n, kernels.STATE_WIDTH))
        """(N, STATE_WIDTH) float state (``kernels.S_*``)."""
        self.state[:, kernels.S_LOW_SINCE] = np.nan
        self.state[:, kernels.S_LIFTOFF_TIME] = np.nan
        self.flags = np.zeros((n, kernels.FLAG_WIDTH), dtype=np.int64)
        """(N, FLAG_WIDTH) int state (``kernels.F_*``)."""
        self._read_contacts()
        self.tables: TimeTables | None = None
        self._no_warning = np.zeros(n, dtype=bool)
        self._warned = np.zeros(n, dtype=bool)
        self._ids = np.arange(n)
        self._bound: tuple | None = None

    def _constants(self, model: mujoco.MjModel, models: list[mujoco.MjModel]) -> None:
        """Addresses (shared: one MjData layout) into :attr:`index`, per-world numbers into
        :attr:`params` (N, PARAM_WIDTH), the ray geometry into :attr:`surfaces`."""
        k, sc = kernels, self.scenarios
        root = model.joint("root")
        self.qadr, self.vadr = int(root.qposadr[0]), int(root.dofadr[0])
        names = ("heave", "roll", "pitch")
        deck_qpos = [model.joint(f"deck_{n}").qposadr[0] for n in names]
        deck_dof = np.array([model.joint(f"deck_{n}").dofadr[0] for n in names])
        self.actuators = np.array([model.actuator(f"rotor_{i}").id for i in range(1, 5)])
        self.body = model.body("quadrotor").id
        surfaces = [ray_surfaces(m) for m in models]
        self.analytic = all(a for _, a in surfaces)
        """Whether the ground-effect rays are intersected in the kernel (else ``mj_ray``)."""
        index = np.zeros(k.INDEX_WIDTH, dtype=np.int64)
        index[[k.I_QADR, k.I_VADR, k.I_BODY, k.I_ANALYTIC]] = (
            self.qadr, self.vadr, self.body, int(self.analytic)
        )  # fmt: skip
        index[k.I_DECK_QPOS : k.I_DECK_QPOS + 3] = deck_qpos
        index[k.I_DECK_DOF : k.I_DECK_DOF + 3] = deck_dof
        index[k.I_ACTUATOR : k.I_ACTUATOR + 4] = self.actuators
        index[k.I_MASS : k.I_MASS + 9] = deck_mass_index(model, deck_dof).ravel()
        self.index = index
        """(INDEX_WIDTH,) int64 addresses (``kernels.I_*``)."""
        deck_body = model.body("deck").id
        sites = [model.site(f"rotor_{i}").id for i in range(1, 5)]
        bounds = [World.obstacle_bounds(m) for m in models]
        self.site_pos = np.array([m.site_pos[sites] for m in models])
        ge = [s.vehicle.ground_effect for s in sc]
        reach = np.linalg.norm(self.site_pos, axis=2).max(axis=1)
        p = self.params = np.zeros((self.n, k.PARAM_WIDTH))
        """(N, PARAM_WIDTH) per-world constants (``kernels.P_*``)."""
        p[:, k.P_THRESHOLD] = [s.liftoff.threshold for s in sc]
        p[:, k.P_HOLD_TIME] = [s.liftoff.hold_time for s in sc]
        p[:, k.P_MAX_DISTANCE] = [s.envelope.max_distance for s in sc]
        p[:, k.P_MAX_SPEED] = [s.envelope.max_speed for s in sc]
        p[:, k.P_DECK_ENABLED] = [s.deck.enabled for s in sc]
        p[:, k.P_DECK_Z0] = [m.body_pos[deck_body, 2] for m in models]
        p[:, k.P_DECK_XY : k.P_DECK_XY + 2] = [m.body_pos[deck_body, :2] for m in models]
        p[:, k.P_STATIC_TOP] = [b[0] for b in bounds]
        p[:, k.P_DECK_REACH] = [b[2] for b in bounds]
        p[:, k.P_GROUND_EFFECT] = [g.enabled for g in ge]
        p[:, k.P_ROTOR_RADIUS] = [rotor_radius(m, g) for m, g in zip(models, ge, strict=True)]
        p[:, k.P_MAX_FACTOR] = [g.max_factor for g in ge]
        p[:, k.P_MAX_HEIGHT] = [g.max_height for g in ge]
        p[:, k.P_CLEAR_HEIGHT] = reach + p[:, k.P_MAX_HEIGHT] + RAY_MARGIN
        p[:, k.P_N_STEPS] = self.n_steps
        p[:, k.P_ORIGIN : k.P_ORIGIN + 3] = self.origin
        for i, s in enumerate(sc):
            vehicle = true_vehicle_params(s)
            p[i, k.P_SCALE : k.P_SCALE + 6] = [vehicle.mass] * 3 + list(vehicle.inertia)
            p[i, k.P_AERODYNAMICS] = s.vehicle.aerodynamics.enabled
            p[i, k.P_AERO : k.P_AERO + 4] = coefficients(s.vehicle.aerodynamics)[0]
        count = max(len(rows) for rows, _ in surfaces)
        self.surfaces = np.zeros((self.n, count, k.SURFACE_WIDTH))
        """(N, G, SURFACE_WIDTH) what the ground-effect rays can hit (``kernels.G_*``)."""
        for i, (rows, _) in enumerate(surfaces):
            self.surfaces[i, : len(rows)] = rows

    # ---------------------------------------------------------------- reading
    @property
    def qpos(self) -> np.ndarray:
        """(N, nq) live generalized positions."""
        return self.backend.qpos

    @property
    def airborne(self) -> np.ndarray:
        """(N,) bool: the lift-off detectors' state (a new array)."""
        return self.flags[:, kernels.F_AIRBORNE] != 0

    @property
    def liftoff_time(self) -> np.ndarray:
        """(N,) s, start of the window that lifted each world off (NaN: none), a view."""
        return self.state[:, kernels.S_LIFTOFF_TIME]

    @property
    def recontacts(self) -> np.ndarray:
        """(N,) re-contacts after lift-off, a view."""
        return self.flags[:, kernels.F_RECONTACTS]

    @property
    def deck_force(self) -> np.ndarray:
        """(N,) N, deck contact normal force of the most recent physics step, a view."""
        return self.state[:, kernels.S_DECK_FORCE]

    def rotor_forces(self) -> np.ndarray:
        """(N, 4) N, thrust each rotor produced in the most recent step (a new array)."""
        return self.backend.actuator_force[:, self.actuators]

    def load_tables(self, k: int) -> TimeTables:
        """The time tables holding control period ``k`` (the next chunk evaluated when ``k``
        leaves the current one)."""
        t = self.tables
        if t is None or not t.k0 <= k < t.k1:
            t = self.tables = TimeTables(
                self.scenarios, self.decks, self.disturbances, k, k + TABLE_PERIODS
            )
        return t

    def reference(self, k: int) -> np.ndarray:
        """(N, 12) the reference at ``t_k`` in world coordinates (controller contract)."""
        t = self.load_tables(k)
        ref = t.reference[:, k - t.k0].copy()
        ref[:, 0:3] += self.origin
        return ref

    def observe(
        self,
        k: int,
        noise: tuple[np.ndarray, int],
        truth: np.ndarray,
        measured: np.ndarray,
        reference: np.ndarray,
    ) -> None:
        """At ``t_k``: the true state (N, 15) into ``truth``, plus the sensor ``noise``
        (:meth:`quadsim.physics.sensors.SensorBank.next_sample`) where
        ``params[:, P_NOISE]`` into ``measured``, the reference (N, 12) into
        ``reference`` (:func:`kernels.observe`)."""
        b, t = self.backend, self.load_tables(k)
        kernels.observe(
            k - t.k0, noise[1], b.qpos, b.qvel, self.index, self.params, noise[0], truth,
            measured, t.reference, reference,
        )  # fmt: skip

    # ---------------------------------------------------------------- writing
    def act(
        self,
        k: int,
        command: np.ndarray,
        forces: np.ndarray,
        internals: np.ndarray,
        observed: tuple[np.ndarray, np.ndarray, np.ndarray],
        alive: np.ndarray,
        periods: np.ndarray,
        recorder: Recorder,
    ) -> int:
        """Period ``k``'s rotor ``forces`` to the actuators, its telemetry row (the
        ``command``, controller ``internals`` and the ``observed`` truth, measurement and
        reference), ``alive`` and ``periods`` updated and the first physics step prepared
        (:func:`kernels.act`, whose flags it returns)."""
        t = self.load_tables(k)
        if self._bound is None or self._bound[0] is not t:
            self._bind(t, alive, periods, recorder)
        out = kernels.act(
            k, k * self.dt, k - t.k0, recorder.row(k), command, forces, internals, *observed,
            *self._bound[1],
        )  # fmt: skip
        if out & 4:
            self._rays(alive)
        return out

    def advance(self, k: int, alive: np.ndarray) -> list[Failure]:
        """The physics of control period ``k`` for the ``alive`` (N,) worlds, prepared by
        :meth:`act`, then their health checks at ``t_{k+1}``."""
        b, t = self.backend, self.tables
        kk = k - t.k0
        ids, h, t0, step = self._ids, self.h, k * self.dt, b.step
        envelope = k % HEALTH_CHECK_EVERY == 0
        warned = self._no_warning
        last = self.substeps - 1
        for j in range(self.substeps):
            step(ids)
            if b.qfrc_constraint is not self._bound[3]:  # a batch's first step: outputs bound
                self._bind(t, alive, *self._bound[4])
            state, tail = self._bound[2]
            if envelope and j == last:
                warned = b.warned()
            out = kernels.after_step(
                j, j == last, t0 + j * h + h, kk, envelope, *state, warned, *tail
            )
            if out & 4:
                self._rays(alive)
        return self.failures(t0 + self.dt) if out & 1 else []

    def failures(self, t: float) -> list[Failure]:
        """The worlds whose last health checks (at time ``t``) failed, with their reasons."""
        codes = self.flags[:, kernels.F_CODE]
        return [(i, *self._reason(i, int(codes[i]), t)) for i in np.flatnonzero(codes)]

    @property
    def compiled(self) -> bool:
        """Whether :meth:`run_periods` can run this plant (one ``MjData``, the ground effect
        in the kernel, ``mj_step`` found)."""
        return isinstance(self.backend, DataBackend) and self.analytic and _MJ_STEP is not None

    def run_periods(
        self,
        k: int,
        limit: int,
        sensors: SensorBank,
        controller: tuple,
        faults: tuple,
        observed: tuple[np.ndarray, np.ndarray, np.ndarray],
        alive: np.ndarray,
        periods: np.ndarray,
        recorder: Recorder,
    ) -> tuple[int, int]:
        """Control periods ``k`` up to ``limit`` (exclusive; fewer at the end of a table or
        noise chunk) in one compiled call (:func:`quadsim.sim.compiled_loop.run_periods`,
        whose ``(last period, code)`` it returns) for a :attr:`compiled` plant.
        ``controller``: the compiled cascade's (P, S, F, forces, internals) and the
        internals to record; ``faults``: ``quadsim.physics.faults.FaultBank.arrays``."""
        t = self.load_tables(k)
        if self._bound is None or self._bound[0] is not t:
            self._bind(t, alive, periods, recorder)
        noise, j, count, stride = sensors.samples(min(limit, t.k1) - k)
        b = self.backend
        return compiled_loop.run_periods(
            k, k + count, t.k0,
            (self.dt, self.h, self.substeps, HEALTH_CHECK_EVERY, recorder.every),
            (noise, j, stride),
            (_MJ_STEP, b.model._address, b.data._address),
            b.data.warning.number,
            controller,
            faults,
            observed,
            (b.qpos, b.qvel, b.ctrl, b.qfrc_applied, b.xfrc_applied, b.M, b.actuator_force,
             b.qfrc_constraint),
            (t.physics, t.reference, self.index, self.params, self.state, self.flags, alive,
             periods, self.surfaces, self.site_pos, self._no_warning, self._warned),
            (recorder.floats, recorder.times, recorder.airborne, recorder.internals),
        )  # fmt: skip

    def _bind(
        self, t: TimeTables, alive: np.ndarray, periods: np.ndarray, recorder: Recorder
    ) -> None:
        """The array arguments of :func:`kernels.act` and :func:`kernels.after_step` that
        stay the same objects until the tables change (bound once per chunk)."""
        b = self.backend
        physics = (b.qpos, b.qvel, b.ctrl, b.qfrc_applied, b.xfrc_applied, b.M)
        shared = (t.physics, self.index, self.params, self.state, self.flags, alive)
        act = (
            *physics, b.actuator_force, *shared, periods, self.surfaces, self.site_pos,
            recorder.floats, recorder.times, recorder.airborne, recorder.internals,
        )  # fmt: skip
        after = (*physics[:2], b.qfrc_applied, b.xfrc_applied, b.M, b.qfrc_constraint)
        self._bound = (
            t,
            act,
            ((*after, b.actuator_force, *shared), (self.surfaces, self.site_pos)),
            b.qfrc_constraint,
            (periods, recorder),
        )

    def stopped(self, alive: np.ndarray) -> None:
        """Note that ``alive`` changed (the worlds :meth:`advance` steps)."""
        self._ids = np.flatnonzero(alive)

    def _read_contacts(self) -> None:
        b, deck, floor = self.backend, np.zeros(self.n), np.zeros(self.n)
        kernels.contact_forces(
            b.qpos, b.qfrc_constraint, self.vadr, self.index[kernels.I_DECK_QPOS :][:3],
            self.index[kernels.I_DECK_DOF :][:3], self.params[:, kernels.P_DECK_ENABLED] != 0,
            deck, floor,
        )  # fmt: skip
        self.state[:, kernels.S_DECK_FORCE] = deck
        self.state[:, kernels.S_FLOOR_FORCE] = floor

    def _rays(self, alive: np.ndarray) -> None:
        """The ground effect by ``mj_ray`` of the worlds ``state[:, S_NEAR]`` marks (scenes
        :func:`ray_surfaces` does not cover), added to their wrench in ``xfrc_applied``."""
        near = np.flatnonzero(self.state[:, kernels.S_NEAR] != 0.0)
        qpos, p = self.backend.qpos, self.params
        sites, axis = np.zeros((self.n, 4, 3)), np.zeros((self.n, 3))
        kernels.rotor_rays(qpos, self.qadr, self.site_pos, sites, axis)
        dist = self.backend.ray(sites, -axis, near)
        wrench = self.state[:, kernels.S_WRENCH : kernels.S_WRENCH + 6].copy()
        kernels.ground_effect_wrench(
            dist, self.rotor_forces(), qpos, self.qadr, sites, axis,
            p[:, kernels.P_ROTOR_RADIUS].copy(), p[:, kernels.P_MAX_FACTOR].copy(),
            p[:, kernels.P_MAX_HEIGHT].copy(), near, wrench,
        )  # fmt: skip
        self.state[:, kernels.S_WRENCH : kernels.S_WRENCH + 6] = wrench
        self.backend.xfrc_applied[near, self.body] = wrench[near]

    # ----------------------------------------------------------------- health
    def _reason(self, i: int, code: int, t: float) -> tuple[RunStatus, str]:
        if code == 1:
            return RunStatus.DIVERGED, f"the state became non-finite at t = {t:.3f} s"
        if code == 2:
            return RunStatus.DIVERGED, (
                f"left the flight envelope at t = {t:.3f} s: distance from the origin "
                f"{self.state[i, kernels.S_DISTANCE]:.1f} m > envelope.max_distance = "
                f"{self.params[i, kernels.P_MAX_DISTANCE]:g} m"
            )
        if code == 3:
            return RunStatus.DIVERGED, (
                f"left the flight envelope at t = {t:.3f} s: speed "
                f"{self.state[i, kernels.S_SPEED]:.1f} m/s > envelope.max_speed = "
                f"{self.params[i, kernels.P_MAX_SPEED]:g} m/s"
            )
        if code == 4:
            text = self.backend.warning_text(i)
            return RunStatus.DIVERGED, f"MuJoCo raised warnings by t = {t:.3f} s: {text}"
        if code == 5:
            return RunStatus.CRASHED, f"struck the floor at t = {t:.3f} s after lift-off"
        z = float(self.backend.qpos[i, self.qadr + 2])
        return RunStatus.CRASHED, f"went through the floor at t = {t:.3f} s (COM at z = {z:.2f} m)"


def _bound_disturbances(scenario: Scenario) -> tuple:
    """The scenario's disturbances bound to its true vehicle and its seed's streams (and,
    with ``vehicle.aerodynamics`` on, ``aerodynamics=True``: only then, so user types
    written before the keyword still bind)."""
    params = true_vehicle_params(scenario)
    inertia = np.array(params.inertia)
    aero = {"aerodynamics": True} if scenario.vehicle.aerodynamics.enabled else {}
    return tuple(
        d.bind(
            mass=params.mass,
            inertia=inertia,
            rng=seeding.stream(scenario.seed, seeding.disturbance_stream(i)),
            duration=scenario.duration,
            timestep=scenario.physics.timestep,
            **aero,
        )
        for i, d in enumerate(scenario.disturbances)
    )
