"""``bench.replay``: ``mj_step`` fed the recorded inputs of a closed-loop run retraces that
run (the replay checks it ends where the run ended), and the run's own telemetry agrees
with the recorded steps (one recorded step per physics step, the deck joints' recorded
heave is the deck pose the run logged)."""

import math

import numpy as np
import pytest

from bench.replay import record, replay_rate
from quadsim.config.scenario import load_scenario
from quadsim.sim.run import run


@pytest.mark.parametrize("name", ["hover", "tilted_deck"])
def test_the_replay_retraces_the_closed_loop_run(name: str) -> None:
    scenario = load_scenario(name, overrides=["duration=0.3"])[0]
    trajectory = record(scenario)
    tel = run([scenario])[0].telemetry
    steps = tel.rows * scenario.physics_steps_per_control
    assert trajectory.ctrl.shape == (steps, trajectory.model.nu)
    # the run ends where the recorded (Python-path) run ended: both paths are one run
    assert math.isfinite(replay_rate(trajectory)) and replay_rate(trajectory) > 0
    # the first physics step of each period carries that period's deck pose (heave)
    first = trajectory.joints[:: scenario.physics_steps_per_control, 0]
    np.testing.assert_allclose(first, tel["deck_pose"][:, 0], rtol=0.0, atol=1e-12)


def test_a_replay_that_leaves_the_trajectory_is_refused() -> None:
    scenario = load_scenario("hover", overrides=["duration=0.2"])[0]
    trajectory = record(scenario)
    trajectory.ctrl[50:] += 1.0  # other inputs: another trajectory
    with pytest.raises(AssertionError, match="left the recorded trajectory"):
        replay_rate(trajectory)
