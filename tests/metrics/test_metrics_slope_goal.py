"""The slope take-off goal verdict (``takeoff.slope_goal``) on hand-built telemetry: a
vehicle that pivots on its uphill feet on a static 15 deg slope, lifts off level and climbs
to its hover point, and variants that each miss exactly one of the goal's limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadsim.analysis import metrics
from quadsim.analysis.metrics import DeckFrame, TakeoffMetrics, compute_metrics
from quadsim.physics.conventions import euler_zyx_to_matrix
from quadsim.sim.telemetry import Telemetry

DT = 1e-3
HEIGHT = 0.5
SLOPE = math.radians(15.0)  # roll: the +y side is uphill
PIVOT = (0.2, 0.9)  # s: the roll ramps from the slope to level over this stretch
LIFTOFF = 1.0  # s
UPHILL_FEET = np.array([0.0, 0.15, -0.12])  # body: the line through the uphill foot centres
FOOT_R = 0.02  # m, foot sphere radius


def _telemetry(
    *,
    slide: float = 0.0,
    tilt: float = 0.0,
    tilt_tau: float = 0.3,
    drift: float = 0.0,
    hover_tau: float = 0.5,
    final_phase: float = 2.0,
) -> Telemetry:
    """The pivot take-off described in the module docstring.

    ``slide``: m the contact line slides along deck x during the pivot; ``tilt``: rad of roll
    just after lift-off, decaying with ``tilt_tau``; ``drift``: m of a horizontal excursion
    ``drift sin(pi u)`` over the first second after lift-off; ``hover_tau``: s of the climb
    error's decay once the reference stops (3 s); ``final_phase``: the take-off ``phase``
    internal at the end (2 flying, 4 aborted-slid).
    """
    t = np.arange(0.0, 6.0, DT)
    n = len(t)
    u = t - LIFTOFF
    ramp = np.clip((t - PIVOT[0]) / (PIVOT[1] - PIVOT[0]), 0.0, 1.0)
    roll = np.where(u < 0.0, SLOPE * (1.0 - ramp), tilt * np.exp(-np.maximum(u, 0.0) / tilt_tau))
    # deck coordinates: the uphill feet roll (centres r above the plane, moving -r delta
    # along y for a turn delta about x relative to the deck) and slide `slide` along x
    delta = roll - SLOPE
    feet = np.column_stack([slide * ramp, 0.15 - FOOT_R * delta, np.full(n, FOOT_R)])
    relative = euler_zyx_to_matrix(delta, np.zeros(n), np.zeros(n))
    com = feet - np.einsum("nij,j->ni", relative, UPHILL_FEET)
    deck_rot = euler_zyx_to_matrix(np.full(n, SLOPE), np.zeros(n), np.zeros(n))
    position = np.einsum("nij,nj->ni", deck_rot, com) + np.array([0.0, 0.0, HEIGHT])
    k_lo = int(np.searchsorted(t, LIFTOFF))
    start = position[k_lo].copy()
    hover = start + np.array([0.0, 0.0, 1.0])
    reference = np.tile(hover, (n, 1))
    reference[:, 2] = np.where(t < 3.0, start[2] + np.clip(u, 0.0, None) / 2.0, hover[2])
    climb_error = np.where(t < 3.0, 0.3, 0.3 * np.exp(-(t - 3.0) / hover_tau))
    after = u >= 0.0
    position[after] = reference[after]
    position[after, 2] -= climb_error[after]
    position[after, 1] += drift * np.sin(math.pi * np.clip(u[after], 0.0, 1.0))
    euler = np.column_stack([roll, np.zeros(n), np.zeros(n)])
    phase = np.where(u < 0.0, 3.0, final_phase)
    return Telemetry.from_columns(
        t,
        ("phase",),
        position=position,
        reference_position=reference,
        euler=euler,
        deck_pose=np.column_stack([np.zeros(n), np.full(n, SLOPE), np.zeros(n)]),
        deck_contact_force=np.where(after, 0.0, 5.0),
        airborne=t >= LIFTOFF + 0.02,
        internals=phase[:, None],
    )


def _takeoff(**variant: float) -> dict:
    return compute_metrics(_telemetry(**variant), deck=DeckFrame(height=HEIGHT))["takeoff"]


def test_a_pivot_on_the_uphill_feet_meets_the_goal() -> None:
    take = _takeoff()
    # rolling on the uphill feet is no slip; the downhill feet count as touching for their
    # first FOOT_CONTACT_M of rise, a turn of asin(2 mm / 0.3 m) that swings them 0.3 (1 - cos)
    swing = 0.3 * (1.0 - math.cos(math.asin(metrics.FOOT_CONTACT_M / 0.3)))
    assert take["foot_slip_m"] <= swing * (1.0 + 1e-3)
    assert take["liftoff_time_s"] == pytest.approx(LIFTOFF, abs=DT / 2)
    assert take["time_to_level_s"] == 0.0 and take["recontacts"] == 0
    # the climb error 0.3 e^{-(t-3)/0.5} is within 0.05 m from t = 3 + 0.5 ln 6
    assert take["time_to_hover_s"] == pytest.approx(2.0 + 0.5 * math.log(6.0), abs=2e-3)
    assert take["slope_goal"] is True and take["slope_goal_problems"] == ""
    assert take["clean"] is True


@pytest.mark.parametrize(
    ("variant", "phrase"),
    [
        ({"slide": 0.008}, "slipped 0.0080 m on the deck"),
        # level when 0.2 e^{-u/0.5} < 2 deg: u = 0.5 ln(0.2 / rad(2)) = 0.87 s
        ({"tilt": 0.2, "tilt_tau": 0.5}, "level 0.87 s after lift-off"),
        ({"drift": 0.3}, "drifted 0.300 m"),
        # within 0.05 m from t = 3 + 0.7 ln 6, i.e. 3.25 s after the lift-off at 1 s
        ({"hover_tau": 0.7}, "at the hover point 3.25 s after lift-off"),
        ({"final_phase": 4.0}, "aborted after lift-off: slid"),
    ],
)
def test_each_goal_limit_is_missed_alone_while_the_take_off_stays_clean(
    variant: dict, phrase: str
) -> None:
    take = _takeoff(**variant)
    assert take["clean"] is True, take["problems"]  # inside the looser clean limits
    assert take["slope_goal"] is False
    assert take["slope_goal_problems"] == phrase


def test_goal_limits_are_the_documented_ones() -> None:
    base = dict(
        liftoff_time_s=2.0,
        slip_m=0.03,
        recontacts=0,
        max_tilt_rad=0.01,
        time_to_level_s=metrics.GOAL_LEVEL_WITHIN_S,
        time_to_hover_s=metrics.GOAL_HOVER_WITHIN_S,
        level_tolerance_rad=math.radians(2),
        hover_tolerance_m=0.05,
        hold_s=0.5,
        foot_slip_m=0.0049,
        drift_m=metrics.GOAL_MAX_DRIFT_M,
    )
    assert TakeoffMetrics(**base).slope_goal  # at each limit: met (slip below 5 mm)
    assert (metrics.GOAL_MAX_SLIP_M, metrics.GOAL_LEVEL_WITHIN_S) == (0.005, 0.8)
    assert (metrics.GOAL_MAX_DRIFT_M, metrics.GOAL_HOVER_WITHIN_S) == (0.25, 3.0)
    misses = {
        "foot_slip_m": 0.005,
        "recontacts": 1,
        "time_to_level_s": 0.81,
        "drift_m": 0.26,
        "time_to_hover_s": 3.01,
        "max_tilt_rad": math.radians(50.0),
    }
    for key, value in misses.items():
        t = TakeoffMetrics(**{**base, key: value})
        assert not t.slope_goal and t.slope_goal_problems, key
    never = TakeoffMetrics(**{**base, "liftoff_time_s": None, "abort": "cannot_level"})
    assert not never.slope_goal
    assert never.slope_goal_problems == "never lifted off (aborted: cannot_level)"
