"""The activation logic of eqs. 20 and 21, with a hold time so a controller does not chatter at its threshold."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from typedtoml import bounds


@dataclass(frozen=True)
class Activation:
    """Eqs. 20 and 21: act when the yaw-rate error is large in absolute and relative terms, or when the sideslip is
    beyond its threshold and growing."""
    yaw_error_radps: float = field(metadata=bounds(gt=0, doc="absolute threshold"))
    yaw_error_relative: float = field(metadata=bounds(ge=0, doc="relative threshold, fraction of |r_d|"))
    yaw_ref_floor_radps: float = field(metadata=bounds(gt=0, doc="|r_d| floor in the relative test"))
    sideslip_deg: float = field(metadata=bounds(gt=0))
    hold_s: float = field(default=0.3, metadata=bounds(ge=0, doc="stay active this long after the last trigger"))


@dataclass(frozen=True)
class Triggers:
    yaw: bool
    sideslip: bool

    @property
    def any(self) -> bool:
        return self.yaw or self.sideslip


def triggers(a: Activation, yaw_error: float, ref_yaw: float, beta: float, beta_rate: float) -> Triggers:
    relative = abs(yaw_error) / max(abs(ref_yaw), a.yaw_ref_floor_radps)   # eq. 20, guarded near r_d = 0
    yaw = abs(yaw_error) >= a.yaw_error_radps and relative >= a.yaw_error_relative
    sideslip = abs(beta) >= math.radians(a.sideslip_deg) and beta * beta_rate > 0.0     # eq. 21
    return Triggers(yaw, sideslip)


class Activator:
    def __init__(self, cal: Activation):
        self.cal = cal
        self.hold = 0.0

    def reset(self) -> None:
        self.hold = 0.0

    def update(self, trig: Triggers, dt: float) -> bool:
        self.hold = self.cal.hold_s if trig.any else max(self.hold - dt, 0.0)
        return trig.any or self.hold > 0.0
