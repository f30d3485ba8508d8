"""``quadsim.run`` reproduces the stored closed-loop runs: every telemetry column (decimated
rows), the status, reason, end and lift-off times, on the MuJoCo version that recorded them.

The loop is run both ways it can step a controller: the compiled path (the scenario's own
controller) and the Python path (a controller that is not the compiled cascade), which
must give the same floats.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import quadsim
from quadsim.sim.controller_factory import build_scenario_step_controller
from quadsim.sim.loop import Loop
from tests.golden.cases import ATOL, LOOP_CASES, REGENERATE, Case, loop_rows, metadata, summary


class _Stepped:
    """The scenario's compiled controller behind a plain ``StepController``, so the loop
    steps it period by period from Python."""

    def __init__(self, controller) -> None:
        self.controller = controller
        self.dt = controller.dt
        self.n_worlds = controller.n_worlds
        self.internal_names = controller.internal_names

    def reset(self, measurement, reference) -> None:
        self.controller.reset(measurement, reference)

    def step(self, t, meas, ref):
        return self.controller.step(t, meas, ref)

    def internals(self):
        return self.controller.internals()


def _stored(c: Case) -> dict:
    if not c.path.exists():
        pytest.fail(f"{c.path} is missing: write it with `{c.command()}`")
    with np.load(c.path) as data:
        stored = dict(data)
    meta = metadata(stored)
    if meta["mujoco"] != mujoco.__version__:
        pytest.skip(
            f"recorded with MuJoCo {meta['mujoco']}, installed {mujoco.__version__} (physics "
            f"round-off differs): regenerate with `{c.command()}`"
        )
    return stored


@pytest.mark.parametrize("path", ["compiled", "python"])
@pytest.mark.parametrize("c", LOOP_CASES, ids=[c.name for c in LOOP_CASES])
def test_run_reproduces_the_stored_telemetry(c: Case, path: str) -> None:
    stored = _stored(c)
    scenario = c.load()
    if path == "compiled":
        result = quadsim.run(scenario)
    else:
        loop = Loop([scenario], _Stepped(build_scenario_step_controller([scenario])))
        assert not loop.compiled_path
        result = loop.run()[0]
    hint = f"(an intended change: regenerate with `{REGENERATE} {c.name}`, say why in the commit)"
    want = metadata(stored)["result"]
    got = summary(result)
    liftoff = (got.pop("liftoff_time"), want.pop("liftoff_time"))
    assert got == want, hint
    if None in liftoff:
        assert liftoff[0] == liftoff[1], hint
    else:
        assert liftoff[0] == pytest.approx(liftoff[1], abs=1e-12), hint
    assert tuple(result.telemetry.internal_names) == tuple(str(n) for n in stored["internal_names"])
    columns = quadsim.arrays(result)
    rows = loop_rows(len(columns["time"]))
    for name, values in columns.items():
        want_values = stored[f"column_{name}"]
        if values.dtype == bool:
            np.testing.assert_array_equal(values[rows], want_values, err_msg=f"{name} {hint}")
        else:
            np.testing.assert_allclose(
                values[rows], want_values, rtol=ATOL, atol=ATOL, err_msg=f"{name} {hint}"
            )
