"""Slope take-off goals (docs/slope_takeoff.md) in closed loop, on seeds the tuning did not
use: the pivot (takeoff.mode pivot) leaves a static slope level, without sliding or
drifting; beyond its limit it ends with a clear abort on the deck, not a tumble."""

from __future__ import annotations

import math

import pytest

import quadsim
from tests.slope_goal import SLIP_MAX_M, assert_meets_slope_goal


def _takeoff(controller: str, roll_deg: float, gust_n: float, seed: int) -> dict:
    result = quadsim.run(
        "slope_deck",
        controller=controller,
        seed=seed,
        duration=5.5,
        overrides=[
            "controller.overrides.takeoff.mode=pivot",
            f"deck.roll_deg={roll_deg}",
            f"disturbances.0.force=[0.0, {gust_n}, 0.0]",
        ],
    )
    assert result.status == "ok", result.reason
    return quadsim.evaluate(result)["takeoff"]


@pytest.mark.parametrize(
    ("controller", "roll_deg", "gust_n", "seed"),
    [("rbf-adrc", 15.0, 0.0, 21), ("ap-adrc", 15.0, 3.0, 22), ("ladrc", 10.0, -3.0, 23)],
)
def test_pivot_meets_the_slope_goals(
    controller: str, roll_deg: float, gust_n: float, seed: int
) -> None:
    t = _takeoff(controller, roll_deg, gust_n, seed)
    assert_meets_slope_goal(t)


def test_beyond_the_limit_the_pivot_aborts_on_the_deck() -> None:
    t = _takeoff("rbf-adrc", 25.0, 0.0, 24)  # beyond 20.3 deg, the design-friction limit
    assert t["abort"] in ("slid", "cannot_level")
    assert t["liftoff_time_s"] is None  # stayed on its feet: no hop, no tumble
    assert t["foot_slip_m"] <= SLIP_MAX_M
    assert math.isfinite(t["slip_m"])
