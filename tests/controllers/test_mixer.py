"""The kernel's mixer (``controllers.kernel.mixer.mix``): inverse of the allocation, matrix
against a per-rotor loop, saturation priority. The oracle for the priority order is a
second implementation by linear programming (SciPy's ``linprog``), :func:`priority_by_linprog`."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from controllers.vehicle import Layout, VehicleParams, rotor_positions, spin_directions
from tests.mixer_row import RowMixer

LAYOUTS = [Layout.X, Layout.PLUS]


def per_rotor_wrench(params: VehicleParams, forces: np.ndarray) -> np.ndarray:
    """Wrench from summing each rotor's force and torque (r x F plus reaction), body frame."""
    total_force = 0.0
    torque = np.zeros(3)
    for pos, spin, thrust in zip(
        rotor_positions(params.layout, params.arm_length), spin_directions(), forces, strict=True
    ):
        force = np.array([0.0, 0.0, thrust])
        total_force += thrust
        torque += np.cross(pos, force)
        torque += np.array([0.0, 0.0, -spin * params.yaw_coefficient * thrust])
    return np.array([total_force, *torque])


@pytest.mark.parametrize("layout", LAYOUTS)
def test_matrix_matches_per_rotor_loop(layout: Layout) -> None:
    params = VehicleParams(layout=layout)
    mixer = RowMixer(params)
    for i in range(4):
        unit = np.zeros(4)
        unit[i] = 1.0
        np.testing.assert_allclose(mixer.allocate(unit), per_rotor_wrench(params, unit))


@pytest.mark.parametrize("layout", LAYOUTS)
def test_mix_inverts_allocation_on_feasible_set(layout: Layout) -> None:
    params = VehicleParams(layout=layout)
    rng = np.random.default_rng(1)
    bounded = RowMixer(params, 0.0, 9.8)
    ideal = RowMixer(params)
    for _ in range(200):
        forces = rng.uniform(0.0, 9.8, size=4)
        wrench = per_rotor_wrench(params, forces)
        np.testing.assert_allclose(bounded.mix(wrench), forces, atol=1e-9)
        np.testing.assert_allclose(ideal.mix(wrench), forces, atol=1e-9)


def test_ideal_mixer_is_unbounded() -> None:
    params = VehicleParams()
    tau_z = 14.0  # docs/paper.md, section 5: the yaw torque Case 1 needs
    forces = RowMixer(params).mix(np.array([params.weight, 0.0, 0.0, tau_z]))
    # Analytic: each rotor carries m g / 4 plus or minus tau_z / (4 ro).
    expected = params.hover_thrust - spin_directions() * tau_z / (4 * params.yaw_coefficient)
    np.testing.assert_allclose(forces, expected)


def priority_by_linprog(
    params: VehicleParams, wrench: np.ndarray, lo: float, hi: float
) -> tuple[float, float]:
    """Second implementation: two LPs, max alpha then max beta, with SciPy's HiGHS."""
    a = np.linalg.inv(per_rotor_matrix(params))
    base = a[:, 0] * np.clip(wrench[0], 4 * lo, 4 * hi)
    cols = np.column_stack([a[:, 1:3] @ wrench[1:3], a[:, 3] * wrench[3]])
    a_ub = np.vstack([cols, -cols])
    b_ub = np.concatenate([hi - base, base - lo])
    first = linprog([-1.0, 0.0], A_ub=a_ub, b_ub=b_ub, bounds=[(0, 1), (0, 1)])
    alpha = first.x[0]
    second = linprog([0.0, -1.0], A_ub=a_ub, b_ub=b_ub, bounds=[(alpha - 1e-9, alpha), (0, 1)])
    return alpha, second.x[1]


def per_rotor_matrix(params: VehicleParams) -> np.ndarray:
    return np.column_stack([per_rotor_wrench(params, e) for e in np.eye(4)])


@pytest.mark.parametrize("layout", LAYOUTS)
def test_infeasible_yaw_is_reduced_and_the_rest_kept(layout: Layout) -> None:
    params = VehicleParams(layout=layout)
    mixer = RowMixer(params, 0.0, 9.8)
    wrench = np.array([params.weight, 0.5, -0.3, 1.0])
    # Premise: the demand is infeasible (its exact solution leaves the limits).
    exact = np.linalg.solve(per_rotor_matrix(params), wrench)
    assert exact.min() < 0.0 or exact.max() > 9.8
    forces = mixer.mix(wrench)
    achieved = per_rotor_wrench(params, forces)
    np.testing.assert_allclose(achieved[:3], wrench[:3], atol=1e-9)
    alpha, beta = priority_by_linprog(params, wrench, 0.0, 9.8)
    assert alpha == pytest.approx(1.0)
    assert 0.0 < beta < 1.0
    assert achieved[3] == pytest.approx(beta * wrench[3], rel=1e-6)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_infeasible_roll_pitch_keeps_thrust_and_direction(layout: Layout) -> None:
    params = VehicleParams(layout=layout)
    mixer = RowMixer(params, 0.0, 9.8)
    wrench = np.array([params.weight, 30.0, 20.0, 0.1])
    forces = mixer.mix(wrench)
    achieved = per_rotor_wrench(params, forces)
    assert achieved[0] == pytest.approx(wrench[0])
    alpha, beta = priority_by_linprog(params, wrench, 0.0, 9.8)
    assert 0.0 < alpha < 1.0  # premise: roll/pitch infeasible
    np.testing.assert_allclose(achieved[1:3], alpha * wrench[1:3], rtol=1e-6)
    assert achieved[3] == pytest.approx(beta * wrench[3], abs=1e-6)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_priority_matches_linear_program(layout: Layout) -> None:
    params = VehicleParams(layout=layout)
    lo, hi = 0.5, 9.8
    mixer = RowMixer(params, lo, hi)
    rng = np.random.default_rng(4)
    checked = 0
    for _ in range(80):
        wrench = rng.normal([20.0, 0.0, 0.0, 0.0], [8.0, 4.0, 4.0, 0.5])
        if wrench[0] < 4 * lo or wrench[0] > 4 * hi:
            continue
        alpha, beta = priority_by_linprog(params, wrench, lo, hi)
        achieved = per_rotor_wrench(params, mixer.mix(wrench))
        np.testing.assert_allclose(achieved[1:3], alpha * wrench[1:3], atol=1e-6)
        assert achieved[3] == pytest.approx(beta * wrench[3], abs=1e-6)
        checked += alpha < 1.0 or beta < 1.0
    assert checked > 20  # premise: most demands were infeasible


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize(("lo", "hi"), [(0.0, 9.8), (0.5, 6.0)])
def test_random_demands_follow_the_priority_order(layout: Layout, lo: float, hi: float) -> None:
    """Random wrenches, some with no yaw torque, against the linear-programming oracle:
    collective clipped then kept, roll/pitch scaled by alpha, yaw by beta."""
    params = VehicleParams(layout=layout)
    mixer = RowMixer(params, lo, hi)
    rng = np.random.default_rng(11)
    saturated = 0
    for _ in range(150):
        torques = rng.standard_normal(3) * [2.0, 2.0, 0.3] * rng.choice([0.0, 0.1, 1.0, 5.0])
        if rng.random() < 0.1:
            torques[2] = 0.0
        wrench = np.array([rng.uniform(0.0, 45.0), *torques])
        forces = mixer.mix(wrench)
        assert forces.min() >= lo and forces.max() <= hi
        achieved = per_rotor_wrench(params, forces)
        assert achieved[0] == pytest.approx(np.clip(wrench[0], 4 * lo, 4 * hi))
        alpha, beta = priority_by_linprog(params, wrench, lo, hi)
        np.testing.assert_allclose(achieved[1:3], alpha * wrench[1:3], atol=1e-6)
        assert achieved[3] == pytest.approx(beta * wrench[3], abs=1e-6)
        saturated += not ((forces > lo) & (forces < hi)).all()
    assert saturated > 30  # premise: many demands take the priority path


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize(("lo", "hi"), [(-np.inf, np.inf), (0.0, np.inf)])
def test_unbounded_mixer_is_the_inverse(layout: Layout, lo: float, hi: float) -> None:
    """With no limits the mixer is A^-1; with only a lower one, for any demand whose
    inverse stays above it."""
    params = VehicleParams(layout=layout)
    mixer = RowMixer(params, lo, hi)
    rng = np.random.default_rng(12)
    inside = 0
    for _ in range(100):
        wrench = np.array([rng.uniform(0.0, 30.0), *rng.normal(0.0, [0.3, 0.3, 0.02])])
        exact = np.linalg.solve(per_rotor_matrix(params), wrench)
        if np.all(exact >= lo):
            inside += 1
            np.testing.assert_allclose(mixer.mix(wrench), exact, rtol=1e-9, atol=1e-9)
    assert inside > 50  # premise


def test_outputs_always_within_limits() -> None:
    rng = np.random.default_rng(2)
    for layout in LAYOUTS:
        params = VehicleParams(layout=layout)
        mixer = RowMixer(params, 0.5, 9.8)
        for _ in range(500):
            wrench = rng.normal(0.0, [40.0, 10.0, 10.0, 2.0])
            forces = mixer.mix(wrench)
            assert forces.min() >= 0.5 and forces.max() <= 9.8
            achieved = per_rotor_wrench(params, forces)
            assert achieved[0] == pytest.approx(np.clip(wrench[0], 2.0, 39.2))


def test_limits_must_be_ordered() -> None:
    with pytest.raises(ValueError, match="thrust_min"):
        RowMixer(VehicleParams(), 5.0, 1.0)
