"""The feet the metrics and the take-off controller use are the simulated model's."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadsim.config.feet import FOOT_GEOMS, Feet, model_feet, parse_feet
from quadsim.config.scenario import load_scenario
from quadsim.resources import models_dir
from quadsim.sim.controller_factory import load_parameter_set


def test_parsed_feet_are_the_compiled_models_foot_geoms():
    """MuJoCo's compiled scene (``scene.xml``, which includes the vehicle) holds the same
    foot spheres, in the vehicle body's frame, as the parsed MJCF."""
    model = mujoco.MjModel.from_xml_path(str(models_dir() / "scene.xml"))
    body = model.body("quadrotor").id
    feet = model_feet()
    for name, centre in zip(FOOT_GEOMS, feet.centres, strict=True):
        geom = model.geom(name)
        assert geom.bodyid[0] == body
        assert geom.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE
        np.testing.assert_allclose(geom.pos, centre, atol=1e-12)
        assert geom.size[0] == pytest.approx(feet.radius, abs=1e-12)
    np.testing.assert_allclose(model.body_ipos[body], 0.0)  # body frame = centre of mass


def test_the_scenario_controller_flies_the_model_feet():
    scenario, _ = load_scenario("tilted_deck")
    parameters = load_parameter_set(scenario.controller.parameters)
    span, depth, radius = parameters.takeoff.foot
    assert sorted(model_feet().centres) == sorted(
        (sx * span, sy * span, -depth) for sx in (1, -1) for sy in (1, -1)
    )
    assert radius == model_feet().radius


def test_feet_not_on_a_square_are_refused_for_the_pivot():
    feet = Feet(
        ((0.15, -0.15, -0.12), (0.15, 0.2, -0.12), (-0.15, 0.15, -0.12), (-0.15, -0.15, -0.12)),
        0.02,
    )
    with pytest.raises(ValueError, match="not at"):
        _ = feet.takeoff_foot


def test_a_model_without_feet_is_refused(tmp_path):
    path = tmp_path / "m.xml"
    path.write_text(
        '<mujoco><worldbody><geom name="foot_1" type="box" size="1 1 1"/></worldbody></mujoco>'
    )
    with pytest.raises(ValueError, match="foot_1' must be a sphere"):
        parse_feet(path)


def test_the_lowest_start_clears_the_model_feet():
    from quadsim.config.scenario import MIN_START_HEIGHT

    model = mujoco.MjModel.from_xml_path(str(models_dir() / "scene.xml"))
    lowest = max(model.geom(n).size[0] - model.geom(n).pos[2] for n in FOOT_GEOMS)
    assert model_feet().reach == pytest.approx(lowest, abs=1e-12)
    assert abs(MIN_START_HEIGHT - (lowest + 0.01)) < 1e-9
