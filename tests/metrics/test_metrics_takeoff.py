"""Take-off metrics on synthetic trajectories over a moving, tilted deck."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadsim.analysis.metrics import DeckFrame, TakeoffMetrics, compute_metrics
from quadsim.physics.conventions import euler_zyx_to_matrix
from quadsim.sim.telemetry import Telemetry

DT = 1e-3
HEIGHT = 0.5
LIFTOFF = 1.0


def _deck_pose(t: np.ndarray) -> np.ndarray:
    heave = 0.1 * np.sin(2 * np.pi * t / 4.0)
    roll = math.radians(15.0) + 0.05 * np.sin(2 * np.pi * t / 3.0)
    pitch = -0.1 + 0.03 * np.sin(t)
    return np.column_stack([heave, roll, pitch])


def _on_deck(t: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World positions of points given in deck coordinates: centre + Ry(pitch) Rx(roll) c."""
    pose = _deck_pose(t)
    rot = euler_zyx_to_matrix(pose[:, 1], pose[:, 2], np.zeros_like(t))  # yaw 0
    centre = np.column_stack([np.zeros_like(t), np.zeros_like(t), HEIGHT + pose[:, 0]])
    return centre + np.einsum("nij,nj->ni", rot, local)


def _takeoff_telemetry(slip_total: float) -> tuple[Telemetry, np.ndarray]:
    t = np.arange(0.0, 8.0, DT)
    n = len(t)
    before = t < LIFTOFF
    local = np.tile([0.1, -0.05, 0.12], (n, 1))
    local[:, 0] += slip_total * np.clip(t / LIFTOFF, 0.0, 1.0)  # sliding along deck x
    position = _on_deck(t, local)
    k_lo = int(np.argmax(~before))
    # after lift-off: climb to the reference (settles at 3 s) with error 0.3 e^{-(t-3)/0.5}
    ref = np.tile(position[k_lo], (n, 1))
    ref[:, 2] = np.where(t < 3.0, position[k_lo, 2] + (t - LIFTOFF) * 0.5, position[k_lo, 2] + 1.0)
    ref[before, 2] = position[k_lo, 2]
    err = np.where(t < 3.0, 0.3, 0.3 * np.exp(-(t - 3.0) / 0.5))
    position[~before] = ref[~before]
    position[~before, 2] -= err[~before]
    euler = np.zeros((n, 3))
    euler[before, 0] = _deck_pose(t[before])[:, 1]
    euler[before, 1] = _deck_pose(t[before])[:, 2]
    euler[~before, 0] = 0.2 * np.exp(-(t[~before] - LIFTOFF) / 0.3)
    contact = np.where(before, 5.0, 0.0)
    blip = (t >= 2.0) & (t < 2.01)
    contact[blip] = 1.0  # one brief re-contact
    airborne = (t >= LIFTOFF + 0.02) & ~blip
    tel = Telemetry(n, ())
    for name, value in {
        "time": t,
        "position": position,
        "reference_position": ref,
        "euler": euler,
        "deck_pose": _deck_pose(t),
        "deck_contact_force": contact,
        "airborne": airborne,
    }.items():
        tel.columns[name][:] = value
    tel.rows = n
    return tel, t


def test_rigidly_carried_vehicle_does_not_slip_on_a_moving_deck() -> None:
    tel, _ = _takeoff_telemetry(slip_total=0.0)
    take = compute_metrics(tel, deck=DeckFrame(height=HEIGHT))["takeoff"]
    world_motion = np.ptp(tel["position"][: int(LIFTOFF / DT)], axis=0)
    assert np.max(world_motion) > 0.05  # premise: the deck really moves the vehicle
    assert take["slip_m"] < 1e-12


def test_takeoff_metrics_of_a_known_trajectory() -> None:
    slip = 0.015
    tel, _ = _takeoff_telemetry(slip_total=slip)
    take = compute_metrics(tel, deck=DeckFrame(height=HEIGHT), contact_threshold=0.05)["takeoff"]
    assert take["liftoff_time_s"] == pytest.approx(LIFTOFF, abs=DT / 2)
    # slides linearly to slip_total at lift-off; the last on-deck row is one step short
    assert take["slip_m"] == pytest.approx(slip * (1 - DT / LIFTOFF), rel=1e-9)
    assert take["recontacts"] == 1
    assert take["max_tilt_rad"] == pytest.approx(0.2)
    # level when 0.2 e^{-u/0.3} < 2 deg: u = 0.3 ln(0.2 / rad(2))
    assert take["time_to_level_s"] == pytest.approx(0.3 * math.log(0.2 / math.radians(2)), abs=2e-3)
    # hover: the reference stops at 3 s; 0.3 e^{-(t-3)/0.5} <= 0.05 from t = 3 + 0.5 ln 6
    assert take["time_to_hover_s"] == pytest.approx(3.0 + 0.5 * math.log(6) - LIFTOFF, abs=2e-3)
    # the one re-contact is the only acceptance criterion this trajectory misses
    assert take["clean"] is False and take["problems"] == "1 deck re-contacts"


def test_clean_takeoff_criteria() -> None:
    base = dict(
        liftoff_time_s=1.0,
        slip_m=0.001,
        recontacts=0,
        max_tilt_rad=0.3,
        time_to_level_s=1.2,
        time_to_hover_s=2.0,
        level_tolerance_rad=math.radians(2),
        hover_tolerance_m=0.05,
        hold_s=0.5,
    )
    assert TakeoffMetrics(**base).clean
    cases = {
        "slip_m": (0.02, "slipped 0.0200 m"),
        "max_tilt_rad": (math.radians(60), "tipped over (60.0 deg)"),
        "time_to_level_s": (1.51, "level 1.51 s after lift-off"),
        "time_to_hover_s": (None, "not within the hover tolerance"),
        "liftoff_time_s": (None, "never lifted off"),
    }
    for key, (value, phrase) in cases.items():
        t = TakeoffMetrics(**{**base, key: value})
        assert not t.clean and phrase in t.problems, (key, t.problems)


def test_no_liftoff() -> None:
    tel, _ = _takeoff_telemetry(slip_total=0.01)
    tel.columns["airborne"][:] = False
    take = compute_metrics(tel, deck=DeckFrame(height=HEIGHT))["takeoff"]
    assert take["liftoff_time_s"] is None
    assert take["time_to_level_s"] is None and take["time_to_hover_s"] is None
    assert compute_metrics(tel)["takeoff"] is None


def test_liftoff_and_recontacts_are_the_detectors_record() -> None:
    """The metrics read lift-off and re-contacts from the recorded ``airborne`` trace of the
    plant's detector, not from a second reading of the contact force: a force spike the
    detector did not report is no re-contact, and each return of ``airborne`` to false is
    one."""
    tel, t = _takeoff_telemetry(slip_total=0.0)
    force = tel.columns["deck_contact_force"]
    airborne = tel.columns["airborne"]
    force[(t >= 5.0) & (t < 5.002)] = 3.0  # not seen by the detector (airborne stays true)
    airborne[(t >= 6.0) & (t < 6.03)] = False  # the detector's second re-contact
    airborne[(t >= 7.0) & (t < 7.03)] = False  # and its third
    take = compute_metrics(tel, deck=DeckFrame(height=HEIGHT), contact_threshold=0.05)["takeoff"]
    falls = int(np.sum(airborne[:-1] & ~airborne[1:]))
    assert falls == 3  # the trace as built: the blip at 2 s, then 6 s and 7 s
    assert take["recontacts"] == falls
    # lift-off: the detector first reports airborne at 1.02 s, after the quiet hold that
    # started when the force vanished at LIFTOFF
    assert t[np.argmax(airborne)] == pytest.approx(LIFTOFF + 0.02)
    assert take["liftoff_time_s"] == pytest.approx(LIFTOFF, abs=DT / 2)


def test_a_detector_that_never_reports_airborne_means_no_liftoff() -> None:
    tel, _ = _takeoff_telemetry(slip_total=0.0)
    tel.columns["airborne"][:] = False  # contact force gone, but the detector saw no lift-off
    take = compute_metrics(tel, deck=DeckFrame(height=HEIGHT))["takeoff"]
    assert take["liftoff_time_s"] is None and take["recontacts"] == 0
