"""Training smoke test: the cross-entropy method (numpy only) on a linear policy learns to
level a quadrotor that starts tilted on the hover task, beating both the random policy and
its own starting point (the all-zero policy, which holds hover thrust and drifts away)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from quadsim.envs.gym_env import DeckTakeoffEnv
from quadsim.envs.registration import ENVELOPE

OVERRIDES = [
    "duration=1.5",
    "initial.euler_deg=[12.0, -8.0, 0.0]",  # tilted start: untouched, it slides off sideways
    "controller.rate=100",  # 10 ms agent period, 2 RK4 steps of 5 ms: fast enough for CI
    "physics.timestep=0.005",
]
FEATURES = 12
"""Policy input: position and velocity errors, Euler angles, body rates (obs[:12])."""


def _return(env: DeckTakeoffEnv, policy) -> float:
    obs, _ = env.reset(seed=0)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, _ = env.step(policy(obs))
        total += reward
        if terminated or truncated:
            return total


def _linear(theta: np.ndarray):
    weights = theta.reshape(4, FEATURES)
    return lambda obs: weights @ obs[:FEATURES]


def test_cem_learns_to_hold_the_tilted_start_better_than_random() -> None:
    env = DeckTakeoffEnv("hover", overrides=OVERRIDES, action_repeat=1, envelope=ENVELOPE)
    rng = np.random.default_rng(0)
    random_return = _return(env, lambda obs: rng.uniform(-1.0, 1.0, 4))
    mean, spread = np.zeros(4 * FEATURES), np.full(4 * FEATURES, 0.3)
    start_return = _return(env, _linear(mean))
    for _ in range(4):
        population = mean + spread * rng.standard_normal((12, mean.size))
        returns = np.array([_return(env, _linear(theta)) for theta in population])
        elite = population[np.argsort(returns)[-3:]]
        mean, spread = elite.mean(axis=0), elite.std(axis=0) + 0.02
    learned_return = _return(env, _linear(mean))
    best = env.scenario.n_control_steps  # reward <= 1 per control period
    assert random_return < start_return < 0.6 * best  # premise: a task to learn
    assert learned_return > 1.25 * start_return
