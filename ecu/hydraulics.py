"""What the ECU knows of each wheel's brake pressure: there is no wheel-pressure sensor, so it runs a model of the
hydraulics (the supplier's data in the vehicle model: the first-order lag and its build and release rate limits)
on what it commanded: the master cylinder's pressure where a wheel follows the pedal, its own target where it
controls the wheel. ABS engages from this pressure, not from the request, which is ahead of it while it builds."""
from __future__ import annotations

import math

from common.units import bar_to_pa

from .vehicle_model import VehicleModel


class WheelPressures:
    def __init__(self, vm: VehicleModel):
        self.tau = vm.brake_time_constant_s
        self.build, self.release = bar_to_pa(vm.brake_build_rate_barps), bar_to_pa(vm.brake_release_rate_barps)
        self.reset()

    def reset(self) -> None:
        self.pressure = [0.0] * 4
        self.applied = [0.0] * 4               # the command the wheels act on during the coming cycle

    def update(self, dt: float) -> list[float]:
        """Advance the model one cycle under the last command; each wheel's estimated pressure, Pa."""
        k = 1.0 - math.exp(-dt / self.tau)
        for i, (p, target) in enumerate(zip(self.pressure, self.applied)):
            self.pressure[i] = p + min(max(k * (target - p), -self.release * dt), self.build * dt)
        return list(self.pressure)

    def command(self, final: list[float]) -> None:
        """What each wheel was told to go to this cycle (Pa): its target, or the master cylinder's."""
        self.applied = list(final)
