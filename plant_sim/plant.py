"""The plant's fixed step and its initial state. The state vector, parameters and road are plain arrays, so a
run (`simulate.Run`) is reproducible from them alone.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import layout as L
from .derived import Derived

DEFAULT_STEP_S = 0.001
DEFAULT_RECORD_S = 0.01
STEP_RANGE_S = (1e-5, 0.002)        # accepted fixed steps; validated at 1 ms and 0.5 ms (tests/test_plant_physics.py)


def initial_state(d: Derived, speed_mps: float) -> np.ndarray:
    """Static equilibrium at design ride height, rolling straight ahead at `speed_mps`."""
    x = np.zeros(L.N_STATE)
    x[L.Z] = d.sprung_cg_height_m
    x[L.U] = speed_mps
    for i in range(4):
        x[L.OMEGA + i] = speed_mps / d.dynamic_radii_m[i]
    return x


def new_delay_ring() -> np.ndarray:
    return np.zeros((L.N_DELAY_MAX, 4))


@dataclass
class Recording:
    """States (every one), step signals and inputs sampled every `dt` seconds, laid out by `layout`."""
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    dt: float

    def head(self, n: int) -> "Recording":
        """The first n rows (a run that stopped early)."""
        return Recording(self.t[:n].copy(), self.x[:n].copy(), self.y[:n].copy(), self.u[:n].copy(), self.dt)
