"""The plant's actuators, as a list. Each module has its parameters' packing (`pack`), its dynamics (`advance`,
compiled), what it adds to the wheels (a steer angle, a brake torque) and the inputs its command sets, with their
values while the command is missing (`SAFE_INPUTS`; the signals that carry them are named in layout.py).

Adding one: its fields in `plant_sim/layout.py`, a module here, and one line in each function below.
"""
from __future__ import annotations

from common.jit import njit

from . import afs, brakes

ACTUATORS = (afs, brakes)
SAFE_INPUTS = {k: v for a in ACTUATORS for k, v in a.SAFE_INPUTS.items()}


def request_limits(vehicle) -> dict[str, tuple[float, float]]:
    """Each commanded input's range (SI): a command outside it is refused, not clamped (plant_sim.frames)."""
    return {k: v for a in ACTUATORS for k, v in a.request_limits(vehicle).items()}


def pack(p, vehicle) -> None:
    for a in ACTUATORS:
        a.pack(p, vehicle)


@njit(cache=True)
def advance(x, ring, u, p, h, xn):
    """Every actuator's state one step on, from x into xn."""
    afs.advance(x, u, p, h, xn)
    brakes.advance(x, ring, u, p, h, xn)


@njit(cache=True)
def steer(x, p, i):
    """(whether a steering actuator acts on wheel i, the sum of their angles there)."""
    return afs.steer(x, p, i)


@njit(cache=True)
def brake_capacity(x, p, i):
    """The brake torque available at wheel i, N m."""
    return brakes.capacity(x, p, i)
