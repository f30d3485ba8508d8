"""The compiled control kernel: every block of the cascade over a leading world axis.

One implementation of the controllers of Qiao et al. 2022 (LADRC, AP-ADRC, RBF-ADRC)
and the PID baseline, written with ``numba.njit(cache=True)``:

* ``layout`` -- the named per-world records: parameters and switches, state;
* ``blocks`` -- TD (Eq. 13), LESO (Eqs. 18-21), PD law (Eqs. 22-23), yaw wrap, take-over
  offset, attitude targets (Eqs. 10-12);
* ``channels`` -- ADRC (with AP-ADRC adaptation, Eqs. 24-28) and PID channels;
* ``rbf`` -- the robust network (Eqs. 14-17); ``mixer`` -- the priority mixer;
* ``cascade`` -- the top-level ``step`` and ``reset`` kernels, the take-off ground phase;
* ``pivot``, ``takeoff`` -- the slope pivot take-off; ``landing`` -- the deck landing;
* ``pack`` -- per-world settings into the arrays; ``jit`` -- compilation and its cache;
* ``compiled`` -- :class:`CompiledCascade` (N worlds), :class:`CompiledController` (one
  vehicle) and :func:`build_compiled_controller`.

Each law lives here once: ``tests/controllers`` checks these functions against analytic
expectations and second implementations, ``tests/golden`` the trajectories they fly.

Imports: numpy, numba and the configuration modules of ``controllers`` (parameter sets,
specs, take-off and landing settings); nothing of ``quadsim`` or MuJoCo.
"""

from controllers.kernel.compiled import (
    CompiledCascade,
    CompiledController,
    build_compiled_controller,
    ensure_compiled,
    pack_measurement,
    pack_reference,
)
from controllers.kernel.layout import MEASUREMENT_WIDTH, REFERENCE_WIDTH

__all__ = [
    "MEASUREMENT_WIDTH",
    "REFERENCE_WIDTH",
    "CompiledCascade",
    "CompiledController",
    "build_compiled_controller",
    "ensure_compiled",
    "pack_measurement",
    "pack_reference",
]
