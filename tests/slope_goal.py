"""The slope take-off goal in numbers, as stated for the manoeuvre (not read from
``quadsim.analysis.metrics``, whose verdict it checks independently): imported by the
closed-loop slope tests."""

from __future__ import annotations

SLIP_MAX_M = 0.005
"""m: largest foot slide on the deck before lift-off."""
LEVEL_WITHIN_S = 0.8
"""s: level within this time of lift-off."""
DRIFT_MAX_M = 0.25
"""m: largest horizontal drift from the lift-off point."""
HOVER_WITHIN_S = 3.0
"""s: at the hover point within this time of lift-off."""


def assert_meets_slope_goal(t: dict) -> None:
    """Assert that the take-off metrics ``t`` (``metrics.json``'s ``takeoff``) meet the goal:
    lifted off without an abort, no re-contact, and the four limits above."""
    assert t["liftoff_time_s"] is not None and t["abort"] is None, t["problems"]
    assert t["foot_slip_m"] <= SLIP_MAX_M
    assert t["recontacts"] == 0
    assert t["time_to_level_s"] is not None and t["time_to_level_s"] <= LEVEL_WITHIN_S
    assert t["drift_m"] <= DRIFT_MAX_M
    assert t["time_to_hover_s"] is not None and t["time_to_hover_s"] <= HOVER_WITHIN_S
