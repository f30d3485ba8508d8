"""Where a single run's time goes, part by part: ``python -m bench.parts [--base NAME]``.

One rbf-adrc run (``--duration`` s) of the base scenario, in this process, thread CPU time
(less sensitive to a shared machine's load than wall time), best of ``--repeat``:

* the run's phases: controller and loop set-up, the time tables (deck motion,
  disturbances, reference), the compiled chunks (:func:`quadsim.sim.compiled_loop.run_periods`);
* ``mj_step`` replaying the run's own inputs (:mod:`bench.replay`) and, for scale, at
  constant hover thrust in free flight;
* the cost of each part of a compiled period: :func:`run_periods` with that part done
  ``EXTRA`` more times per period (the parts write the same values again, so the
  trajectory is the run's), less the plain run, over ``EXTRA``. The parts: ``observe``
  (true state, noise, reference), ``cascade`` (the controller, on copies of its state),
  ``act`` (actuators, deck drive, disturbance and ground-effect wrench, telemetry row),
  within it ``before_step`` (the deck drive and wrench) and ``record`` (the telemetry
  row and internals), and ``after_step`` (contact forces, lift-off, health).

:func:`_variant` is :func:`quadsim.sim.compiled_loop.run_periods` with those repeats (the
same calls in the same order; faults left out: the base scenarios have none).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import mujoco
import numba
import numpy as np

from bench import replay
from bench.run import _scenario
from controllers.kernel import cascade
from quadsim.physics import kernels
from quadsim.physics.from_scenario import scenario_world, vehicle_params
from quadsim.sim import plant as plant_module
from quadsim.sim.compiled_loop import mj_step_at
from quadsim.sim.controller_factory import build_scenario_step_controller
from quadsim.sim.loop import Loop

__all__ = ["PARTS", "main", "measure"]

PARTS = ("observe", "cascade", "act", "before_step", "record", "after_step")
"""What :func:`_variant` can repeat, in the order of its ``extra`` counts."""

EXTRA = 4
"""Extra calls of a part per period when its cost is measured."""


@numba.njit
def _variant(
    k0, k1, kt, timing, noise, step, warnings, controller, faults, observed, mj, plant,
    recording, extra,
):  # fmt: skip
    """:func:`quadsim.sim.compiled_loop.run_periods` with part ``p`` (:data:`PARTS`) done
    ``extra[p]`` more times per period."""
    dt, h, substeps, health_every, every = timing
    samples, j0, stride = noise
    P, S, F, forces, internals, recorded = controller
    commands = kernels.Commands(forces, forces, recorded)
    measured, reference = observed.measured, observed.reference
    S2, F2, forces2, internals2 = S.copy(), F.copy(), forces.copy(), internals.copy()
    for k in range(k0, k1):
        kk = k - kt
        for _ in range(1 + extra[0]):
            kernels.observe(kk, j0 + (k - k0) * stride, samples, mj, plant, observed)
        t = k * dt
        for _ in range(extra[1]):
            S2[:] = S
            F2[:] = F
            cascade.step(t, measured, reference, P, S2, F2, forces2, internals2)
        cascade.step(t, measured, reference, P, S, F, forces, internals)
        r = k // every if k % every == 0 else -1
        for _ in range(1 + extra[2]):
            out = kernels.act(k, t, kk, r, commands, observed, mj, plant, recording)
        for _ in range(extra[3]):
            kernels._before_step(0, kk, mj, plant)
        for _ in range(extra[4] if r >= 0 else 0):
            kernels._record(r, 0, t, kk, commands, observed, mj, plant, recording)
        if out != 0:
            return k, 1 | (out << 1)
        envelope = k % health_every == 0
        for j in range(substeps):
            mj_step_at(step.function, step.model, step.data)
            last = j == substeps - 1
            seen = warnings.none
            if envelope and last:
                warned = False
                for w in range(warnings.number.shape[0]):
                    warned = warned or warnings.number[w] != 0
                warnings.seen[0] = warned
                seen = warnings.seen
            for _ in range(1 + extra[5]):
                out = kernels.after_step(j, last, t + j * h + h, kk, envelope, seen, mj, plant)
        if out & 1:
            return k, 2
    return k1 - 1, 0


def _cpu(f: Callable[[], Any]) -> float:
    t0 = time.thread_time()
    f()
    return time.thread_time() - t0


def _timed_run(scenario, extra: tuple[int, ...]) -> dict[str, float]:
    """Thread CPU seconds of one run's phases, its compiled chunks run by :func:`_variant`."""
    spent = {"setup": 0.0, "tables": 0.0, "compiled": 0.0}
    t0 = time.thread_time()
    loop = Loop([scenario], build_scenario_step_controller([scenario]))
    spent["setup"] = time.thread_time() - t0
    load, chunk = loop.plant.load_tables, loop.plant.run_periods

    def tables(k: int) -> Any:
        t = time.thread_time()
        out = load(k)
        spent["tables"] += time.thread_time() - t
        return out

    def chunked(*args: Any) -> Any:
        t, loaded = time.thread_time(), spent["tables"]
        out = chunk(*args)  # loads the next table itself when a chunk starts one
        spent["compiled"] += time.thread_time() - t - (spent["tables"] - loaded)
        return out

    loop.plant.load_tables, loop.plant.run_periods = tables, chunked
    original = plant_module.compiled_loop.run_periods
    plant_module.compiled_loop.run_periods = lambda *a: _variant(*a, extra)
    try:
        t0 = time.thread_time()
        loop.run()
        spent["total"] = spent["setup"] + time.thread_time() - t0
    finally:
        plant_module.compiled_loop.run_periods = original
    return spent


def measure(base: str = "tilted_deck", duration: float = 5.0, repeat: int = 5) -> dict:
    """The table of the module docstring as a dict (microseconds per physics step)."""
    scenario = _scenario(base, duration, "rbf-adrc")
    steps = scenario.n_control_steps * scenario.physics_steps_per_control
    plain = (0,) * len(PARTS)
    variants = {"plain": plain}
    for p, name in enumerate(PARTS):
        variants[name] = tuple(EXTRA if q == p else 0 for q in range(len(PARTS)))
    trajectory = replay.record(scenario)
    world = scenario_world(scenario)
    world.set_rotor_forces([vehicle_params(scenario).hover_thrust] * 4)
    for extra in variants.values():
        _timed_run(scenario, extra)  # compile the variants outside the timing
    best: dict[str, dict[str, float]] = {}
    replayed, raw = np.inf, np.inf
    for _ in range(repeat):
        for name, extra in variants.items():
            got = _timed_run(scenario, extra)
            if name not in best or got["total"] < best[name]["total"]:
                best[name] = got
        replayed = min(replayed, steps / replay.replay_rate(trajectory, time.thread_time))
        data = mujoco.MjData(world.model)
        mujoco.mj_copyData(data, world.model, world.data)
        raw = min(raw, _cpu(lambda d=data: mujoco.mj_step(world.model, d, nstep=steps)))
    us = 1e6 / steps
    run = {k: v * us for k, v in best["plain"].items()}
    return {
        "base": base,
        "duration_s": duration,
        "run_us_per_step": run,
        "mj_step_replay_us": replayed * us,
        "mj_step_free_hover_us": raw * us,
        "parts_us_per_call": {
            name: (best[name]["compiled"] - best["plain"]["compiled"]) * us / EXTRA
            for name in PARTS
        },
    }


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    p = argparse.ArgumentParser(prog="python -m bench.parts", description=__doc__.split("\n")[0])
    p.add_argument("--base", default="tilted_deck", help="scenario (name or path)")
    p.add_argument("--duration", type=float, default=5.0, help="s simulated per run")
    p.add_argument("--repeat", type=int, default=5, help="best of this many")
    a = p.parse_args(argv)
    r = measure(a.base, a.duration, a.repeat)
    run = r["run_us_per_step"]
    print(f"{r['base']}, rbf-adrc, {r['duration_s']:g} s; thread CPU us per physics step")
    print(
        f"run {run['total']:.1f} = set-up {run['setup']:.1f} + time tables "
        f"{run['tables']:.1f} + compiled chunks {run['compiled']:.1f} (+ the rest "
        f"{run['total'] - run['setup'] - run['tables'] - run['compiled']:.1f})"
    )
    print(
        f"mj_step replaying the run {r['mj_step_replay_us']:.1f}; at hover thrust in free "
        f"flight {r['mj_step_free_hover_us']:.1f}"
    )
    print(
        f"compiled chunks less the replay: {run['compiled'] - r['mj_step_replay_us']:.1f}; "
        "per call:"
    )
    for name, cost in r["parts_us_per_call"].items():
        print(f"  {name:<12}{cost:6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
