"""Raw ``mj_step`` on the closed loop's own trajectory: what MuJoCo alone costs for a run.

:func:`record` flies a scenario (period by period from Python, which gives the same floats
as the compiled path) and keeps, before every physics step, everything the loop writes
into the ``MjData``: ``ctrl``, ``qfrc_applied``, ``xfrc_applied`` and the deck joints'
``qpos``/``qvel`` (the deck is driven through its joints; the model has no mocap body).
:func:`replay_rate` restores the initial integration state and times a compiled loop that
only writes those inputs and calls ``mj_step`` (at its address, as the compiled loop
does): the same contacts, solver iterations and trajectory as the run, without the
loop's own work. The run's wall time less the replay's is the loop's overhead.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numba
import numpy as np

from quadsim.config.scenario import Scenario
from quadsim.sim.compiled_loop import mj_step_address, mj_step_at
from quadsim.sim.controller_factory import build_scenario_step_controller
from quadsim.sim.loop import Loop

__all__ = ["Trajectory", "record", "replay_rate"]


@dataclass(frozen=True)
class Trajectory:
    """The inputs of every physics step of one run (K steps) and where it started."""

    model: mujoco.MjModel
    state: np.ndarray
    """The integration state (``mjSTATE_INTEGRATION``) before the first step."""
    ctrl: np.ndarray
    """(K, nu)"""
    qfrc_applied: np.ndarray
    """(K, nv)"""
    xfrc_applied: np.ndarray
    """(K, nbody, 6)"""
    joints: np.ndarray
    """(K, 6) the deck joints' qpos (3) and qvel (3)"""
    deck_qpos: np.ndarray
    """(3,) qpos addresses of the deck joints"""
    deck_dof: np.ndarray
    """(3,) dof addresses of the deck joints"""
    final_qpos: np.ndarray
    """``qpos`` after the last step (the replay must end there)"""


class _Stepped:
    """The compiled cascade behind a plain step controller: the loop's Python path, whose
    physics steps :func:`record` can see."""

    def __init__(self, inner: Any):
        self.inner = inner
        self.dt, self.n_worlds = inner.dt, inner.n_worlds
        self.internal_names = inner.internal_names
        self.internals_view = inner.internals_view
        self.reset, self.step, self.internals = inner.reset, inner.step, inner.internals


def record(scenario: Scenario) -> Trajectory:
    """Fly ``scenario`` once and keep every physics step's inputs (module docstring)."""
    loop = Loop([scenario], _Stepped(build_scenario_step_controller([scenario])))
    backend = loop.plant.backend
    model, data = backend.model, backend.data
    deck_qpos = np.array([model.joint(f"deck_{n}").qposadr[0] for n in ("heave", "roll", "pitch")])
    deck_dof = np.array([model.joint(f"deck_{n}").dofadr[0] for n in ("heave", "roll", "pitch")])
    size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION)
    state = np.zeros(size)
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("ctrl", "qfrc", "xfrc", "joints")}
    step = backend.step

    def recorded(ids: np.ndarray) -> None:
        if not rows["ctrl"]:
            mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        rows["ctrl"].append(data.ctrl.copy())
        rows["qfrc"].append(data.qfrc_applied.copy())
        rows["xfrc"].append(data.xfrc_applied.copy())
        rows["joints"].append(np.concatenate([data.qpos[deck_qpos], data.qvel[deck_dof]]))
        step(ids)

    backend.step = recorded
    loop.run()
    return Trajectory(
        model=model,
        state=state,
        ctrl=np.array(rows["ctrl"]),
        qfrc_applied=np.array(rows["qfrc"]),
        xfrc_applied=np.array(rows["xfrc"]),
        joints=np.array(rows["joints"]),
        deck_qpos=deck_qpos,
        deck_dof=deck_dof,
        final_qpos=data.qpos.copy(),
    )


@numba.njit(cache=True)
def _replay(
    step_fn: int,
    model: int,
    data: int,
    qpos: np.ndarray,
    qvel: np.ndarray,
    ctrl: np.ndarray,
    qfrc_applied: np.ndarray,
    xfrc_applied: np.ndarray,
    trajectory: tuple,
) -> None:
    """Write each step's inputs and call ``mj_step``."""
    ctrls, qfrcs, xfrcs, joints, deck_qpos, deck_dof = trajectory
    for k in range(ctrls.shape[0]):
        ctrl[:] = ctrls[k]
        qfrc_applied[:] = qfrcs[k]
        xfrc_applied[:] = xfrcs[k]
        for a in range(3):
            qpos[deck_qpos[a]] = joints[k, a]
            qvel[deck_dof[a]] = joints[k, 3 + a]
        mj_step_at(step_fn, model, data)


def replay_rate(trajectory: Trajectory, clock: Callable[[], float] = time.perf_counter) -> float:
    """Steps/s of ``mj_step`` replaying ``trajectory`` in a compiled loop (module
    docstring), timed by ``clock`` (wall time; ``time.thread_time`` for CPU time); raises
    if the replay does not end where the run ended."""
    tr = trajectory
    data = mujoco.MjData(tr.model)
    mujoco.mj_setState(tr.model, data, tr.state, mujoco.mjtState.mjSTATE_INTEGRATION)
    address = mj_step_address()
    if address is None:
        raise RuntimeError("mj_step was not found in the MuJoCo library")
    steps = (tr.ctrl, tr.qfrc_applied, tr.xfrc_applied, tr.joints)
    fields = (data.qpos, data.qvel, data.ctrl, data.qfrc_applied, data.xfrc_applied)
    pointers = (address, tr.model._address, data._address)
    none = tuple(a[:0] for a in steps)  # loads (or compiles) the loop outside the timing
    _replay(*pointers, *fields, (*none, tr.deck_qpos, tr.deck_dof))
    t0 = clock()
    _replay(*pointers, *fields, (*steps, tr.deck_qpos, tr.deck_dof))
    wall = clock() - t0
    if not np.allclose(data.qpos, tr.final_qpos, rtol=0.0, atol=1e-9):
        raise AssertionError("the replay left the recorded trajectory")
    return len(tr.ctrl) / wall
