"""Driver intention: the desired yaw rate of the linear single-track model (eq. 15), bounded by friction, and the
desired sideslip (zero, eq. 16 ff.) with its bound."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import G
from typedtoml import bounds

from .vehicle_model import VehicleModel


@dataclass(frozen=True)
class Reference:
    friction: float = field(default=1.0, metadata=bounds(gt=0, le=1.5, doc="road friction assumed for the bounds"))
    yaw_bound_factor: float = field(default=0.85, metadata=bounds(gt=0, le=1.2, doc="|r_d| <= f mu g / v"))
    sideslip_bound_factor: float = field(default=0.02, metadata=bounds(gt=0, doc="|beta_d| <= atan(f mu g)"))
    min_speed_kmh: float = field(default=10.0, metadata=bounds(ge=0, doc="no control below this speed"))


def desired_yaw_rate(road_wheel_rad: float, speed_mps: float, vm: VehicleModel, ref: Reference,
                     friction: float | None = None) -> float:
    """r_d = v delta / (L + K_us v^2), limited to |r_d| <= f mu g / v; mu is `friction`, else the calibration's."""
    v = max(speed_mps, 0.1)
    r_lin = v * road_wheel_rad / (vm.wheelbase_m + vm.understeer_gradient_s2pm * v * v)
    mu = ref.friction if friction is None else friction
    bound = ref.yaw_bound_factor * mu * G / v
    return max(-bound, min(bound, r_lin))


def sideslip_bound(ref: Reference, friction: float | None = None) -> float:
    return math.atan(ref.sideslip_bound_factor * (ref.friction if friction is None else friction) * G)
