"""The plant kernels' named layouts (``quadsim.physics.kernels``): fields disjoint, every
field written when a plant is packed, the time-table view naming the tables' own columns,
and the one deck drive (``kernels.drive_deck``) that ``World.set_deck_state`` runs."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadsim.config.scenario import load_scenario
from quadsim.physics import kernels
from quadsim.physics.from_scenario import scenario_world
from quadsim.sim import plant as plant_module
from quadsim.sim.plant import Plant

LAYOUTS = {
    "INDEX": kernels.INDEX,
    "PARAMS": kernels.PARAMS,
    "STATE": kernels.STATE,
    "SURFACE": kernels.SURFACE,
    "TABLE_ROW": kernels.TABLE_ROW,
}


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_layout_fields_do_not_overlap(name: str) -> None:
    """numpy places a structured dtype's fields, so they cannot overlap; checked anyway,
    byte by byte."""
    layout = LAYOUTS[name]
    used = np.zeros(layout.itemsize, dtype=int)
    for field, (dtype, offset, *_) in layout.fields.items():
        used[offset : offset + dtype.itemsize] += 1
        assert offset + dtype.itemsize <= layout.itemsize, field
    assert used.max() == 1


def test_pack_refuses_a_missing_or_unknown_field() -> None:
    values = {name: 0 for name in kernels.INDEX.names}
    plant_module._pack(kernels.INDEX, 1, values)
    with pytest.raises(KeyError, match="missing"):
        plant_module._pack(kernels.INDEX, 1, {k: v for k, v in values.items() if k != "body"})
    with pytest.raises(KeyError, match="unknown"):
        plant_module._pack(kernels.INDEX, 1, {**values, "bodi": 0})


def test_a_plant_writes_every_field(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every INDEX and PARAMS field of a plant comes from its scenario and model (none left
    at the zero the records start from), checked against what the plant's own parts say."""
    packed: dict[str, dict] = {}
    pack = plant_module._pack

    def spy(layout, shape, values):
        packed[str(layout.names)] = values
        return pack(layout, shape, values)

    monkeypatch.setattr(plant_module, "_pack", spy)
    scenario = load_scenario("deck_landing")[0]  # aerodynamics on: every block in use
    plant = Plant([scenario])
    assert set(packed) == {str(kernels.INDEX.names), str(kernels.PARAMS.names)}
    p, ix = plant.params[0], plant.index[0]
    assert p.n_steps == scenario.n_control_steps and p.threshold == scenario.liftoff.threshold
    assert p.aerodynamics and np.all(p.aero != 0.0) and np.all(p.scale > 0.0)
    assert p.deck_z0 > 0.0 and p.rotor_radius > 0.0 and p.clear_height > p.max_height
    np.testing.assert_array_equal(p.origin, plant.origin[0])
    assert ix.qadr == plant.qadr and ix.body == plant.body and ix.analytic
    np.testing.assert_array_equal(ix.actuator, plant.actuators)
    assert np.all(ix.deck_mass.diagonal() >= 0)  # the deck block's diagonal is stored
    assert np.isnan(plant.state.low_since).all() and np.isnan(plant.state.liftoff_time).all()


def test_table_rows_name_the_time_tables_columns() -> None:
    """``kernels.table_rows`` views ``TimeTables.physics`` (no copy) with the names of the
    tables' own column views."""
    plant = Plant([load_scenario("offshore_deck")[0]])
    t = plant.load_tables(0)
    rows = kernels.table_rows(t.physics)
    assert np.shares_memory(rows, t.physics)
    for name in kernels.TABLE_ROW.names:
        np.testing.assert_array_equal(rows[name], getattr(t, name), err_msg=name)


def test_set_deck_state_is_the_kernel_deck_drive_and_m_times_qdd() -> None:
    """``World.set_deck_state`` (``kernels.drive_deck``) writes the pose and rates and the
    generalized force ``M qdd`` of the deck joints, as ``mj_mulM`` computes it."""
    world = scenario_world(load_scenario("offshore_deck")[0])
    m, d = world.model, world.data
    dofs = world._deck_dof
    pose, rates, accel = np.array([0.1, 0.05, -0.03]), np.array([0.2, -0.1, 0.3]), np.ones(3)
    world.set_deck_state(pose, rates, accel)
    np.testing.assert_array_equal(d.qpos[world._deck_qpos], pose)
    np.testing.assert_array_equal(d.qvel[dofs], rates)
    qacc, want = np.zeros(m.nv), np.zeros(m.nv)
    qacc[dofs] = accel
    mujoco.mj_mulM(m, d, want, qacc)
    np.testing.assert_allclose(d.qfrc_applied[dofs], want[dofs], rtol=1e-12)
    world.set_deck_state(pose, rates)  # no accelerations: no force
    np.testing.assert_array_equal(d.qfrc_applied[dofs], 0.0)


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_no_field_is_hidden_by_a_numpy_attribute(name: str) -> None:
    """``recarray.size`` or ``record.size`` is numpy's own attribute, not a field called
    ``size``: such a name would read differently as Python (``NUMBA_DISABLE_JIT=1``) and
    compiled."""
    records = kernels.records(LAYOUTS[name], 2)
    taken = set(dir(records)) | set(dir(records[0]))
    assert not taken & set(LAYOUTS[name].names)
