"""Lower layer, steering: the AFS corrective road-wheel angle.

PD (+ a small I) on the yaw-rate error and on the sideslip, with angle and rate limits, anti-windup (the integral
only runs while the command is not saturated in its direction) and a smooth fade to zero when inactive.
Signs: a positive angle steers left, so a yaw rate above the desired one (error > 0) calls for a negative angle,
and a negative sideslip (the rear sliding out of a left turn) also calls for a negative angle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from typedtoml import bounds

from .activation import Activation
from .vehicle_model import VehicleModel

POS = bounds(gt=0)


@dataclass(frozen=True)
class AfsTuning:
    activation: Activation
    k_yaw_s: float = field(metadata=bounds(ge=0, doc="rad of road-wheel angle per rad/s of yaw-rate error"))
    k_yaw_d_s2: float = field(metadata=bounds(ge=0, doc="per rad/s^2 of yaw-rate error rate"))
    k_yaw_i: float = field(metadata=bounds(ge=0, doc="per rad of integrated yaw-rate error"))
    k_beta: float = field(metadata=bounds(ge=0, doc="rad per rad of sideslip"))
    k_beta_d_s: float = field(metadata=bounds(ge=0, doc="rad per rad/s of sideslip rate"))
    max_deg: float = field(metadata=bounds(ge=0, doc="command limit (within the actuator's)"))
    rate_dps: float = field(metadata=POS)
    fade_dps: float = field(metadata=bounds(gt=0, doc="ramp to zero when inactive"))


class AfsController:
    def __init__(self, tuning: AfsTuning, vm: VehicleModel):
        self.t = tuning
        self.limit = math.radians(min(tuning.max_deg, vm.afs_max_deg))
        self.rate = math.radians(min(tuning.rate_dps, vm.afs_rate_dps))
        self.fade = math.radians(tuning.fade_dps)
        self.reset()

    def reset(self) -> None:
        self.command = 0.0
        self.integral = 0.0

    def law(self, yaw_error: float, yaw_error_rate: float, beta: float, beta_rate: float) -> float:
        t = self.t
        return (-t.k_yaw_s * yaw_error - t.k_yaw_d_s2 * yaw_error_rate - t.k_yaw_i * self.integral
                + t.k_beta * beta + t.k_beta_d_s * beta_rate)

    def reach(self, dt: float) -> tuple[float, float]:
        """The lowest and highest command this cycle can reach (the rate and angle limits)."""
        step = self.rate * dt
        return max(self.command - step, -self.limit), min(self.command + step, self.limit)

    def preview(self, target: float, dt: float) -> float:
        """The command `update` would reach this cycle towards `target`, without changing any state."""
        target = max(-self.limit, min(self.limit, target))
        step = self.rate * dt
        return self.command + max(-step, min(step, target - self.command))

    def fade_out(self, step: float) -> float:
        """No integral; the command moves towards zero by at most `step`. Returns the new command."""
        self.integral = 0.0
        self.command -= max(-step, min(step, self.command))
        return self.command

    def update(self, target: float | None, yaw_error: float, dt: float) -> float:
        """Move the command towards `target` (None: fade out) within the limits; returns the new command."""
        if target is None:
            return self.fade_out(self.fade * dt)
        new = self.preview(target, dt)
        saturated = abs(new) >= self.limit and new * yaw_error < 0
        if not saturated:
            self.integral += yaw_error * dt
        self.command = new
        return new
