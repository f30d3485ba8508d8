"""Attitude targets (Qiao et al. 2022, Eqs. 10-12): thrust direction along H, signs, limits,
from the kernel's ``controllers.kernel.blocks.attitude_targets``."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pytest

from controllers.kernel.blocks import attitude_targets
from controllers.settings import check_cascade


class Target(NamedTuple):
    roll: float
    pitch: float
    collective: float


def targets(hx, hy, hz, yaw, roll, pitch, *, max_tilt: float, min_vertical_accel: float):
    """The kernel's targets for the demand H and the measured attitude."""
    return Target(
        *attitude_targets(
            hx, hy, hz, yaw, roll, pitch, math.tan(max_tilt), math.cos(max_tilt), min_vertical_accel
        )
    )


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), built from the elementary rotations."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


LOOSE = {"max_tilt": 1.5, "min_vertical_accel": 0.1}


def test_thrust_axis_is_parallel_to_demand() -> None:
    rng = np.random.default_rng(3)
    for _ in range(300):
        h = np.array([*rng.normal(0.0, 3.0, 2), rng.uniform(2.0, 20.0)])
        yaw = rng.uniform(-math.pi, math.pi)
        # Premise: the tilt limit does not bind.
        assert math.atan2(math.hypot(h[0], h[1]), h[2]) < LOOSE["max_tilt"]
        t = targets(*h, yaw, 0.0, 0.0, **LOOSE)
        body_z = rotation(t.roll, t.pitch, yaw)[:, 2]
        np.testing.assert_allclose(body_z, h / np.linalg.norm(h), atol=1e-12)


def test_collective_with_level_and_tilted_measurement() -> None:
    t = targets(0.0, 0.0, 9.8, 0.0, 0.0, 0.0, **LOOSE)
    assert t.collective == pytest.approx(9.8)
    roll, pitch = 0.2, -0.1
    t = targets(0.0, 0.0, 9.8, 0.0, roll, pitch, **LOOSE)
    # Vertical component of the thrust at the measured attitude equals Hz (Eq. 10).
    assert t.collective * rotation(roll, pitch, 0.7)[2, 2] == pytest.approx(9.8)


def test_signs_of_horizontal_demands() -> None:
    plus_x = targets(1.0, 0.0, 9.8, 0.0, 0.0, 0.0, **LOOSE)
    assert plus_x.pitch > 0.0 and plus_x.roll == pytest.approx(0.0)
    plus_y = targets(0.0, 1.0, 9.8, 0.0, 0.0, 0.0, **LOOSE)
    assert plus_y.roll < 0.0 and plus_y.pitch == pytest.approx(0.0)
    # Yawed by +90 deg, a world +y demand is a body +x demand: pitch forward.
    yawed = targets(0.0, 1.0, 9.8, 0.5 * math.pi, 0.0, 0.0, **LOOSE)
    assert yawed.pitch > 0.0 and yawed.roll == pytest.approx(0.0, abs=1e-12)


def test_tilt_limit_keeps_vertical_and_direction() -> None:
    max_tilt = math.radians(20.0)
    t = targets(30.0, -40.0, 9.8, 0.3, 0.0, 0.0, max_tilt=max_tilt, min_vertical_accel=1.0)
    body_z = rotation(t.roll, t.pitch, 0.3)[:, 2]
    assert math.acos(body_z[2]) == pytest.approx(max_tilt)
    assert t.collective == pytest.approx(9.8)  # level measurement: the collective is Hz
    assert math.atan2(body_z[1], body_z[0]) == pytest.approx(math.atan2(-40.0, 30.0))


def test_non_positive_vertical_demand_is_floored() -> None:
    t = targets(1.0, 0.0, -5.0, 0.0, 0.0, 0.0, max_tilt=0.5, min_vertical_accel=1.0)
    assert t.collective == 1.0
    assert math.isfinite(t.pitch) and 0.0 < t.pitch <= 0.5


def test_tilt_compensation_is_bounded() -> None:
    t = targets(0.0, 0.0, 9.8, 0.0, 1.5, 0.0, max_tilt=0.5, min_vertical_accel=1.0)
    assert t.collective == pytest.approx(9.8 / math.cos(0.5))


def test_random_demands_floor_limit_and_point_the_thrust() -> None:
    """Over random demands, floors, tilt limits and measured attitudes: the body z axis of
    the targets is along the floored, tilt-limited demand, within max_tilt of vertical, and
    the collective is that Hz over the floored cosine of the measured tilt."""
    rng = np.random.default_rng(4)
    limited = 0
    for _ in range(1000):
        hx, hy = rng.normal(0, 4, 2)
        hz, yaw = rng.uniform(-3, 20), rng.uniform(-4, 4)
        roll, pitch = rng.normal(0, 0.3, 2)
        tilt, floor = rng.uniform(0.1, 1.4), rng.uniform(0.5, 3)
        t = targets(hx, hy, hz, yaw, roll, pitch, max_tilt=tilt, min_vertical_accel=floor)
        vertical = max(hz, floor)
        horizontal = np.array([hx, hy])
        bound = vertical * math.tan(tilt)
        if np.linalg.norm(horizontal) > bound:
            horizontal *= bound / np.linalg.norm(horizontal)
            limited += 1
        h = np.array([*horizontal, vertical])
        body_z = rotation(t.roll, t.pitch, yaw)[:, 2]
        np.testing.assert_allclose(body_z, h / np.linalg.norm(h), atol=1e-9)
        assert math.acos(min(1.0, body_z[2])) <= tilt + 1e-9
        cosine = max(math.cos(roll) * math.cos(pitch), math.cos(tilt))
        assert t.collective == pytest.approx(vertical / cosine, rel=1e-12)
    assert 100 < limited < 900  # premise: the tilt limit binds on some demands only


def test_bad_limits_are_refused() -> None:
    good = {"dt": 1e-3, "max_tilt": 0.5, "min_vertical_accel": 1.0, "position_decimation": 1}
    check_cascade(**good)
    with pytest.raises(ValueError, match="max_tilt"):
        check_cascade(**good | {"max_tilt": 2.0})
    with pytest.raises(ValueError, match="min_vertical_accel"):
        check_cascade(**good | {"min_vertical_accel": 0.0})
    with pytest.raises(ValueError, match="position_decimation"):
        check_cascade(**good | {"position_decimation": 1.5})
