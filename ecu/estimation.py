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

from common.units import G, bar_to_pa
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
        free = sorted((v for v, b in zip(at_cg, braked) if not b), reverse=True) or sorted(at_cg, reverse=True)
        driver_brakes = inp.master_pressure > bar_to_pa(self.cal.braking_master_bar)
        if driver_brakes or any(braked) or len(free) < 3:
            pick = free[:2]                     # braking slows every wheel: the least braked are the fastest
        else:
            # the middle ones: neither a spinning nor a slow wheel, and in a turn one loaded and one unloaded
            # wheel (a loaded tyre rolls on a smaller radius than the sensor's nominal one, an unloaded on a
            # larger: the two outer wheels alone read fast)
            n = len(free)
            pick = free[(n - 1) // 2:n // 2 + 1]
        candidate = sum(pick) / len(pick)
        if not s.initialised:
            return candidate
        ax = inp.long_accel / (1.0 + G * vm.pitch_gradient_radpmps2)
        margin = self.cal.speed_accel_margin_mps2 * dt
        down = margin
        if driver_brakes:
            down = self.cal.speed_decel_margin_braking_mps2 * dt
        lo = s.speed_mps + ax * dt - down
        hi = s.speed_mps + ax * dt + margin
        return min(max(candidate, lo), hi)

    def update(self, inp: Inputs, dt: float, brake_moment_nm: float, braked: tuple[bool, ...],
               friction: float | None = None) -> Estimate:
        """One cycle. `friction`: the road friction estimate (ecu.friction), else the calibration's prior."""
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
