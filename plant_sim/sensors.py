"""The ESC sensor cluster: four wheel speeds, yaw rate, lateral and longitudinal acceleration at the sensor
position, handwheel angle and master-cylinder pressure, with optional noise, bias and resolution from a seed, and
the scenario's sensor faults (plant_sim.faults) on what it sends.

Wheel speeds are the wheels' circumferential speeds at the nominal (static) dynamic radius, as an ESC converts its
tooth counts. The accelerometers read specific force in body axes at the sensor, gravity included, so a rolled body
shows g sin(roll) in the lateral channel as a real one does.
"""
from __future__ import annotations

import math

import numpy as np

from common.jit import njit

from . import layout as L
from .faults import SensorFaults
from .model import N_WS, evaluate
from .params import Sensors

# the cluster's configuration as the compiled reading takes it (one vector: one argument to dispatch)
C_WS_NOISE, C_YAW_BIAS, C_YAW_NOISE, C_YAW_RES, C_LAT_BIAS, C_ACC_NOISE, C_ACC_RES, C_HW_NOISE, C_HW_RES, \
    C_P_NOISE, C_IMU, C_G = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 13
N_CFG = 14


class SensorCluster:
    def __init__(self, cfg: Sensors, p: np.ndarray, road: np.ndarray, radii: tuple[float, ...],
                 faults: SensorFaults | None = None):
        self.cfg, self.p, self.road = cfg, p, road
        self.faults = faults or SensorFaults()
        self.radii = np.asarray(radii)
        self.rng = np.random.default_rng(cfg.seed)
        self._ws = np.zeros(N_WS)
        self._y = np.zeros(L.N_OUT)
        self._hw_prev: float | None = None
        self._vec = config_vector(cfg, float(p[L.P_G]))
        self._noise = np.zeros(7)

    @classmethod
    def for_run(cls, run, cfg: Sensors | None = None) -> "SensorCluster":
        """The cluster of a `simulate.Run`'s vehicle (or `cfg`), on its parameters, road and tyre radii, with its
        scenario's sensor faults."""
        cfg = run.vehicle.spec.sensors if cfg is None else cfg
        return cls(cfg, run.p, run.prep.road, run.prep.derived.dynamic_radii_m,
                   SensorFaults(run.scenario.sensor_faults))

    def read(self, x: np.ndarray, u: np.ndarray, dt: float, t: float) -> np.ndarray:
        """The reading sent at time t from state x and inputs u, laid out by `layout.SENSORS`; `dt` since the
        last one. Faulty sensors send what their fault makes of it (a dropout sends 0: see `invalid`)."""
        first = self._hw_prev is None
        n = self.rng.standard_normal(7) if self._noisy else self._noise
        out = np.empty(L.N_SENSORS)
        reading(x, u, self.p, self.road, self._ws, self._y, self.radii, self._vec, n,
                0.0 if first else self._hw_prev, first, dt, out)
        self._hw_prev = float(u[L.U_HANDWHEEL])
        if self.faults:
            self.faults.apply(out, t)
        return out

    def invalid(self, t: float) -> frozenset[str]:
        """The slots whose sensors report their values invalid at t (their quality bits go out cleared)."""
        return self.faults.invalid(t)

    @property
    def _noisy(self) -> bool:
        c = self.cfg
        return any(v > 0 for v in (c.wheel_speed_noise_mps, c.yaw_rate_noise_radps, c.accel_noise_mps2,
                                   c.handwheel_noise_rad, c.pressure_noise_pa))


def config_vector(c: Sensors, g: float) -> np.ndarray:
    v = np.zeros(N_CFG)
    v[[C_WS_NOISE, C_YAW_BIAS, C_YAW_NOISE, C_YAW_RES, C_LAT_BIAS, C_ACC_NOISE, C_ACC_RES, C_HW_NOISE, C_HW_RES,
       C_P_NOISE]] = (c.wheel_speed_noise_mps, c.yaw_rate_bias_radps, c.yaw_rate_noise_radps,
                      c.yaw_rate_resolution_radps, c.lat_accel_bias_mps2, c.accel_noise_mps2,
                      c.accel_resolution_mps2, c.handwheel_noise_rad, c.handwheel_resolution_rad, c.pressure_noise_pa)
    v[C_IMU:C_IMU + 3] = c.imu_position_m
    v[C_G] = g
    return v


@njit(cache=True)
def reading(x, u, p, road, ws, y, radii, c, n, hw_prev, first, dt, out):
    """The sensor reading into `out` (layout.SENSORS) from state x and inputs u, with the noise draws n (7) and
    the handwheel angle of the last reading (`first`: there was none, the rate is 0)."""
    evaluate(x, u, p, road, ws, y)
    fx, fy = specific_force(x, y, c[C_IMU], c[C_IMU + 1], c[C_IMU + 2], c[C_G])
    for i in range(4):
        w = x[L.OMEGA + i] * radii[i] + c[C_WS_NOISE] * n[0]
        out[L.S_WHEEL_SPEED + i] = w if (w >= 0.0 or w != w) else 0.0      # np.maximum(w, 0.0)
    out[L.S_YAW_RATE] = _q(x[L.R] + c[C_YAW_BIAS] + c[C_YAW_NOISE] * n[1], c[C_YAW_RES])
    out[L.S_LAT_ACCEL] = _q(fy + c[C_LAT_BIAS] + c[C_ACC_NOISE] * n[2], c[C_ACC_RES])
    out[L.S_LONG_ACCEL] = _q(fx + c[C_ACC_NOISE] * n[3], c[C_ACC_RES])
    hw = u[L.U_HANDWHEEL]
    out[L.S_HANDWHEEL] = _q(hw + c[C_HW_NOISE] * n[4], c[C_HW_RES])
    out[L.S_HANDWHEEL_RATE] = 0.0 if first else (hw - hw_prev) / dt
    pressure = u[L.U_PEDAL] + c[C_P_NOISE] * n[5]
    pressure = 0.0 if 0.0 > pressure else pressure                          # max(pressure, 0.0)
    out[L.S_MASTER_PRESSURE] = pressure
    out[L.S_BRAKE_SWITCH] = 1.0 if pressure > L.BRAKE_SWITCH_PA else 0.0


@njit(cache=True)
def specific_force(x, y, rx, ry, rz, g):
    """What an accelerometer at (rx, ry, rz) (body axes from the CG) reads, x and y: the point's acceleration
    v' + w x v + w' x rho + w x (w x rho), minus gravity, in body axes."""
    u, v, w = x[L.U], x[L.U + 1], x[L.U + 2]
    p, q, r = x[L.P], x[L.P + 1], x[L.P + 2]
    dp, dq, dr = y[L.Y_WDOT], y[L.Y_WDOT + 1], y[L.Y_WDOT + 2]
    # w x rho, then w x (w x rho)
    ax, ay, az = q * rz - r * ry, r * rx - p * rz, p * ry - q * rx
    pitch, roll = x[L.PITCH], x[L.ROLL]
    gbx, gby = -g * -math.sin(pitch), -g * (math.cos(pitch) * math.sin(roll))
    fx = y[L.Y_VDOT] + (q * w - r * v) + (dq * rz - dr * ry) + (q * az - r * ay) - gbx
    fy = y[L.Y_VDOT + 1] + (r * u - p * w) + (dr * rx - dp * rz) + (r * ax - p * az) - gby
    return fx, fy


@njit(cache=True)
def _q(value, resolution):
    if resolution > 0 and math.isfinite(value):
        return round(value / resolution) * resolution
    return value
