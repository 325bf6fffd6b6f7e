"""Signal conditioning and estimation: vehicle speed from the wheel speeds and sideslip from yaw rate, lateral
acceleration and the single-track model. The ECU never sees the true sideslip.

Speed: the mean of the fastest two wheels not being braked by the ESP, each corrected to the CG for the yaw rate,
then bounded by what the longitudinal accelerometer allows since the last cycle (so one braked or spinning wheel
cannot pull it).
Sideslip: a complementary filter. Its fast path integrates the kinematics, beta' = a_y/v - r - (v'/v) beta; its
slow path is the rear-axle estimate of the linear single-track model, beta = l_r r/v - F_yr/C_r with
F_yr = (l_f m a_y - I_z r' + M_brake)/L, which holds whatever the front axle does (saturated, AFS-steered) as
long as the rear tyres are linear; the pull towards it fades as the rear slip angle leaves the linear range.
The lateral accelerometer reads a_y + g sin(roll); the roll is taken from the calibrated roll gradient.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import G
from typedtoml import bounds

from .signals import Inputs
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
    braking_speed_margin_mps2: float = field(default=0.3, metadata=bounds(gt=0, doc="while every wheel is braked:"
                                                                                   " how much faster than the"
                                                                                   " accelerometer the speed may"
                                                                                   " fall"))


@dataclass
class EstimatorState:
    speed_mps: float = 0.0
    beta_rad: float = 0.0
    yaw_rate_prev: float = 0.0
    yaw_accel: float = 0.0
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


class Estimator:
    def __init__(self, vm: VehicleModel, cal: Estimation):
        self.vm, self.cal = vm, cal
        self.state = EstimatorState()

    def restart(self) -> None:
        """Start again from the next inputs (after a fault): the speed is taken as measured, not filtered."""
        self.state.initialised = False

    def speed(self, inp: Inputs, dt: float, braked: tuple[bool, ...]) -> float:
        vm, s = self.vm, self.state
        at_cg = [w + inp.yaw_rate * y for w, y in zip(inp.wheel_speed, vm.wheel_y_m)]
        free = [v for v, b in zip(at_cg, braked) if not b]
        # the two fastest free wheels; every wheel braked: the fastest (the one ABS lets roll up anchors it)
        top = sorted(free, reverse=True)[:2] if free else [max(at_cg)]
        candidate = sum(top) / len(top)
        if not s.initialised:
            return candidate
        margin = self.cal.speed_accel_margin_mps2 * dt
        # every wheel braked (ABS holds them all slipping): the wheels read low, the accelerometer leads
        down = self.cal.braking_speed_margin_mps2 * dt if not free else margin
        lo = s.speed_mps + (inp.long_accel * dt) - down
        hi = s.speed_mps + (inp.long_accel * dt) + margin
        return min(max(candidate, lo), hi)

    def update(self, inp: Inputs, dt: float, brake_moment_nm: float, braked: tuple[bool, ...]) -> Estimate:
        vm, cal, s = self.vm, self.cal, self.state
        v = self.speed(inp, dt, braked)
        r = inp.yaw_rate
        if not s.initialised:
            s.yaw_rate_prev = r
        raw = (r - s.yaw_rate_prev) / dt
        k = dt / (cal.yaw_accel_filter_s + dt)
        s.yaw_accel += k * (raw - s.yaw_accel)
        ay_imu = inp.lat_accel - s.yaw_accel * vm.imu_x_m
        ay = ay_imu / (1.0 + G * vm.roll_gradient_radpmps2)
        vs = max(v, 1.0)
        fyr = (vm.lf_m * vm.mass_kg * ay - vm.yaw_inertia_kgm2 * s.yaw_accel + brake_moment_nm) / vm.wheelbase_m
        beta_model = vm.lr_m * r / vs - fyr / vm.cornering_stiffness_rear_npr
        rear_slip = -s.beta_rad + vm.lr_m * r / vs
        lin = math.radians(cal.rear_linear_slip_deg)
        trust = max(0.0, 1.0 - max(abs(rear_slip) - lin, 0.0) / lin)
        v_dot = (v - s.speed_mps) / dt if s.initialised else 0.0
        kin = ay / vs - r - v_dot / vs * s.beta_rad
        beta_rate = kin + cal.sideslip_blend_per_s * trust * (beta_model - s.beta_rad)
        if v < 2.0:
            s.beta_rad, beta_rate = 0.0, 0.0
        else:
            s.beta_rad = s.beta_rad + dt * beta_rate
        s.speed_mps, s.yaw_rate_prev, s.initialised = v, r, True
        return Estimate(v, s.beta_rad, beta_rate, beta_model, s.yaw_accel, ay, rear_slip, trust)
