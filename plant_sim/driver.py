"""The driver: open-loop steering profiles, a closed-loop path follower, a speed holder and a brake pedal.

A pure, compiled step: (driver state, vehicle state, time, driver parameters, path) -> handwheel angle, drive
torque and pedal pressure. The driver is part of the plant side (a person in the car); in the HIL the ECU sees
only what the sensors report of it.
"""
from __future__ import annotations

import math

import numpy as np

from common.jit import njit

from . import layout as L
from .layout import (D_AMP, D_BRAKE_END, D_BRAKE_P, D_BRAKE_RATE, D_BRAKE_START, D_CYCLES, D_DWELL, D_FF_PREVIEW,
                     D_FREQ, D_GAIN, D_HW_MAX, D_HW_RATE_MAX, D_KI, D_KP, D_KUS, D_POINT, D_RATE, D_RATIO, D_RELEASE,
                     D_SPEED_MODE, D_START, D_STEER_LAG, D_STEER_TYPE, D_TARGET, D_WHEELBASE, DS_HW, DS_SPEED_INT,
                     N_DRIVER_STATE, ST_NONE, ST_PATH, ST_RAMP, ST_SINE, ST_SINE_DWELL, ST_STEP)


STANDSTILL_MPS = 0.5      # below this speed the path follower holds the handwheel


@njit(cache=True)
def open_loop_handwheel(t, d):
    """Handwheel angle of an open-loop profile at time t (rad)."""
    kind = int(d[D_STEER_TYPE])
    tau = t - d[D_START]
    if kind == ST_NONE or tau <= 0.0:
        return 0.0
    a = d[D_AMP]
    if kind == ST_STEP:
        ramp = abs(a) / d[D_RATE]
        return a * min(tau / ramp, 1.0)
    if kind == ST_RAMP:
        return math.copysign(min(d[D_RATE] * tau, d[D_HW_MAX]), a)
    w = 2.0 * math.pi * d[D_FREQ]
    if kind == ST_SINE:
        if tau >= d[D_CYCLES] / d[D_FREQ]:
            return 0.0
        return a * math.sin(w * tau)
    if kind == ST_SINE_DWELL:
        t_peak2 = 0.75 / d[D_FREQ]
        if tau < t_peak2:
            return a * math.sin(w * tau)
        if tau < t_peak2 + d[D_DWELL]:
            return -a
        tau2 = tau - d[D_DWELL]
        if tau2 < 1.0 / d[D_FREQ]:
            return a * math.sin(w * tau2)
        return 0.0
    return 0.0


@njit(cache=True)
def path_y(path, xq):
    """Lateral position of the reference path at world x (uniformly spaced samples, clamped at the ends)."""
    x0, dx = path[0, 0], path[1, 0] - path[0, 0]
    n = path.shape[0]
    f = (xq - x0) / dx
    if f <= 0.0:
        return path[0, 1]
    if f >= n - 1:
        return path[n - 1, 1]
    k = int(f)
    r = f - k
    return path[k, 1] * (1.0 - r) + path[k + 1, 1] * r


@njit(cache=True)
def path_curvature(path, xq):
    dx = path[1, 0] - path[0, 0]
    y0, y1, y2 = path_y(path, xq - dx), path_y(path, xq), path_y(path, xq + dx)
    slope = (y2 - y0) / (2.0 * dx)
    return (y2 - 2.0 * y1 + y0) / (dx * dx) / (1.0 + slope * slope) ** 1.5


@njit(cache=True)
def wrap_angle(a):
    """a in [-pi, pi] (the same float when it already is): a heading error after the car has turned round."""
    if -math.pi <= a <= math.pi:
        return a
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def path_follower(x, d, path):
    """Handwheel angle of a path-following driver (rad): the steady-state steer for the path's curvature just
    ahead (feed-forward through the understeer gradient), plus a Stanley law at a point on the body axis: the heading error
    (wrapped to +-180 deg: a driver whose car spun round does not wind the handwheel on) and the atan of the
    lateral error over speed."""
    yaw = x[L.YAW]
    speed = max(x[L.U], 1.0)
    ahead = d[D_POINT]
    xf = x[L.X] + ahead * math.cos(yaw)
    yf = x[L.Y] + ahead * math.sin(yaw)
    dx = path[1, 0] - path[0, 0]
    heading = math.atan((path_y(path, xf + dx) - path_y(path, xf - dx)) / (2.0 * dx))
    error = (path_y(path, xf) - yf) * math.cos(heading)
    feedback = wrap_angle(heading - yaw) + math.atan(d[D_GAIN] * error / speed)
    kappa = path_curvature(path, x[L.X] + d[D_FF_PREVIEW] * speed)
    feedforward = (d[D_WHEELBASE] + d[D_KUS] * speed * speed) * kappa
    return (feedforward + feedback) * d[D_RATIO]


@njit(cache=True)
def driver_step(ds, x, t, h, d, path, u):
    """Advance the driver by h and write handwheel, drive torque and pedal pressure into u."""
    if int(d[D_STEER_TYPE]) == ST_PATH:
        target = path_follower(x, d, path) if t >= d[D_START] else 0.0
        if math.hypot(x[L.U], x[L.V]) < STANDSTILL_MPS:
            target = ds[DS_HW]                    # at a standstill there is no motion to steer: hands still
        rate = (target - ds[DS_HW]) / d[D_STEER_LAG]
        rmax = d[D_HW_RATE_MAX]
        ds[DS_HW] += h * min(max(rate, -rmax), rmax)
        hw = ds[DS_HW]
    else:
        hw = open_loop_handwheel(t, d)
    lim = d[D_HW_MAX]
    u[L.U_HANDWHEEL] = min(max(hw, -lim), lim)
    # speed: PI on the drive torque while holding, nothing once released
    torque = 0.0
    if int(d[D_SPEED_MODE]) == 1 and t < d[D_RELEASE]:
        err = d[D_TARGET] - x[L.U]
        ds[DS_SPEED_INT] += h * err
        torque = d[D_KP] * err + d[D_KI] * ds[DS_SPEED_INT]
    u[L.U_DRIVE] = torque
    # pedal: ramp to the set pressure between start and end
    pedal = 0.0
    if d[D_BRAKE_P] > 0.0 and d[D_BRAKE_START] <= t < d[D_BRAKE_END]:
        pedal = min(d[D_BRAKE_P], d[D_BRAKE_RATE] * (t - d[D_BRAKE_START]))
    u[L.U_PEDAL] = pedal


def new_driver_state() -> np.ndarray:
    return np.zeros(N_DRIVER_STATE)
