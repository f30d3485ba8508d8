"""The tuned take-off clearance keeps the uphill feet clear of a 15 deg deck while leveling.

Geometry check, independent of the simulator and of the kernel (``SPOOLED``,
``controllers.kernel.cascade``): the vehicle climbs
``f * clearance`` (world z) from its resting attitude, which is the deck's, while its roll
blends to ``(1 - f) * 15 deg``; rotating the body about the COM moves the uphill feet
(``models/quadrotor.xml``) down. At every fraction ``f`` the uphill feet must stay above
the deck plane.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from controllers.config import load_parameter_set
from quadsim.resources import models_dir

DECK_ROLL = math.radians(15.0)


def _feet() -> np.ndarray:
    root = ET.parse(models_dir() / "quadrotor.xml").getroot()
    feet = [g for g in root.iter("geom") if g.get("name", "").startswith("foot_")]
    return np.array([[float(v) for v in g.get("pos").split()] for g in feet])


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_tuned_clearance_keeps_feet_above_a_15_degree_deck() -> None:
    feet = _feet()
    assert feet.shape == (4, 3) and np.allclose(np.abs(feet[:, :2]), 0.15)  # premise
    clearance = load_parameter_set("tuned").takeoff.clearance
    normal = _rx(DECK_ROLL) @ np.array([0.0, 0.0, 1.0])
    resting = (_rx(DECK_ROLL) @ feet.T).T
    plane = float(np.min(resting @ normal))  # the feet's contact plane, through the lowest feet
    for f in np.linspace(0.0, 1.0, 101)[1:]:
        com = np.array([0.0, 0.0, f * clearance])
        world = com + (_rx((1.0 - f) * DECK_ROLL) @ feet.T).T
        assert np.min(world @ normal) > plane, f"fraction {f:.2f}: uphill feet touch the deck"
