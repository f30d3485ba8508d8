"""The kernel's mixer on one world's parameter record: imported by the mixer and pivot
tests, which check it against independent second implementations."""

from __future__ import annotations

import math

import numpy as np

from controllers.kernel.mixer import allocate, mix, mix_airmode
from controllers.kernel.pack import pack
from controllers.settings import PidGains
from controllers.spec import CascadeSpec, ChannelSpec
from controllers.vehicle import VehicleParams

_PID = ChannelSpec(PidGains(1.0, 0.0, 0.0, 0.0))


class RowMixer:
    """``controllers.kernel.mixer`` for ``params`` with rotor limits [lo, hi] N."""

    def __init__(self, params: VehicleParams, lo: float = -math.inf, hi: float = math.inf):
        spec = CascadeSpec(params, (_PID,) * 6, thrust_min=lo, thrust_max=hi, max_tilt=0.3)
        self.row = pack([spec], 1e-3).params[0]

    def mix(self, wrench: np.ndarray) -> np.ndarray:
        forces = np.empty(4)
        mix(self.row, np.asarray(wrench, dtype=float), forces)
        return forces

    def mix_airmode(self, wrench: np.ndarray, cap: float = math.inf) -> np.ndarray:
        forces = np.empty(4)
        mix_airmode(self.row, np.asarray(wrench, dtype=float), cap, forces)
        return forces

    def allocate(self, forces: np.ndarray) -> np.ndarray:
        wrench = np.empty(4)
        allocate(self.row, np.asarray(forces, dtype=float), wrench)
        return wrench
