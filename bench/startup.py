"""Start-up: the first compile of every kernel a run needs, and a later process's start.

``measure(base, cold=True)`` runs, in fresh Python processes, ``import quadsim`` and one
0.05 s ``quadsim.run(base, controller="rbf-adrc")``:

* ``cold`` (with ``cold=True``): against an empty numba cache (a temporary
  ``NUMBA_CACHE_DIR``), so every kernel compiles, the second process that compiles the
  cascade's ``step`` included (``controllers.kernel.jit``, "Compile time"); the goal is
  20 s of wall time;
* ``warm``: a second process on that filled cache (``cold=False``: on the user's own
  cache, as it is): the wall time of the whole process, and inside it the time of the
  imports and of the first run, which loads the kernels from the cache (goal: < 1 s).

Timings are wall-clock and depend on the machine and its load; no test asserts them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Any

__all__ = ["measure"]

_CHILD = """
import json, time
t0 = time.perf_counter()
import quadsim
import quadsim.sim.run
t1 = time.perf_counter()
quadsim.run({base!r}, controller="rbf-adrc", duration=0.05)
t2 = time.perf_counter()
print(json.dumps({{"import_s": t1 - t0, "first_run_s": t2 - t1}}))
"""


def _child(base: str, environ: dict[str, str]) -> dict[str, float]:
    """One fresh process: its wall time and its own import and first-run times."""
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", _CHILD.format(base=base)],
        env=environ,
        capture_output=True,
        text=True,
        check=True,
    )
    wall = time.perf_counter() - t0
    return {"process_s": wall, **json.loads(done.stdout.strip().splitlines()[-1])}


def measure(base: str, *, cold: bool = True) -> dict[str, Any]:
    """``{"cold": {...} | None, "warm": {...}}``, each with ``process_s`` (the whole
    process), ``import_s`` and ``first_run_s`` (module docstring)."""
    environ = dict(os.environ)
    if not cold:
        return {"cold": None, "warm": _child(base, environ)}
    with tempfile.TemporaryDirectory(prefix="quadsim-bench-cache-") as cache:
        environ["NUMBA_CACHE_DIR"] = cache
        first = _child(base, environ)
        return {"cold": first, "warm": _child(base, environ)}
