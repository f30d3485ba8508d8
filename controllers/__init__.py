"""Linear active disturbance rejection control for quadrotors (numpy and numba, no MuJoCo).

The cascade and its laws (tracking differentiator, extended state observer, PD law,
adaptive gains, RBF network, PID, mixer, take-off and landing) live once, in the compiled
kernel ``controllers.kernel``; ``controllers.settings`` holds what a user sets and
``controllers.registry`` builds a controller. See Qiao et al. 2022, Appl. Sci. 12(23),
12455.

Imports: numpy, numba and pyyaml only; nothing of ``quadsim`` or MuJoCo, so the
controllers run outside the simulator.
"""

from controllers.interface import Measurement, Reference, VehicleController
from controllers.vehicle import Layout, VehicleParams

__all__ = ["Layout", "Measurement", "Reference", "VehicleController", "VehicleParams"]
