"""A parameter study: take-off from the tilted deck at several deck tilts, scored by metrics.

Each run is one call of ``quadsim.run`` with an override, exactly as
``quadsim scenario tilted_deck --set deck.roll_deg=...`` on the command line.

    python examples/parameter_study.py --duration 4
"""

from __future__ import annotations

import argparse

import quadsim


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=8.0, help="simulated s")
    parser.add_argument("--tilts", type=float, nargs="+", default=[0.0, 10.0, 20.0], help="deg")
    args = parser.parse_args()
    print(
        f"{'roll_deg':>8}  {'status':<8}  {'lift-off s':>10}  {'take-off':<12}  {'z RMSE m':>9}  "
        f"{'y peak m':>9}"
    )
    for tilt in args.tilts:
        result = quadsim.run(
            "tilted_deck", overrides=[f"deck.roll_deg={tilt}"], duration=args.duration
        )
        scores = quadsim.evaluate(result)
        liftoff = "none" if result.liftoff_time is None else f"{result.liftoff_time:.3f}"
        takeoff = scores["takeoff"]  # abort: refused beyond the slope the feet can hold
        verdict = takeoff["abort"] or ("clean" if takeoff["clean"] else "not clean")
        z, y = scores["channels"]["z"], scores["channels"]["y"]
        print(
            f"{tilt:8.1f}  {result.status:<8}  {liftoff:>10}  {verdict:<12}  {z['rmse']:9.4f}  "
            f"{y['peak_error']:9.4f}"
        )


if __name__ == "__main__":
    main()
