"""Task interfaces for learning and planning: a ``dm_env`` deck take-off and Gymnasium
environments (extra ``quadsim[gym]``), all built from the same scenario files
(``docs/rl.md``).

``load_environment`` and friends live in :mod:`quadsim.envs.dm_task`; the Gymnasium
environment in :mod:`quadsim.envs.gym_env`. With Gymnasium installed, importing this package
registers ``quadsim/DeckTakeoff-v0`` and ``quadsim/Hover-v0`` (:mod:`quadsim.envs.registration`)
without importing the environment itself, so Gymnasium stays optional. MuJoCo and
dm_control are imported here without an OpenGL backend (:func:`quadsim.sinks.gl.defer`):
EGL or OSMesa is chosen and loaded by the first frame rendered, never by training without a
render mode (an EGL display initialised before PyTorch imports ``torch._dynamo`` crashes).
"""

from __future__ import annotations

import contextlib

from quadsim.sinks import gl

gl.defer()  # before dm_control is imported below

from quadsim.envs.dm_task import (  # noqa: E402
    ControllerPolicy,
    DeckTakeoff,
    TakeoffPhysics,
    load_environment,
)

with contextlib.suppress(ImportError):  # no Gymnasium: the dm_env task only
    from quadsim.envs.registration import register_envs

    register_envs()

__all__ = ["ControllerPolicy", "DeckTakeoff", "TakeoffPhysics", "load_environment"]
