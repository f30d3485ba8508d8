"""Micro-benchmark: controller cost per world-step, vectorised batch vs scalar per world.

``python -m bench.batched_controller [--controller NAME] [--parameters SET] [--steps K]
[--sizes 1,16,256,1024]`` times ``update`` + ``internals`` of
:class:`controllers.batched_cascade.BatchedCascade` for N worlds hovering near their set
points (measurement noise, some worlds saturating), and of one scalar
:class:`controllers.cascade.QuadrotorCascade` on the same signals, and prints microseconds
per world-step (wall-clock, best of ``--repeat``; no MuJoCo involved).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from controllers.batch_interface import BatchMeasurement, BatchReference
from controllers.batched_cascade import build_batched_controller
from controllers.config import load_parameter_set
from controllers.registry import build_controller
from controllers.vehicle import VehicleParams

__all__ = ["main"]

DT = 0.001  # s


def _signals(n: int, steps: int, seed: int = 0) -> list[tuple[BatchMeasurement, BatchReference]]:
    rng = np.random.default_rng(seed)
    offsets = rng.uniform(-1.0, 1.0, (n, 3))
    out = []
    for _ in range(steps):
        m = BatchMeasurement(
            position=offsets + 0.01 * rng.standard_normal((n, 3)),
            velocity=0.01 * rng.standard_normal((n, 3)),
            euler=0.02 * rng.standard_normal((n, 3)),
            euler_rates=0.05 * rng.standard_normal((n, 3)),
            body_rates=0.05 * rng.standard_normal((n, 3)),
        )
        out.append((m, BatchReference(position=np.tile([0.0, 0.0, 1.0], (n, 1)), yaw=np.zeros(n))))
    return out


def _time(controller, signals, repeat: int) -> float:
    """Best wall time, s, of one pass of update + internals over ``signals``."""
    best = float("inf")
    for _ in range(repeat):
        controller.reset(*signals[0])
        t0 = time.perf_counter()
        for k, (m, r) in enumerate(signals):
            controller.update(k * DT, m, r)
            controller.internals()
        best = min(best, time.perf_counter() - t0)
    return best


def _world(signals, i: int):
    return [(m.world(i), r.world(i)) for m, r in signals]


def main(argv: list[str] | None = None) -> int:
    """Print the table; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m bench.batched_controller")
    parser.add_argument("--controller", default="rbf-adrc")
    parser.add_argument("--parameters", default="tuned")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", default="1,16,256,1024")
    args = parser.parse_args(argv)
    ps = load_parameter_set(args.parameters)
    params = VehicleParams()
    limits = {"thrust_min": 0.0, "thrust_max": 9.8}
    scalar = build_controller(args.controller, params=params, parameter_set=ps, dt=DT, **limits)
    one = _signals(1, args.steps)
    scalar_us = _time(scalar, _world(one, 0), args.repeat) / args.steps * 1e6
    print(f"{args.controller} / {args.parameters}, {args.steps} steps, best of {args.repeat}")
    print(f"scalar QuadrotorCascade: {scalar_us:8.2f} us per world-step")
    print(f"{'N':>6} {'us/step':>10} {'us/world-step':>14} {'speed-up':>9}")
    for n in (int(s) for s in args.sizes.split(",")):
        batched = build_batched_controller(
            args.controller, n_worlds=n, params=params, parameter_set=ps, dt=DT, **limits
        )
        step_us = _time(batched, _signals(n, args.steps), args.repeat) / args.steps * 1e6
        per_world = step_us / n
        print(f"{n:>6} {step_us:>10.1f} {per_world:>14.2f} {scalar_us / per_world:>8.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
