"""Active front steering: a superimposed road-wheel angle through a rate- and angle-limited first-order actuator,
added to the driver's angle on the wheels it acts on (`afs_steered`)."""
from __future__ import annotations

import math

from common.jit import njit
from common.wheels import is_front

from .. import layout as L

# its commanded input (carried by the signal layout.py names), and that input while the command is missing
SAFE_INPUTS = {"afs_request": 0.0}


def request_limits(vehicle) -> dict[str, tuple[float, float]]:
    """What a command may ask (SI): the actuator's angle limit."""
    lim = math.radians(vehicle.spec.steering.afs_max_deg)
    return {"afs_request": (-lim, lim)}


def pack(p, vehicle) -> None:
    st = vehicle.spec.steering
    for i in range(4):
        p[L.P_AFS_WHEEL + i] = 1.0 if is_front(i) else 0.0     # superimposed on the steering column
    p[L.P_AFS_MAX] = math.radians(st.afs_max_deg)
    p[L.P_AFS_RATE] = math.radians(st.afs_rate_dps)
    p[L.P_AFS_TAU] = st.afs_time_constant_s


@njit(cache=True)
def steer(x, p, i):
    """(acts on wheel i, its angle there)."""
    if p[L.P_AFS_WHEEL + i] > 0.5:
        return True, x[L.AFS]
    return False, 0.0


@njit(cache=True)
def advance(x, u, p, h, xn):
    lim = p[L.P_AFS_MAX]
    target = min(max(u[L.U_AFS_REQ], -lim), lim)
    rate = (target - x[L.AFS]) / p[L.P_AFS_TAU]
    rmax = p[L.P_AFS_RATE]
    rate = min(max(rate, -rmax), rmax)
    xn[L.AFS] = min(max(x[L.AFS] + h * rate, -lim), lim)
