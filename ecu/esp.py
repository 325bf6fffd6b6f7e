"""Lower layer, brakes: the ESP corrective yaw moment and its wheel pressures.

The moment law is PD on the yaw-rate error plus PD on the sideslip. Its allocation: oversteer brakes the front
outer wheel, understeer the rear inner one; a brake force F at a wheel on half-track t/2 gives |M| = F t/2, and the
force comes from the pressure through the brake gain and the wheel radius. While the driver brakes, what that wheel
cannot add (ABS's cap, the pressure limit) comes from taking pressure off the other wheel of its axle. Each wheel's
change is limited in pressure and rate; the ABS below it (ecu.abs) keeps a braked wheel from locking.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import PA_PER_BAR, bar_to_pa
from common.wheels import FL, FR, RL, RR, is_front, other_side
from typedtoml import bounds

from .activation import Activation
from .vehicle_model import VehicleModel

POS = bounds(gt=0)


@dataclass(frozen=True)
class EspTuning:
    activation: Activation
    k_yaw_nmps: float = field(metadata=bounds(ge=0, doc="N m per rad/s of yaw-rate error"))
    k_yaw_d_nms2: float = field(metadata=bounds(ge=0, doc="N m per rad/s^2"))
    k_beta_nmprad: float = field(metadata=bounds(ge=0))
    k_beta_d_nms: float = field(metadata=bounds(ge=0))
    max_pressure_bar: float = field(metadata=POS)
    rate_barps: float = field(metadata=POS)
    understeer_brakes: bool = True


def moment_law(k_yaw, k_yaw_d, k_beta, k_beta_d, yaw_error, yaw_error_rate, beta, beta_rate) -> float:
    """Corrective yaw moment (N m, positive to the left) opposing the yaw-rate and sideslip errors."""
    return -k_yaw * yaw_error - k_yaw_d * yaw_error_rate + k_beta * beta + k_beta_d * beta_rate


def braked_wheel(moment: float, oversteer: bool) -> int:
    """A negative moment needs a right wheel braked, a positive one a left wheel; front for oversteer."""
    right = moment < 0.0
    if oversteer:
        return FR if right else FL
    return RR if right else RL


class BrakeAllocator:
    def __init__(self, tuning: EspTuning, vm: VehicleModel):
        self.t, self.vm = tuning, vm
        self.pmax = bar_to_pa(min(tuning.max_pressure_bar, vm.max_brake_pressure_bar))
        self.reset()

    def reset(self) -> None:
        self.pressure = [0.0] * 4

    def release(self) -> None:
        """Every request to zero at once (the slip limiter's ceilings stand)."""
        self.pressure = [0.0] * 4

    def demand(self, moment: float, oversteer: bool, base=(0.0,) * 4, cap=None) -> list[float]:
        """Pressure changes (Pa) on each wheel's `base` (the driver's, as ABS lets it through) that produce
        `moment`: added on the chosen wheel up to its ceiling (the request limit, or what ABS lets it have,
        `cap`), the rest by taking pressure off the other wheel of its axle, at most its base (the valves lower
        a wheel below the master cylinder's: on split friction the braked wheel on ice has no room, the dry one
        has pressure to give)."""
        out = [0.0] * 4
        if moment == 0.0 or (not oversteer and not self.t.understeer_brakes):
            return out
        w = braked_wheel(moment, oversteer)
        force = abs(moment) / abs(self.vm.wheel_y_m[w])
        ceiling = self.pmax if cap is None else min(self.pmax, cap[w])
        out[w] = min(force / self.gain(w), max(ceiling - base[w], 0.0))
        other = other_side(w)
        rest = force - out[w] * self.gain(w)
        if rest > 0.0 and base[other] > 0.0:
            out[other] = -min(rest / self.gain(other), base[other])
        return out

    def capacity(self, moment: float, oversteer: bool, base=(0.0,) * 4, cap=None) -> float:
        """The largest moment (signed like `moment`) `demand` can give now."""
        if moment == 0.0:
            return 0.0
        return self.moment_of(self.demand(math.copysign(1e9, moment), oversteer, base, cap))

    def update(self, demand: list[float], dt: float) -> list[float]:
        """The ESP's pressure changes (Pa, on the driver's) towards `demand`, rate-limited."""
        step = bar_to_pa(self.t.rate_barps) * dt
        for i in range(4):
            target = min(max(demand[i], -self.pmax), self.pmax)
            self.pressure[i] += max(-step, min(step, target - self.pressure[i]))
            if target == 0.0 and abs(self.pressure[i]) < step:
                self.pressure[i] = 0.0
        return list(self.pressure)

    def gain(self, i: int) -> float:
        """Wheel i's brake force per pascal, N/Pa."""
        vm = self.vm
        return (vm.brake_gain_front_nmpbar if is_front(i) else vm.brake_gain_rear_nmpbar) / PA_PER_BAR / \
            vm.wheel_radius_m

    def forces_of(self, pressure: list[float]) -> tuple[float, ...]:
        """Each wheel's brake force (N) at these pressures."""
        return tuple(p * self.gain(i) for i, p in enumerate(pressure))

    def moment_of(self, pressure: list[float], forces: tuple[float, ...] | None = None) -> float:
        """The yaw moment (N m) that these pressures produce, as the allocation assumes (`forces`: their brake
        forces, if already known)."""
        forces = self.forces_of(pressure) if forces is None else forces
        return sum(f * y for f, y in zip(forces, self.vm.wheel_y_m))
