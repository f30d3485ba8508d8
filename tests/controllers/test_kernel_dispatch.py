"""The kernel's dispatchers: one compile per signature, internal functions, and an entry
point compiled by a second process."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from controllers.kernel.jit import COMPILE_MESSAGE

ROOT = Path(__file__).parents[2]

_MODULE = """
from numba import types
from controllers.kernel.jit import compile_kernels, kernel_jit, kernel_jit_internal

@kernel_jit_internal
def pick(a, c):
    return a[c]

@kernel_jit
def total(a):
    s = 0.0
    for i in range(2):
        s += pick(a, i)
    return s + 10.0 * pick(a, 2) + 100.0 * pick(a, 3)

@kernel_jit
def twice(x):
    return 2.0 * x

@kernel_jit
def caller(x):
    return twice(x) + 1.0

ARRAY = types.Array(types.float64, 1, "C")
BACKGROUND = "import tiny; tiny.twice.compile((tiny.types.float64,))"

def ensure():
    return compile_kernels(
        [(caller, (types.float64,)), (total, (ARRAY,))],
        background=[(twice, types.float64(types.float64), BACKGROUND)],
    )
"""

_PROGRAM = """
import sys
import numpy as np
sys.path.insert(0, {folder!r})
import tiny
compiled = tiny.ensure()
print(compiled, tiny.caller(3.0), tiny.twice(4.0), tiny.total(np.array([1.0, 2.0, 3.0, 4.0])))
print(len(tiny.pick.signatures) <= 1)  # one signature, not one per constant index
print(tiny.pick(np.array([5.0, 6.0]), 1))  # an internal function from Python runs as Python
"""


def test_background_entry_literal_arguments_and_internal_functions(tmp_path: Path) -> None:
    (tmp_path / "tiny.py").write_text(_MODULE)
    env = os.environ | {
        "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
        "PYTHONPATH": os.pathsep.join([str(ROOT), str(tmp_path)]),
    }
    program = _PROGRAM.format(folder=str(tmp_path))

    def run() -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-c", program], env=env, capture_output=True, text=True, check=True
        )

    first, second = run(), run()
    # 1 + 2 + 10 * 3 + 100 * 4; caller(3) = 2 * 3 + 1 through the second process's twice
    assert first.stdout.split() == ["True", "7.0", "8.0", "433.0", "True", "6.0"]
    assert first.stderr.splitlines().count(COMPILE_MESSAGE) == 1
    assert second.stdout.split() == ["False", "7.0", "8.0", "433.0", "True", "6.0"]
    assert COMPILE_MESSAGE not in second.stderr
    assert list((tmp_path / "cache").glob("kernel-*/*/*twice*.nbi"))  # written by the second
