"""The environments load no OpenGL until a frame is wanted: an EGL display initialised
before PyTorch imports ``torch._dynamo`` crashes the process, so training without a render
mode must never touch EGL, OSMesa or libGL. Each check runs in a fresh interpreter, since
the test session itself may have rendered already."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")

ROOT = Path(__file__).resolve().parents[2]

GL_LIBRARIES = ("libEGL", "libOSMesa", "libGL", "libOpenGL")
"""Prefixes of the mapped libraries that mean OpenGL was loaded (``libGL`` covers
``libGLX`` and ``libGLdispatch``)."""

MAPPED = """
import json, re, sys
def gl_state():
    libs = set()
    with open("/proc/self/maps") as maps:
        for line in maps:
            name = line.rstrip().rsplit("/", 1)[-1]
            if re.match(r"lib(EGL|OSMesa|GL|OpenGL)", name):
                libs.add(name)
    modules = [m for m in sys.modules if m.split(".")[0] == "OpenGL"
               or m.startswith(("mujoco.egl", "mujoco.osmesa", "dm_control._render.pyopengl"))]
    return {"libraries": sorted(libs), "modules": sorted(modules)}
"""

STEP_BOTH = """
import gymnasium, numpy as np
import quadsim.envs
for name in ("quadsim/Hover-v0", "quadsim/DeckTakeoff-v0"):
    env = gymnasium.make(name, overrides=["duration=0.1"])
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.action_space.sample())
    env.close()
task = quadsim.envs.load_environment("hover", overrides=["duration=0.1"])
task.reset()
for _ in range(3):
    task.step(np.full(4, 4.9))
print(json.dumps(gl_state()))
"""

RENDER = """
import gymnasium
import quadsim.envs
from quadsim.sinks import gl
env = gymnasium.make("quadsim/Hover-v0", overrides=["duration=0.1"], render_mode="rgb_array")
env.reset(seed=0)
env.step(env.action_space.sample())
before = gl_state()
try:
    frame = env.render()
except gl.GLUnavailableError as exc:
    print(json.dumps({"skip": str(exc)}))
    sys.exit(0)
task = quadsim.envs.load_environment("hover", overrides=["duration=0.1"])
task.reset()
picture = task.physics.render(48, 64)
print(json.dumps({"before": before, "after": gl_state(), "shape": list(frame.shape),
                  "std": float(frame.std()), "dm_std": float(picture.std())}))
"""


def _run(code: str, mujoco_gl: str | None = None) -> dict:
    """Run ``code`` (after :data:`MAPPED`) in a fresh interpreter; its last line as JSON."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    if mujoco_gl is not None:
        env["MUJOCO_GL"] = mujoco_gl
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    done = subprocess.run(
        [sys.executable, "-c", MAPPED + code],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("mujoco_gl", [None, "egl"])
def test_stepping_without_render_mode_loads_no_gl(mujoco_gl: str | None) -> None:
    state = _run(STEP_BOTH, mujoco_gl)
    assert not [n for n in state["libraries"] if n.startswith(GL_LIBRARIES)], state
    assert state["modules"] == [], state


def test_rgb_array_renders_on_first_render_call() -> None:
    result = _run(RENDER)
    if "skip" in result:
        pytest.skip(f"no headless OpenGL on this machine: {result['skip']}")
    assert result["before"] == {"libraries": [], "modules": []}
    assert result["after"]["libraries"], "render() loaded no GL library"
    assert result["shape"] == [480, 640, 3] and result["std"] > 10.0
    assert result["dm_std"] > 0.0  # dm_control's physics.render() finds its backend too
