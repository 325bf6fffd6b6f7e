"""The ECU core: one pure, deterministic step per fixed period, no bus, clock or logging inside.

    conditioning -> estimation -> upper layer (intention, activation, coordination: the mode) -> lower layers
    (AFS angle, brake pressures) -> safety gate

Modes (ecu.modes): `none` (estimation only), `afs`, `esp`, `parallel` (both standalone controllers, exactly as
they run alone, without coordination: the paper's non-integrated baseline) and `integrated` (hierarchical: one
yaw-moment demand given first to the AFS while the front axle has lateral authority, the rest to the brakes).
"""
from __future__ import annotations

import math

from common.units import bar_to_pa, kmh_to_mps

from .afs import AfsController
from .calibration import Tuning
from .conditioning import check_inputs
from .esp import BrakeAllocator
from .estimation import Estimator
from .modes import Situation, mode_class
from .reference import desired_yaw_rate, sideslip_bound
from .signals import Commands, CycleLog, Faults, Inputs, Outputs
from .vehicle_model import VehicleModel


class EcuCore:
    def __init__(self, mode: str, vm: VehicleModel, tuning: Tuning):
        cls = mode_class(mode)
        self.mode_name, self.vm, self.tuning = mode, vm, tuning
        self.dt = tuning.period_s
        self.estimator = Estimator(vm, tuning.estimation)
        self.afs = AfsController(tuning.afs, vm)
        self.brakes = BrakeAllocator(tuning.esp, vm)
        self.mode = cls(tuning, vm, self.afs, self.brakes)
        self.beta_bound = sideslip_bound(tuning.reference)      # fixed by the calibration's friction
        self.yaw_error_prev = 0.0
        self.cycles = 0

    def step(self, inp: Inputs) -> Outputs:
        dt, vm, tu = self.dt, self.vm, self.tuning
        faults = Faults(timeout=inp.timeout, e2e=inp.e2e_error,
                        range=not inp.timeout and not check_inputs(inp, tu.plausibility))
        braked = tuple(p > bar_to_pa(tu.estimation.braked_wheel_bar) for p in self.brakes.pressure)
        if faults.any:
            return self._fault(inp, faults)
        est = self.estimator.update(inp, dt, self.brakes.moment_of(self.brakes.pressure), braked)
        v = est.speed_mps
        delta_driver = inp.handwheel / vm.steering_ratio
        r_d = desired_yaw_rate(delta_driver, v, vm, tu.reference)
        e_r = inp.yaw_rate - r_d
        e_r_dot = (e_r - self.yaw_error_prev) / dt if self.cycles else 0.0
        self.yaw_error_prev = e_r
        self.cycles += 1
        beta, beta_rate = est.beta_rad, est.beta_rate_radps
        oversteer = inp.yaw_rate * e_r > 0.0 or abs(beta) > self.beta_bound
        understeer = not oversteer and r_d * e_r < 0.0
        slip = self._wheel_slip(inp, v)
        d = self.mode.step(Situation(dt, v, inp.yaw_rate, r_d, e_r, e_r_dot, beta, beta_rate, oversteer,
                                     delta_driver, v < kmh_to_mps(tu.reference.min_speed_kmh)))
        afs_cmd = self.afs.update(d.afs_target, e_r, dt)
        pressures = self.brakes.update(d.esp_demand, slip, dt)
        log = CycleLog(
            speed_est=v, beta_est=beta, beta_model=est.beta_model_rad, beta_rate_est=beta_rate, ref_yaw_rate=r_d,
            yaw_error=e_r, yaw_accel_est=est.yaw_accel_radps2, lat_accel_cg=est.lat_accel_mps2,
            rear_slip_est=est.rear_slip_rad, model_trust=est.trust, beta_bound=self.beta_bound,
            road_wheel_driver=delta_driver, afs_target=d.afs_target if d.afs_target is not None else 0.0,
            yaw_moment=d.moment, oversteer=oversteer, understeer=understeer, afs_active=d.afs_on,
            esp_active=d.esp_on, afs_authority=d.afs_authority, moment_total=d.moment_total,
            moment_afs=d.moment_afs, front_slip_est=d.front_slip_est, slip_est_0=slip[0], slip_est_1=slip[1],
            slip_est_2=slip[2], slip_est_3=slip[3])
        return Outputs(self.brake_commands(afs_cmd, pressures, inp.master_pressure), faults, False, inp.sensor_counter,
                       log)

    def brake_commands(self, afs_cmd: float, esp: list[float], master: float) -> Commands:
        """The ESP's pressures on top of the driver's: a wheel it brakes is controlled at the master cylinder's
        pressure plus its own; the others follow the master cylinder."""
        ctl = tuple(1.0 if p > 0.0 else 0.0 for p in esp)
        cmd = tuple(min(master + p, self.brakes.pmax) if p > 0.0 else 0.0 for p in esp)
        return Commands(afs_cmd, cmd, ctl)

    def _wheel_slip(self, inp: Inputs, v: float) -> list[float]:
        out = []
        for w, y in zip(inp.wheel_speed, self.vm.wheel_y_m):
            ref = max(v - inp.yaw_rate * y, 1.0)
            out.append((ref - w) / ref)
        return out

    def _fault(self, inp: Inputs, faults: Faults) -> Outputs:
        """Bad inputs: no actuator command. The AFS ramps to zero, the brake requests are released, the mode
        and the estimator start again once the inputs are good."""
        self.mode.reset()
        fade = math.radians(self.vm.afs_max_deg) / self.tuning.fault_fade_s
        angle = self.afs.fade_out(fade * self.dt)
        self.brakes.release()
        self.estimator.restart()
        self.cycles = 0
        return Outputs(Commands(angle, (0.0,) * 4, (0.0,) * 4), faults, True, inp.sensor_counter, CycleLog(fault=1.0))
