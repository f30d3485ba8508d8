"""The dm_env deck take-off: dm_env's conformance mixin, exact reproduction of the
single run by the rbf-adrc controller, termination and time limit."""

from __future__ import annotations

import numpy as np
from absl.testing import absltest
from dm_env import test_utils

from quadsim.config.scenario import load_scenario
from quadsim.envs import ControllerPolicy, load_environment
from quadsim.sim.controller_factory import build_scenario_controller
from quadsim.sim.result import RunStatus
from quadsim.sim.run import run_one


class DeckTakeoffConformance(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """15-step episodes, so the 20-action sequence crosses an episode end."""

    def make_object_under_test(self):
        return load_environment("tilted_deck", overrides=["duration=0.015"])


def _episode(env, controller):
    policy, timestep = ControllerPolicy(controller), env.reset()
    positions, rewards = [], []
    while True:
        positions.append(env.physics.episode.world.measure().position)
        timestep = env.step(policy(timestep))
        rewards.append(timestep.reward)
        if timestep.last():
            return np.array(positions), timestep, np.array(rewards)


def test_rbf_adrc_through_the_env_reproduces_the_simulation_bit_for_bit() -> None:
    overrides = ["duration=2.5", "controller.name=rbf-adrc"]  # the pivot lifts off at ~2 s
    scenario, _ = load_scenario("tilted_deck", overrides=overrides)
    result = run_one(scenario, build_scenario_controller(scenario))
    assert result.liftoff_time is not None  # premise: lift-off and the gust onset are inside
    env = load_environment("tilted_deck", overrides=overrides)
    positions, last, rewards = _episode(env, build_scenario_controller(scenario))
    np.testing.assert_array_equal(positions, result.telemetry["position"])
    assert last.discount == 1.0 and env.task.status is RunStatus.OK  # the time limit
    assert np.all((rewards >= 0.0) & (rewards <= 1.0))


def test_observation_is_what_the_controller_measured() -> None:
    env = load_environment("tilted_deck", overrides=["duration=0.01"])
    obs = env.reset().observation
    np.testing.assert_array_equal(obs["position"], env.physics.episode.world.measure().position)
    assert obs["time"] == 0.0 and obs["airborne"] == 0.0
    assert set(obs) == set(env.observation_spec())


def test_leaving_the_envelope_terminates_with_discount_zero() -> None:
    env = load_environment("hover", overrides=["envelope.max_speed=0.2", "duration=5"])
    timestep = env.reset()
    steps = 0
    while not timestep.last():
        timestep = env.step(np.full(4, 8.0))  # 1.6 x hover thrust: climbs at 6 m/s^2
        steps += 1
    assert timestep.discount == 0.0 and env.task.status is RunStatus.DIVERGED
    assert "max_speed" in env.task.reason and steps < 100
