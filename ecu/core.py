"""The ECU core: one pure, deterministic step per fixed period, no bus, clock or logging inside.

    conditioning -> estimation (speed, sideslip, friction, wheel kinematics) -> upper layer (intention bounded
    by the estimated friction, activation, coordination: the mode) -> lower layers (AFS angle, ESP pressures)
    -> ABS (the brakes' base layer, for the driver's pedal and the ESP alike) -> commands

A sensor out of its range, or a frame missing, stops control while it lasts (every wheel follows the pedal, the
AFS fades out, everything starts again once the inputs are good). A sensor that disagrees with the others
(ecu.plausibility) latches until the ECU restarts: the estimates are restarted without it, and control is reduced
to ABS while the wheel speeds, the longitudinal acceleration and the master pressure are good (the yaw rate, the
lateral acceleration or the handwheel implausible), else passive; nothing brakes on a poisoned estimate.

Modes (ecu.modes): `none` (estimation only, no actuator), `afs`, `esp`, `parallel` (both standalone controllers,
exactly as they run alone, without coordination: the paper's non-integrated baseline), `integrated` (hierarchical:
one yaw-moment demand split by the front axle's authority) and `allocation` (the same demand allocated each cycle
over the AFS and the four brakes, within each tyre's friction circle). Every mode but `none` has ABS.
"""
from __future__ import annotations

import dataclasses
import math

from common.units import bar_to_pa, kmh_to_mps

from .abs import AbsController
from .afs import AfsController
from .authority import authority, front_slip_angle
from .calibration import Tuning
from .conditioning import check_inputs
from .esp import BrakeAllocator
from .estimation import Estimator
from .filters import lag
from .friction import FrictionEstimator, FrictionInputs
from .hydraulics import WheelPressures
from .modes import Demand, Situation, mode_class
from .plausibility import PlausibilityMonitor, abs_only, sensor_mask
from .reference import desired_yaw_rate, sideslip_bound, steady_sideslip, yaw_error
from .signals import Commands, CycleLog, Faults, Inputs, Outputs
from .split import SplitMoment, equivalent_steer, intended_steer
from .traction import TractionControl
from .vehicle_model import VehicleModel
from .wheels import WheelMotion, wheel_motion

CONTROL_MARGIN_PA = bar_to_pa(0.5)     # a wheel whose target is this close to the master cylinder's just follows it


class EcuCore:
    def __init__(self, mode: str, vm: VehicleModel, tuning: Tuning):
        cls = mode_class(mode)
        self.mode_name, self.vm, self.tuning = mode, vm, tuning
        self.dt = tuning.period_s
        self.estimator = Estimator(vm, tuning.estimation)
        self.friction = FrictionEstimator(vm, tuning.friction)
        self.mu = tuning.friction.prior
        self.afs = AfsController(tuning.afs, vm)
        self.brakes = BrakeAllocator(tuning.esp, vm)
        self.abs = AbsController(tuning.abs, self.brakes.pmax) if cls.actuates else None
        self.traction = TractionControl(tuning.traction) if cls.actuates else None
        self.mode = cls(tuning, vm, self.afs, self.brakes)
        self.yaw_error_prev = 0.0
        self.r_lagged: float | None = None     # the reference through reference.understeer_lag_s
        self.cycles = 0
        self.hydraulics = WheelPressures(vm)
        self.split = SplitMoment(tuning.split)
        self.monitor = PlausibilityMonitor(vm, tuning.plausibility)
        self.implausible: list[str] = []       # the sensors found implausible (latched)

    def step(self, inp: Inputs) -> Outputs:
        dt, vm, tu = self.dt, self.vm, self.tuning
        faults = Faults(timeout=inp.timeout, e2e=inp.e2e_error,
                        range=not inp.timeout and not check_inputs(inp, tu.ranges))
        if faults.any:
            return self._fault(inp, faults)
        wheel_pressure = self.hydraulics.update(dt)
        braked = tuple(p > bar_to_pa(tu.estimation.braked_wheel_bar) for p in wheel_pressure)
        brake_force = self.brakes.forces_of(wheel_pressure)
        brake_moment = self.brakes.moment_of(wheel_pressure, brake_force)
        if self.implausible:
            return self._degraded(inp, wheel_pressure, braked)
        delta_driver = vm.road_wheel(inp.handwheel)
        est = self.estimator.update(inp, dt, brake_moment, braked, self.mu, delta_driver + self.afs.command)
        if self.monitor.update(inp, est.speed_mps, dt, braked).any:
            self.implausible = self.monitor.faults.names()
            self.estimator.restart()                    # every estimate may be poisoned: start them again
            self.friction.reset()
            self.mu = tu.friction.prior
            self.split.reset()
            self.mode.reset()
            self.brakes.release()
            return self._degraded(inp, wheel_pressure, braked)
        v = est.speed_mps
        beta, beta_rate = est.beta_rad, est.beta_rate_radps
        motion = wheel_motion(vm, v, beta, inp.yaw_rate, delta_driver + self.afs.command, inp.wheel_speed)
        fe = self.friction.update(FrictionInputs(
            dt, v, inp.yaw_rate, est.lat_accel_mps2, inp.long_accel, delta_driver + self.afs.command, beta,
            motion.slip, any(braked), est.yaw_accel_radps2, est.beta_error_rad, brake_moment, brake_force))
        mu = self.mu = fe.mu
        caps = tuple(c if a else math.inf for a, c in zip(self.abs.active, self.abs.cap)) if self.abs else \
            (math.inf,) * 4
        base = tuple(min(inp.master_pressure, c) for c in caps)      # the driver's pressure as ABS lets it through
        pedal = inp.master_pressure > bar_to_pa(tu.abs.min_request_bar)         # the driver brakes
        # the brakes' moment as the wheels have it (the hydraulics' lag: the pedal's pressure reaches them later)
        m_split = self.split.update(brake_moment, bool(self.abs and any(self.abs.active)),
                                    est.lat_accel_mps2, dt, pedal)
        delta_split = equivalent_steer(vm, m_split, tu.split.braked_stiffness)
        feed_forward = -tu.split.compensation * delta_split if self.mode.steers else 0.0
        feed_forward = max(-self.afs.limit, min(self.afs.limit, feed_forward))
        intended = intended_steer(vm, delta_driver + delta_split + feed_forward, m_split, tu.split)
        r_d = desired_yaw_rate(intended, v, vm, tu.reference, mu)
        beta_bound = sideslip_bound(tu.reference, mu)
        self.r_lagged = lag(self.r_lagged if self.cycles else None, r_d, dt, tu.reference.understeer_lag_s)
        e_r = yaw_error(inp.yaw_rate, r_d, self.r_lagged)
        e_r_dot = (e_r - self.yaw_error_prev) / dt if self.cycles else 0.0
        self.yaw_error_prev = e_r
        self.cycles += 1
        oversteer = inp.yaw_rate * e_r > 0.0 or abs(beta) > beta_bound
        alpha_f = front_slip_angle(delta_driver + self.afs.command, beta, inp.yaw_rate, v, vm)
        s = Situation(
            dt, v, inp.yaw_rate, r_d, e_r, e_r_dot, beta, beta_rate, oversteer, delta_driver,
            v < kmh_to_mps(tu.reference.min_speed_kmh), mu=mu, beta_bound=beta_bound, front_slip=alpha_f,
            authority=authority(alpha_f, mu, tu.authority), lat_accel=est.lat_accel_mps2, long_accel=inp.long_accel,
            yaw_accel=est.yaw_accel_radps2, master_pressure=inp.master_pressure, abs_cap=caps,
            base_pressure=base, split_steer=feed_forward,
            beta_excess=beta - steady_sideslip(vm, v, est.lat_accel_mps2))
        d = self.mode.step(s)
        if self.monitor.suspect:
            d = Demand()                # the yaw rate is in doubt this cycle: no intervention on it
        afs_cmd = self.afs.update(d.afs_target, e_r, dt)
        esp = self.brakes.update(d.esp_demand, dt)
        if self.traction:
            spin = self.traction.update(motion.slip, motion.plane_speed, v, pedal, dt)
            esp = [max(p, q) if p >= 0.0 else p for p, q in zip(esp, spin)]
        straight = abs(est.lat_accel_mps2) < tu.split.max_lat_accel_mps2
        commands = self.brake_commands(afs_cmd, esp, inp.master_pressure, caps, motion, wheel_pressure, v, mu,
                                       straight)
        log = CycleLog(
            speed_est=v, beta_est=beta, beta_model=est.beta_model_rad, beta_rate_est=beta_rate, ref_yaw_rate=r_d,
            yaw_error=e_r, yaw_accel_est=est.yaw_accel_radps2, lat_accel_cg=est.lat_accel_mps2,
            rear_slip_est=est.rear_slip_rad, model_trust=est.trust, beta_bound=beta_bound,
            road_wheel_driver=delta_driver, afs_target=d.afs_target if d.afs_target is not None else 0.0,
            yaw_moment=d.moment, oversteer=oversteer, understeer=s.understeer, afs_active=d.afs_on,
            esp_active=d.esp_on, afs_authority=d.afs_authority, moment_total=d.moment_total,
            moment_afs=d.moment_afs, front_slip_est=alpha_f, slip_est_0=motion.slip[0], slip_est_1=motion.slip[1],
            slip_est_2=motion.slip[2], slip_est_3=motion.slip[3], mu_est=mu, mu_confidence=fe.confidence,
            abs_active=float(any(self.abs.active)) if self.abs else 0.0)
        return Outputs(commands, faults, False, inp.sensor_counter, log)

    def brake_commands(self, afs_cmd: float, esp: list[float], master: float, caps, motion: WheelMotion,
                       wheel_pressure: list[float], speed: float, mu: float, straight: bool = False) -> Commands:
        """Each wheel's request is the driver's master-cylinder pressure (as ABS let it through last cycle, `caps`)
        plus the ESP's change, which may take pressure off; ABS lowers it where the wheel would lock. A wheel is
        controlled (its valves hold it at the target) where the target differs from the master cylinder's; the
        others follow the pedal. `straight`: the car runs straight enough for a split-friction rear lead."""
        request = [min(master + max(p, 0.0), self.brakes.pmax) for p in esp]
        target = self.abs.update(request, motion.slip, motion.plane_speed, wheel_pressure, speed, mu, self.dt,
                                 esp, straight) if self.abs else request
        # pressure taken off: below what the wheel had (the driver's through ABS)
        target = [min(p, max(min(master, c) + d, 0.0)) if d < 0.0 else p for p, c, d in zip(target, caps, esp)]
        ctl = tuple(1.0 if abs(p - master) > CONTROL_MARGIN_PA else 0.0 for p in target)
        self.hydraulics.command([p if c else master for p, c in zip(target, ctl)])
        return Commands(afs_cmd, tuple(p if c else 0.0 for p, c in zip(target, ctl)), ctl)

    def _degraded(self, inp: Inputs, wheel_pressure: list[float], braked: tuple[bool, ...]) -> Outputs:
        """A sensor is implausible: ABS alone on the driver's pedal, from estimates that leave the faulty sensors
        out (ecu.plausibility.abs_only), else passive. The monitor goes on checking the other sensors."""
        names, faults = self.implausible, Faults(plausibility=True)
        if not self.abs or not abs_only(names):
            out = self._fault(inp, faults)
            out.log.implausible = float(sensor_mask(names))
            return out
        dt, vm = self.dt, self.vm
        clean = self._without(inp, names)
        delta = vm.road_wheel(clean.handwheel)
        v = self.estimator.update(clean, dt, 0.0, braked, self.mu, delta).speed_mps
        motion = wheel_motion(vm, v, 0.0, clean.yaw_rate, delta, inp.wheel_speed)
        caps = tuple(c if a else math.inf for a, c in zip(self.abs.active, self.abs.cap))
        angle = self.afs.fade_out(math.radians(vm.afs_max_deg) / self.tuning.fault_fade_s * dt)
        self.brakes.release()
        commands = self.brake_commands(angle, [0.0] * 4, inp.master_pressure, caps, motion, wheel_pressure, v,
                                       self.mu)
        self.monitor.update(inp, v, dt, braked)
        self.implausible = self.monitor.faults.names()
        log = CycleLog(speed_est=v, road_wheel_driver=delta, slip_est_0=motion.slip[0], slip_est_1=motion.slip[1],
                       slip_est_2=motion.slip[2], slip_est_3=motion.slip[3], mu_est=self.mu,
                       abs_active=float(any(self.abs.active)), implausible=float(sensor_mask(names)))
        return Outputs(commands, faults, True, inp.sensor_counter, log)

    def _without(self, inp: Inputs, names: list[str]) -> Inputs:
        """The inputs with the faulty sensors replaced by what the good ones say (a_y/v for the yaw rate, v r for
        the lateral acceleration, else zero; a straight handwheel)."""
        v = max(self.estimator.state.speed_mps, 1.0)
        yaw_ok, lat_ok = "yaw_rate" not in names, "lat_accel" not in names
        return dataclasses.replace(
            inp, yaw_rate=inp.yaw_rate if yaw_ok else (inp.lat_accel / v if lat_ok else 0.0),
            lat_accel=inp.lat_accel if lat_ok else (inp.yaw_rate * v if yaw_ok else 0.0),
            handwheel=inp.handwheel if "handwheel" not in names else 0.0)

    def _fault(self, inp: Inputs, faults: Faults) -> Outputs:
        """Bad inputs: no actuator command. The AFS ramps to zero, the brake requests are released (every wheel
        follows the pedal), the mode, ABS and the estimator start again once the inputs are good."""
        self.mode.reset()
        fade = math.radians(self.vm.afs_max_deg) / self.tuning.fault_fade_s
        angle = self.afs.fade_out(fade * self.dt)
        self.brakes.release()
        if self.abs:
            self.abs.reset()
            self.traction.reset()
        self.estimator.restart()
        self.split.reset()
        self.friction.reset()
        self.mu = self.tuning.friction.prior
        self.cycles = 0
        self.hydraulics.command([inp.master_pressure if math.isfinite(inp.master_pressure) else 0.0] * 4)
        return Outputs(Commands(angle, (0.0,) * 4, (0.0,) * 4), faults, True, inp.sensor_counter, CycleLog(fault=1.0))
