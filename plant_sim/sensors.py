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

from . import layout as L
from .faults import SensorFaults
from .model import N_WS, evaluate
from .params import Sensors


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
        evaluate(x, u, self.p, self.road, self._ws, self._y)
        c = self.cfg
        f = specific_force(x, self._y, c.imu_position_m, self.p[L.P_G])
        wheels = x[L.OMEGA:L.OMEGA + 4] * self.radii
        hw = u[L.U_HANDWHEEL]
        rate = 0.0 if self._hw_prev is None else (hw - self._hw_prev) / dt
        self._hw_prev = hw
        n = self.rng.standard_normal(7) if self._noisy else np.zeros(7)
        out = np.empty(L.N_SENSORS)
        out[L.S_WHEEL_SPEED:L.S_WHEEL_SPEED + 4] = np.maximum(wheels + c.wheel_speed_noise_mps * n[0], 0.0)
        out[L.S_YAW_RATE] = _q(x[L.R] + c.yaw_rate_bias_radps + c.yaw_rate_noise_radps * n[1],
                               c.yaw_rate_resolution_radps)
        out[L.S_LAT_ACCEL] = _q(f[1] + c.lat_accel_bias_mps2 + c.accel_noise_mps2 * n[2], c.accel_resolution_mps2)
        out[L.S_LONG_ACCEL] = _q(f[0] + c.accel_noise_mps2 * n[3], c.accel_resolution_mps2)
        out[L.S_HANDWHEEL] = _q(hw + c.handwheel_noise_rad * n[4], c.handwheel_resolution_rad)
        out[L.S_HANDWHEEL_RATE] = rate
        pressure = max(float(u[L.U_PEDAL] + c.pressure_noise_pa * n[5]), 0.0)
        out[L.S_MASTER_PRESSURE] = pressure
        out[L.S_BRAKE_SWITCH] = float(pressure > L.BRAKE_SWITCH_PA)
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


def cross(a, b) -> tuple[float, float, float]:
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def specific_force(x: np.ndarray, y: np.ndarray, rho, g: float) -> tuple[float, float, float]:
    """What an accelerometer at rho (body axes from the CG) reads: the point's acceleration
    v' + w x v + w' x rho + w x (w x rho), minus gravity, in body axes (scalar arithmetic: a few microseconds)."""
    vb, wb = x[L.U:L.U + 3].tolist(), x[L.P:L.P + 3].tolist()
    vdot, wdot = y[L.Y_VDOT:L.Y_VDOT + 3].tolist(), y[L.Y_WDOT:L.Y_WDOT + 3].tolist()
    c1, c2, c3 = cross(wb, vb), cross(wdot, rho), cross(wb, cross(wb, rho))
    pitch, roll = float(x[L.PITCH]), float(x[L.ROLL])
    gb = (-g * -math.sin(pitch), -g * (math.cos(pitch) * math.sin(roll)), -g * (math.cos(pitch) * math.cos(roll)))
    return tuple(vdot[k] + c1[k] + c2[k] + c3[k] - gb[k] for k in range(3))


def _q(value: float, resolution: float) -> float:
    return float(round(value / resolution) * resolution) if resolution > 0 else float(value)
