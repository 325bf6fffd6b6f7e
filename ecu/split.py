"""Split friction while braking: the yaw moment the wheels' unequal pressures give when ABS holds each side at
its own road's limit, and the steer angle that moment is worth.

In the linear single-track model a yaw moment M turns the car in steady state like a steer angle
delta_M = M (1/C_f + 1/C_r) / L (the same yaw-rate gain v / (L + K_us v^2) then applies to both). The upper layer
adds it to the driver's angle in the reference, so the driver's countersteer against the moment is not read as
the wish to turn the other way; a mode that steers (AFS) applies -delta_M as a feed-forward and the reference
counts it too. Recognised only in straight-line braking (small lateral acceleration) with ABS on a wheel: in a
turn the same pressure difference comes from the load transfer and means nothing of the kind.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from typedtoml import bounds

from .vehicle_model import VehicleModel


@dataclass(frozen=True)
class SplitTuning:
    max_lat_accel_mps2: float = field(default=2.0, metadata=bounds(gt=0, doc="split friction is recognised below"
                                                                             " this lateral acceleration"))
    min_moment_nm: float = field(default=300.0, metadata=bounds(ge=0, doc="and beyond this brake yaw moment"))
    filter_s: float = field(default=0.15, metadata=bounds(gt=0, doc="time constant of the moment's estimate (the"
                                                                    " car's yaw response lags the moment)"))
    braked_stiffness: float = field(default=1.0, metadata=bounds(gt=0, le=1.0, doc="the axles' cornering stiffness"
                                                                              " under ABS braking, as a share of"
                                                                              " the free-rolling one"))
    compensation: float = field(default=1.0, metadata=bounds(ge=0, le=1.5, doc="share of the equivalent steer a"
                                                                               " steering mode applies"))
    min_braked_stiffness: float = field(default=1.0, metadata=bounds(gt=0, le=1.0, doc="the lowest stiffness"
                                                                                     " share the braked axles may"
                                                                                     " have: a countersteer up to"
                                                                                     " the equivalent steer at it"
                                                                                     " is compensation"))

    def __post_init__(self):
        if self.min_braked_stiffness > self.braked_stiffness:
            raise ValueError("min_braked_stiffness: above braked_stiffness (the band would be empty)")


def equivalent_steer(vm: VehicleModel, moment: float, stiffness_share: float = 1.0) -> float:
    """delta_M = M (1/C_f + 1/C_r) / L, rad, with both stiffnesses at `stiffness_share` of the free-rolling ones
    (a tyre that transmits a brake force has less left for the side: combined slip)."""
    return moment * (1.0 / vm.cornering_stiffness_front_npr + 1.0 / vm.cornering_stiffness_rear_npr) / (
        vm.wheelbase_m * stiffness_share)


def intended_steer(vm: VehicleModel, steer: float, moment: float, t: SplitTuning) -> float:
    """The angle the reference takes as the driver's wish from `steer` (the driver's with the nominal equivalent
    steer and any feed-forward added): a countersteer against the split moment that a stiffness between
    `min_braked_stiffness` and `braked_stiffness` would need is compensation, not a wish to turn. How much an ABS
    stop's tyres lose of their cornering stiffness depends on each wheel's slip and friction (a wheel on ice at
    its limit keeps almost none), so the equivalent steer is known only within that band, and a driver who holds
    the car straight countersteers anywhere in it."""
    nominal = equivalent_steer(vm, moment, t.braked_stiffness)
    if nominal == 0.0 or steer * nominal >= 0.0:
        return steer
    band = abs(equivalent_steer(vm, moment, t.min_braked_stiffness) - nominal)
    return math.copysign(max(abs(steer) - band, 0.0), steer)


class SplitMoment:
    def __init__(self, tuning: SplitTuning):
        self.t = tuning
        self.moment = 0.0

    def reset(self) -> None:
        self.moment = 0.0

    def update(self, brake_moment: float, abs_active: bool, lat_accel: float, dt: float,
               driver_brakes: bool) -> float:
        """The split-friction yaw moment (N m), filtered; 0 where it is not recognised: the driver brakes (the
        moment of an ESP intervention alone is no split friction), ABS holds a wheel, the car runs straight."""
        t = self.t
        raw = brake_moment if driver_brakes and abs_active and abs(lat_accel) < t.max_lat_accel_mps2 and \
            abs(brake_moment) > t.min_moment_nm else 0.0
        self.moment += dt / (t.filter_s + dt) * (raw - self.moment)
        return self.moment
