"""The vehicle's feet as the model defines them: the sphere geoms ``foot_1`` .. ``foot_4`` of
``models/quadrotor.xml``.

The take-off metrics (foot slip, ``quadsim.analysis.metrics``) and the controller's pivot
(``controllers.settings.TakeoffConfig.foot``, filled in by ``quadsim.sim.controller_factory``)
both need where the feet are; both read them here, from the MJCF the physics simulates.
The file is parsed with ``xml.etree`` (the geoms give ``pos`` and ``size`` explicitly), so
this module needs neither MuJoCo nor numba.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from quadsim.resources import models_dir

__all__ = ["FOOT_GEOMS", "Feet", "model_feet", "parse_feet"]

FOOT_GEOMS = ("foot_1", "foot_2", "foot_3", "foot_4")
"""Names of the foot geoms in the vehicle body of the MJCF."""


@dataclass(frozen=True)
class Feet:
    """The foot spheres, body frame (origin at the free joint, the centre of mass)."""

    centres: tuple[tuple[float, float, float], ...]
    """m, one (x, y, z) per foot, in the order of :data:`FOOT_GEOMS`."""
    radius: float
    """m, the radius of every foot sphere."""

    @property
    def reach(self) -> float:
        """m, how far the lowest foot point lies below the centre of mass (level)."""
        return max(self.radius - z for _, _, z in self.centres)

    @property
    def takeoff_foot(self) -> tuple[float, float, float]:
        """``(span, depth, radius)`` of ``controllers.settings.TakeoffConfig.foot``: feet at
        ``(+-span, +-span, -depth)``. ValueError for feet not laid out so."""
        span = abs(self.centres[0][0])
        depth = -self.centres[0][2]
        for x, y, z in self.centres:
            if not (abs(abs(x) - span) < 1e-12 and abs(abs(y) - span) < 1e-12):
                raise ValueError(f"feet {self.centres} are not at (+-s, +-s, -d)")
            if abs(z + depth) > 1e-12:
                raise ValueError(f"feet {self.centres} are not at one depth")
        return (span, depth, self.radius)


def parse_feet(path: Path) -> Feet:
    """The :data:`FOOT_GEOMS` spheres of the MJCF file ``path`` (ValueError naming what
    is missing or not a sphere)."""
    root = ET.parse(path).getroot()
    geoms = {g.get("name"): g for g in root.iter("geom")}
    centres = []
    radii = set()
    for name in FOOT_GEOMS:
        geom = geoms.get(name)
        if geom is None:
            raise ValueError(f"{path}: no geom named '{name}'")
        if geom.get("type") != "sphere" or geom.get("size") is None:
            raise ValueError(f"{path}: geom '{name}' must be a sphere with its size given")
        x, y, z = (float(v) for v in (geom.get("pos") or "0 0 0").split())
        centres.append((x, y, z))
        radii.add(float(geom.get("size").split()[0]))
    if len(radii) != 1:
        raise ValueError(f"{path}: the foot spheres have different radii {sorted(radii)}")
    return Feet(tuple(centres), radii.pop())


@functools.cache
def model_feet() -> Feet:
    """The feet of the shipped vehicle (``models/quadrotor.xml``), parsed once."""
    return parse_feet(models_dir() / "quadrotor.xml")
