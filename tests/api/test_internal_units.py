"""Every controller internal a registered controller records has a unit in one table."""

from __future__ import annotations

import pytest

from controllers.registry import CONTROLLERS
from quadsim.config.scenario import load_scenario
from quadsim.sim.controller_factory import build_scenario_step_controller
from quadsim.units import internal_unit, pretty

DIMENSIONLESS = {"phase"}
"""Internals without a unit (the take-off / landing phase number)."""


@pytest.mark.parametrize("controller", list(CONTROLLERS))
def test_every_internal_has_a_unit(controller: str) -> None:
    scenario, _ = load_scenario("hover", overrides=[f"controller.name={controller}"])
    names = build_scenario_step_controller([scenario]).internal_names
    unknown = [n for n in names if not internal_unit(n) and n not in DIMENSIONLESS]
    assert not unknown, f"{controller}: add units for {unknown} to quadsim.units"


def test_units_follow_the_channel() -> None:
    assert internal_unit("x.z3") == "m/s^2" and internal_unit("roll.z3") == "rad/s^2"
    assert internal_unit("z.v2") == "m/s" and internal_unit("yaw.z1") == "rad"
    assert internal_unit("x.kd") == "1/s" and internal_unit("thrust") == "N"
    assert internal_unit("my_signal") == "" and internal_unit("x.unknown") == ""
    assert pretty("rad/s^2") == "rad/s²"
