"""Signal conditioning and estimation: vehicle speed from the wheel speeds and sideslip from yaw rate, lateral
acceleration and the single-track model. The ECU never sees the true sideslip.

Speed: each wheel's reading corrected for its loaded rolling radius (its load from the accelerations) and taken to
the CG for the yaw rate; of the wheels the ESP does not brake, the mean of the fastest two while anything brakes
(the least braked) and of the slowest two otherwise (a driven or unloaded wheel spins); then bounded by what the
pitch-corrected longitudinal accelerometer allows since the last cycle (so one braked or spinning wheel cannot pull
it), more tightly while the driver brakes (every wheel may slip).
Sideslip: a complementary filter. Its fast path integrates the kinematics, beta' = a_y/v - r - (v'/v) beta; its
slow path is the rear-axle estimate of the single-track model, beta = l_r r/v - alpha_r(F_yr) with
F_yr = (l_f m a_y - I_z r' + M_brake)/L, which holds whatever the front axle does (saturated, AFS-steered): the
rear axle's kinematic slip angle for that force comes from its nonlinear characteristic (ecu.tyres: load transfer,
compliance and roll steer) at the road friction the friction estimator gives (else the prior), with the rear's
load under braking. The pull towards it fades as the rear axle approaches its limit (its utilisation at that
friction), where a small force error is a large slip error, and as its kinematic slip leaves the linear range.
The lateral accelerometer reads a_y + g sin(roll); the roll is taken from the calibrated roll gradient.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import G, bar_to_pa
from typedtoml import bounds

from .signals import Inputs
from .tyres import LateralAxle
from .vehicle_model import VehicleModel


@dataclass(frozen=True)
class Estimation:
    sideslip_blend_per_s: float = field(default=1.0, metadata=bounds(gt=0, doc="complementary filter: pull of"
                                                                               " the model estimate, 1/s"))
    rear_linear_slip_deg: float = field(default=4.0, metadata=bounds(gt=0, doc="rear slip angle up to which the"
                                                                               " model estimate is trusted"))
    yaw_accel_filter_s: float = field(default=0.03, metadata=bounds(gt=0))
    braked_wheel_bar: float = field(default=2.0, metadata=bounds(ge=0, doc="a wheel with more request is not"
                                                                           " used for the speed"))
    speed_accel_margin_mps2: float = field(default=2.0, metadata=bounds(gt=0))
    stopped_decel_mps2: float = field(default=1.0, metadata=bounds(ge=0, doc="... as long as it decelerates"
                                                                          " more than this, m/s^2"))
    friction_prior: float = field(default=1.0, metadata=bounds(gt=0, le=1.5, doc="road friction for the rear"
                                                                             " axle's model when none is given"))
    trust_utilisation_start: float = field(default=0.6, metadata=bounds(gt=0, le=1, doc="the rear axle's"
                                                                                   " utilisation where the pull"
                                                                                   " towards the model starts"
                                                                                   " to fade"))
    trust_utilisation_end: float = field(default=0.95, metadata=bounds(gt=0, le=1.5, doc="... and is gone"))
    model_error_deg: float = field(default=0.2, metadata=bounds(gt=0, doc="the sideslip estimate's uncertainty"
                                                                          " where the model holds, deg"))
    speed_error_relative: float = field(default=0.02, metadata=bounds(ge=0, doc="the speed's relative error"
                                                                               " (wheel slip, radii), for the"
                                                                               " uncertainty's growth"))
    accel_error_mps2: float = field(default=0.05, metadata=bounds(ge=0, doc="the lateral acceleration's error at"
                                                                           " the CG, for the same"))
    braking_master_bar: float = field(default=2.0, metadata=bounds(ge=0, doc="the driver brakes: more master"
                                                                             " pressure than this, bar"))
    speed_decel_margin_braking_mps2: float = field(default=0.2, metadata=bounds(
        gt=0, doc="while the driver brakes every wheel may slip: the speed falls at most this much faster than the"
                  " (pitch-corrected) accelerometer says, m/s^2"))


@dataclass
class EstimatorState:
    speed_mps: float = 0.0
    beta_rad: float = 0.0
    yaw_rate_prev: float = 0.0
    yaw_accel: float = 0.0
    beta_error_rad: float = 0.0
    initialised: bool = False


@dataclass(frozen=True)
class Estimate:
    speed_mps: float
    beta_rad: float
    beta_rate_radps: float
    beta_model_rad: float
    yaw_accel_radps2: float
    lat_accel_mps2: float
    rear_slip_rad: float
    trust: float
    beta_error_rad: float = 0.0     # the sideslip estimate's uncertainty: grows while it integrates the kinematics


class Estimator:
    def __init__(self, vm: VehicleModel, cal: Estimation):
        self.vm, self.cal = vm, cal
        self.state = EstimatorState()
        self.rear = LateralAxle.of(vm, "rear")

    def restart(self) -> None:
        """Start again from the next inputs (after a fault): the speed is taken as measured, not filtered."""
        self.state.initialised = False

    def speed(self, inp: Inputs, dt: float, braked: tuple[bool, ...], road_wheel: float = 0.0) -> float:
        vm, s = self.vm, self.state
        ax = inp.long_accel / (1.0 + G * vm.pitch_gradient_radpmps2)
        ay = inp.lat_accel / (1.0 + G * vm.roll_gradient_radpmps2)
        # each wheel's speed over ground at the CG: its reading on its loaded rolling radius (a loaded tyre rolls
        # on a smaller one than the sensor's nominal radius) is its velocity in its own plane,
        # (v cos beta - r y) cos delta + (v sin beta + r x) sin delta, solved for v (at full lock a front wheel
        # reads cos 35 deg = 0.82 of it)
        shrink = (vm.rolling_radius_per_load_front_mpn,) * 2 + (vm.rolling_radius_per_load_rear_mpn,) * 2
        static = vm.static_wheel_load_n[0], vm.static_wheel_load_n[0], vm.static_wheel_load_n[1], \
            vm.static_wheel_load_n[1]
        r, beta = inp.yaw_rate, s.beta_rad
        at_cg = []
        for i, (w, k, fz, f0, y) in enumerate(zip(inp.wheel_speed, shrink, vm.wheel_loads_n(ay, ax), static,
                                                    vm.wheel_y_m)):
            d, x = (road_wheel, vm.lf_m) if i < 2 else (0.0, -vm.lr_m)
            plane = w * (1.0 - k * (fz - f0) / vm.wheel_radius_m)
            at_cg.append((plane + r * y * math.cos(d) - r * x * math.sin(d)) / max(math.cos(beta - d), 0.5))
        free = sorted((v for v, b in zip(at_cg, braked) if not b), reverse=True) or sorted(at_cg, reverse=True)
        driver_brakes = inp.master_pressure > bar_to_pa(self.cal.braking_master_bar)
        if driver_brakes or any(braked) or len(free) < 3:
            pick = free[:2]                     # braking slows every wheel: the least braked are the fastest
        else:
            pick = free[-2:]                    # driving spins the driven (and the unloaded) wheels: the slowest
        candidate = sum(pick) / len(pick)
        if not s.initialised:
            return candidate
        margin = self.cal.speed_accel_margin_mps2 * dt
        down = margin
        if driver_brakes and ax < -self.cal.stopped_decel_mps2:
            # (a braked car that no longer decelerates has stopped: then the wheels tell)
            down = self.cal.speed_decel_margin_braking_mps2 * dt
        lo = s.speed_mps + ax * dt - down
        hi = s.speed_mps + ax * dt + margin
        return min(max(candidate, lo), hi)

    def update(self, inp: Inputs, dt: float, brake_moment_nm: float, braked: tuple[bool, ...],
               friction: float | None = None, road_wheel: float = 0.0) -> Estimate:
        """One cycle. `friction`: the road friction estimate (ecu.friction), else the calibration's prior;
        `road_wheel`: the front wheels' steer (the driver's and the AFS's), rad."""
        vm, cal, s = self.vm, self.cal, self.state
        v = self.speed(inp, dt, braked, road_wheel)
        r = inp.yaw_rate
        if not s.initialised:
            s.yaw_rate_prev = r
        raw = (r - s.yaw_rate_prev) / dt
        k = dt / (cal.yaw_accel_filter_s + dt)
        s.yaw_accel += k * (raw - s.yaw_accel)
        ay_imu = inp.lat_accel - s.yaw_accel * vm.imu_x_m
        ay = ay_imu / (1.0 + G * vm.roll_gradient_radpmps2)
        vs = max(v, 1.0)
        mu = cal.friction_prior if friction is None else friction
        fyr = (vm.lf_m * vm.mass_kg * ay - vm.yaw_inertia_kgm2 * s.yaw_accel + brake_moment_nm) / vm.wheelbase_m
        ax = inp.long_accel / (1.0 + G * vm.pitch_gradient_radpmps2)
        load_r = max(1.0 + vm.mass_kg * ax * vm.cg_height_m / (vm.wheelbase_m * 2 * vm.static_wheel_load_n[1]), 0.2)
        alpha_r, u_r = self.rear.slip(fyr, ay, mu, load_r)
        beta_model = vm.lr_m * r / vs - alpha_r
        rear_slip = -s.beta_rad + vm.lr_m * r / vs
        lin = math.radians(cal.rear_linear_slip_deg) * mu
        trust_slip = max(0.0, 1.0 - max(abs(rear_slip) - lin, 0.0) / lin)
        span = cal.trust_utilisation_end - cal.trust_utilisation_start
        trust_use = min(max((cal.trust_utilisation_end - u_r) / span, 0.0), 1.0)
        trust = min(trust_slip, trust_use)
        v_dot = (v - s.speed_mps) / dt if s.initialised else 0.0
        kin = ay / vs - r - v_dot / vs * s.beta_rad
        beta_rate = kin + cal.sideslip_blend_per_s * trust * (beta_model - s.beta_rad)
        # its uncertainty: the kinematics drift with the speed's and the acceleration's errors, the model's pull
        # bounds it
        floor = math.radians(cal.model_error_deg)
        drift = (cal.speed_error_relative * abs(ay) + cal.accel_error_mps2) / vs
        pull = cal.sideslip_blend_per_s * trust
        s.beta_error_rad = max(s.beta_error_rad + dt * (drift - pull * (s.beta_error_rad - floor)), floor)
        if v < 2.0:
            s.beta_rad, beta_rate, s.beta_error_rad = 0.0, 0.0, floor
        else:
            s.beta_rad = s.beta_rad + dt * beta_rate
        s.speed_mps, s.yaw_rate_prev, s.initialised = v, r, True
        return Estimate(v, s.beta_rad, beta_rate, beta_model, s.yaw_accel, ay, rear_slip, trust, s.beta_error_rad)
