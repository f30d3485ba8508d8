"""The vector environment of the quadsim tasks: N worlds stepped on a thread pool.

``gymnasium.make_vec("quadsim/Hover-v0", num_envs=N)`` (the registered
``vector_entry_point``; also ``vectorization_mode="vector_entry_point"``) makes a
:class:`DeckTakeoffVectorEnv`. World ``i`` is a :class:`quadsim.envs.gym_env.DeckTakeoffEnv`
of its own (its own ``MjData``, episode, seed stream and options), so it gives exactly what
a single environment gives for the same seed and actions. One :meth:`~DeckTakeoffVectorEnv.step`
runs every world's action repeat in compiled calls that release the GIL
(:func:`quadsim.sim.compiled_loop.hold_periods`), on ``threads`` threads (default 1): the
worlds' physics can run in parallel, their Python (action mapping, observation) in turn.

Each world runs on its own period counter: the N-world loop (:class:`quadsim.sim.loop.Loop`
on ``mujoco.batch``) advances all its worlds through one period index and one time-table
chunk, which a world that resets on its own cannot share.

Autoreset is Gymnasium 1.x's next-step mode (``metadata["autoreset_mode"]``): the step
after a world's episode ended resets that world (its action ignored, reward 0, neither
terminated nor truncated, the reset's observation and info). ``reset(seed=s)`` seeds world
``i`` with ``s + i`` (a list: one seed each), as ``SyncVectorEnv`` does; infos are
Gymnasium's vector dicts (a value array and a ``_key`` mask per key).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from quadsim.envs.gym_env import DEFAULT_ACTION_REPEAT, DeckTakeoffEnv

__all__ = ["DeckTakeoffVectorEnv"]


class DeckTakeoffVectorEnv(VectorEnv):
    """``num_envs`` worlds of one scenario (module docstring for the contract).

    Parameters
    ----------
    num_envs:
        Worlds.
    threads:
        Threads that step them (0: the CPUs this process may use, at most ``num_envs``).
        More than one pays only on idle cores: each world's compiled call hands the GIL
        over twice, and on a loaded machine every handover can wait for the scheduler.
    scenario, overrides, seed, action_repeat, envelope:
        As :class:`quadsim.envs.gym_env.DeckTakeoffEnv`, the same for every world.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 (gymnasium reads it as a class attribute)
        "render_modes": [],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int,
        scenario: str = "tilted_deck",
        *,
        threads: int = 1,
        overrides: tuple[str, ...] | list[str] = (),
        seed: int | None = None,
        action_repeat: int = DEFAULT_ACTION_REPEAT,
        envelope: tuple[float, float] | None = None,
        **options: Any,
    ):
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        kwargs = {"overrides": overrides, "seed": seed, "action_repeat": action_repeat,
                  "envelope": envelope, **options}  # fmt: skip
        self.envs = [DeckTakeoffEnv(scenario, **kwargs) for _ in range(num_envs)]
        first = self.envs[0]
        self.num_envs = num_envs
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, num_envs)
        self.action_space = batch_space(first.action_space, num_envs)
        self.metadata = {**self.metadata, "render_fps": first.metadata["render_fps"]}
        self.render_mode = None
        cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
        self.threads = min(num_envs, threads or cpus or 1)
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None
        self._chunks = [range(i, num_envs, self.threads) for i in range(self.threads)]
        self._ended = np.zeros(num_envs, dtype=bool)
        self._observations = np.zeros((num_envs, *first.observation_space.shape), np.float32)
        self._rewards = np.zeros(num_envs)
        self._terminated = np.zeros(num_envs, dtype=bool)
        self._truncated = np.zeros(num_envs, dtype=bool)
        self._infos: list[dict[str, Any]] = [{} for _ in range(num_envs)]

    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every world (world ``i`` with ``seed + i``, or ``seed[i]``)."""
        if seed is None or isinstance(seed, int | np.integer):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} worlds")
        infos: dict[str, Any] = {}
        for i, env in enumerate(self.envs):
            obs, info = env.reset(seed=seeds[i], options=options)
            self._observations[i] = obs
            infos = self._add_info(infos, info, i)
        self._ended[:] = False
        return self._observations.copy(), infos

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One step of every world; the worlds whose episode ended at the last step reset
        instead (module docstring)."""
        actions = np.asarray(actions)
        if actions.shape != (self.num_envs, 4):
            raise ValueError(f"actions must be ({self.num_envs}, 4), got {actions.shape}")
        if self._pool is None:
            self._step_worlds(range(self.num_envs), actions)
        else:
            for _ in self._pool.map(self._step_worlds, self._chunks, [actions] * self.threads):
                pass
        infos = _stacked(self._infos)
        if infos is None:  # worlds with different keys: Gymnasium's own, world by world
            infos = {}
            for i, info in enumerate(self._infos):
                infos = self._add_info(infos, info, i)
        self._ended = self._terminated | self._truncated
        return (
            self._observations.copy(),
            self._rewards.copy(),
            self._terminated.copy(),
            self._truncated.copy(),
            infos,
        )

    def _step_worlds(self, worlds: range, actions: np.ndarray) -> None:
        """Step (or reset, after an end) the worlds ``worlds``."""
        for i in worlds:
            env = self.envs[i]
            if self._ended[i]:
                obs, info = env.reset()
                reward, terminated, truncated = 0.0, False, False
            else:
                obs, reward, terminated, truncated, info = env.step(actions[i])
            self._observations[i] = obs
            self._rewards[i] = reward
            self._terminated[i], self._truncated[i] = terminated, truncated
            self._infos[i] = info

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the threads and close the worlds."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
        for env in self.envs:
            env.close()


def _stacked(infos: list[dict[str, Any]]) -> dict[str, Any] | None:
    """What ``VectorEnv._add_info`` makes of ``infos`` (a value array and a ``_key`` mask
    per key, nested dicts likewise), built key by key; None unless every info has the same
    keys and every value is a bool, int, float, str or such a dict."""
    keys = infos[0].keys()
    out: dict[str, Any] = {}
    for key in keys:
        if any(info.keys() != keys for info in infos):
            return None
        values = [info[key] for info in infos]
        kind = type(values[0])
        if kind is dict:
            array = _stacked(values)
            if array is None:
                return None
        elif kind in (bool, int, float) and all(type(v) is kind for v in values):
            array = np.array(values, dtype=kind)
        elif kind is str:
            array = np.empty(len(values), dtype=object)
            array[:] = values
        else:
            return None
        out[key], out[f"_{key}"] = array, np.ones(len(values), dtype=bool)
    return out
