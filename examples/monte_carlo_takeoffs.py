"""Monte Carlo take-offs: many seeds of the heaving offshore deck in one vectorised batch.

``quadsim.run_many`` steps one world per seed together (one ``mujoco.batch`` loop, the
vectorised RBF-ADRC cascade); each world equals its own ``quadsim.run`` to round-off. The
seeds draw the deck's sea state, jitter, gust and turbulence; ``quadsim.evaluate`` scores
each take-off against the clean-take-off criteria (``takeoff.clean``).

    python examples/monte_carlo_takeoffs.py --seeds 64
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import quadsim


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=32, help="worlds, seeds 0..N-1")
    parser.add_argument("--duration", type=float, default=4.5, help="simulated s per world")
    parser.add_argument("--scenario", default="offshore_deck")
    args = parser.parse_args()
    t0 = time.perf_counter()
    results = quadsim.run_many(args.scenario, seeds=range(args.seeds), duration=args.duration)
    wall = time.perf_counter() - t0
    takeoffs = [quadsim.evaluate(r)["takeoff"] for r in results]
    clean = [t["clean"] for t in takeoffs]
    level = [t["time_to_level_s"] for t in takeoffs if t["time_to_level_s"] is not None]
    steps = sum(r.telemetry.rows for r in results)
    print(
        f"{args.scenario}: {len(results)} worlds x {args.duration:g} s in {wall:.1f} s "
        f"({steps / wall:,.0f} controller steps/s)"
    )
    levels = f"median {np.median(level):.2f} s, worst {max(level):.2f} s" if level else "never"
    print(f"clean take-offs {sum(clean)} of {len(clean)}; time to level after lift-off: {levels}")
    for seed, t in enumerate(takeoffs):
        if not t["clean"]:
            print(f"  seed {seed}: {t['problems']}")


if __name__ == "__main__":
    main()
