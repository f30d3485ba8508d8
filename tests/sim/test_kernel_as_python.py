"""The kernel runs as Python: with ``NUMBA_DISABLE_JIT=1`` every compiled function of the
controller and the plant is its own Python source (``controllers.kernel.jit.cached_jit``),
so a debugger and coverage see the code that flies. The uncompiled run is a second
execution of the same source by another engine (CPython instead of LLVM), and must give
the compiled telemetry to round-off."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import quadsim

DURATION = 3.0
"""s of ``tilted_deck``: the deck rest, spool-up, the pivot and lift-off (1.3 s) and climb."""

_CHILD = """
import sys, numpy as np, quadsim
from numba.core import config
assert config.DISABLE_JIT
a = quadsim.arrays(quadsim.run("tilted_deck", duration={duration}))
np.savez(sys.argv[1], **{{k: v for k, v in a.items() if isinstance(v, np.ndarray)}})
"""


def test_uncompiled_tilted_deck_equals_compiled(tmp_path: Path) -> None:
    out = tmp_path / "python.npz"
    env = os.environ | {"NUMBA_DISABLE_JIT": "1"}
    subprocess.run(
        [sys.executable, "-c", _CHILD.format(duration=DURATION), str(out)],
        env=env,
        check=True,
        timeout=600,
    )
    compiled = quadsim.arrays(quadsim.run("tilted_deck", duration=DURATION))
    python = np.load(out)
    assert len(compiled["time"]) == round(DURATION / 1e-3)
    assert compiled["position"][-1, 2] > 0.3  # the run left the deck
    for name, values in compiled.items():
        if not isinstance(values, np.ndarray):
            continue
        assert python[name].shape == values.shape, name
        np.testing.assert_allclose(python[name], values, rtol=0, atol=1e-9, err_msg=name)
