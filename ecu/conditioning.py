"""Range checks on decoded sensor values, each signal on its own: a NaN, an out-of-range value or an impossible
spread between wheels makes the inputs invalid, and the ECU then commands nothing. The sensors against each other
are ecu.plausibility's."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import kmh_to_mps
from typedtoml import bounds

from .signals import Inputs


@dataclass(frozen=True)
class RangeLimits:
    max_wheel_speed_kmh: float = field(default=250.0, metadata=bounds(gt=0, doc="a wheel faster is out of range"))
    max_yaw_rate_dps: float = field(default=150.0, metadata=bounds(gt=0, doc="a yaw rate beyond is out of range"))
    max_accel_mps2: float = field(default=25.0, metadata=bounds(gt=0, doc="an acceleration beyond is out of range"))
    max_handwheel_deg: float = field(default=1000.0, metadata=bounds(gt=0, doc="a handwheel angle beyond is out of"
                                                                               " range"))
    max_wheel_spread_kmh: float = field(default=250.0, metadata=bounds(
        gt=0, doc="between wheels; a locked wheel is plausible"))


def check_inputs(inp: Inputs, p: RangeLimits) -> bool:
    values = (*inp.wheel_speed, inp.yaw_rate, inp.lat_accel, inp.long_accel, inp.handwheel, inp.master_pressure)
    if not all(math.isfinite(v) for v in values):
        return False
    if any(not 0.0 <= w <= kmh_to_mps(p.max_wheel_speed_kmh) for w in inp.wheel_speed):
        return False
    if max(inp.wheel_speed) - min(inp.wheel_speed) > kmh_to_mps(p.max_wheel_spread_kmh):
        return False
    if abs(inp.yaw_rate) > math.radians(p.max_yaw_rate_dps):
        return False
    if abs(inp.lat_accel) > p.max_accel_mps2 or abs(inp.long_accel) > p.max_accel_mps2:
        return False
    if abs(inp.handwheel) > math.radians(p.max_handwheel_deg) or inp.master_pressure < 0.0:
        return False
    return True
