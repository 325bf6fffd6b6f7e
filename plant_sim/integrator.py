"""Fixed-step integration of the plant: semi-implicit (symplectic) Euler for the mechanics.

Per step: evaluate the derivative at the current state; update speeds first, then positions and angles with the
new speeds. Two parts are not smooth enough for plain Euler and are treated specially:
- wheel spin against the brake: dry friction, resolved per step (the brake takes what is needed to stop the wheel
  within the step, up to its capacity), so a brake can lock a wheel but never spins it backwards;
- tyre deflections: linear in themselves (e' = -a e + b) with a fast time constant at standstill, so they are
  advanced by the trapezoidal rule on that linear part, e+ = (e (1 - a h/2) + h b) / (1 + a h/2): A-stable and
  more accurate than backward Euler at the slow rates of rolling tyres.
Actuators (plant_sim.actuators: AFS, brake hydraulics with their transport delay) are discrete-time subsystems
advanced in the same step.
"""
from __future__ import annotations

import math

from common.jit import njit

from . import actuators
from . import layout as L
from .layout import N_TYRE, T_J
from .model import WS_ACC, WS_ROT, WS_TAU, WS_TBCAP, WS_XA, WS_XB, WS_YA, WS_YB, evaluate


@njit(cache=True)
def step(x, ring, u, p, road, h, xn, y, ws):
    """Advance state x by h seconds under inputs u into xn (x is not modified; the delay ring is advanced in
    place); fills signals y."""
    evaluate(x, u, p, road, ws, y)
    for k in range(L.N_STATE):
        xn[k] = x[k]
    acc = ws[WS_ACC:WS_ACC + 10]
    for k in range(6):
        xn[L.U + k] = x[L.U + k] + h * acc[k]
    for i in range(4):
        xn[L.DZK + i] = x[L.DZK + i] + h * acc[6 + i]
    _wheels(x, p, h, xn, y, ws)
    _positions(x, h, xn, ws)
    for i in range(4):
        ax, ay = 0.5 * h * ws[WS_XA + i], 0.5 * h * ws[WS_YA + i]
        xn[L.XE + i] = (x[L.XE + i] * (1.0 - ax) + h * ws[WS_XB + i]) / (1.0 + ax)
        xn[L.YE + i] = (x[L.YE + i] * (1.0 - ay) + h * ws[WS_YB + i]) / (1.0 + ay)
    actuators.advance(x, ring, u, p, h, xn)


@njit(cache=True)
def _wheels(x, p, h, xn, y, ws):
    for i in range(4):
        j = p[L.P_TYRE + i * N_TYRE + T_J]
        om = x[L.OMEGA + i]
        free = om + h * ws[WS_TAU + i] / j
        stop = h * ws[WS_TBCAP + i] / j          # largest spin change the brake can make in one step
        if abs(free) <= stop:
            new = 0.0
        else:
            new = free - math.copysign(stop, free)
        xn[L.OMEGA + i] = new
        y[L.Y_TB + i] = (free - new) * j / h


@njit(cache=True)
def _positions(x, h, xn, ws):
    R = ws[WS_ROT:WS_ROT + 9]
    u, v, w = xn[L.U], xn[L.V], xn[L.W]
    p, q, r = xn[L.P], xn[L.Q], xn[L.R]
    xn[L.X] = x[L.X] + h * (R[0] * u + R[1] * v + R[2] * w)
    xn[L.Y] = x[L.Y] + h * (R[3] * u + R[4] * v + R[5] * w)
    xn[L.Z] = x[L.Z] + h * (R[6] * u + R[7] * v + R[8] * w)
    sr, cr = math.sin(x[L.ROLL]), math.cos(x[L.ROLL])
    cp, tp = math.cos(x[L.PITCH]), math.tan(x[L.PITCH])
    xn[L.ROLL] = x[L.ROLL] + h * (p + (q * sr + r * cr) * tp)
    xn[L.PITCH] = x[L.PITCH] + h * (q * cr - r * sr)
    xn[L.YAW] = x[L.YAW] + h * (q * sr + r * cr) / cp
    for i in range(4):
        xn[L.ZK + i] = x[L.ZK + i] + h * xn[L.DZK + i]
