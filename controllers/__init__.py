"""Linear active disturbance rejection control for quadrotors (numpy and numba, no MuJoCo).

Building blocks (tracking differentiator, extended state observer, PD law, adaptive gains,
RBF network, PID), SISO channel controllers built from them, and the quadrotor cascade with
its mixer. See Qiao et al. 2022, Appl. Sci. 12(23), 12455.

Imports: numpy, numba and pyyaml only; nothing of ``quadsim`` or MuJoCo, so the
controllers run outside the simulator.
"""

from controllers.interface import Measurement, Reference, VehicleController
from controllers.vehicle import Layout, VehicleParams

__all__ = ["Layout", "Measurement", "Reference", "VehicleController", "VehicleParams"]
