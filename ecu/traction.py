"""Brake-based traction control: a wheel that spins (turns faster than it travels, as an unloaded inner wheel
behind an open differential does in a hard turn under drive) is braked, which also hands the differential's torque
to the wheel on the other side. A PI controller on the spin velocity beyond a threshold, like ABS mirrored; not
while the driver brakes."""
from __future__ import annotations

from dataclasses import dataclass, field

from common.units import bar_to_pa, kmh_to_mps
from typedtoml import bounds


@dataclass(frozen=True)
class TractionTuning:
    spin_slip: float = field(default=0.1, metadata=bounds(gt=0, lt=1, doc="a wheel spins beyond this (w - v) / v"))
    k_i_barps_per_mps: float = field(default=20.0, metadata=bounds(ge=0, doc="bar/s per m/s of spin beyond it"))
    k_p_bar_per_mps: float = field(default=2.0, metadata=bounds(ge=0, doc="bar per m/s"))
    max_pressure_bar: float = field(default=60.0, metadata=bounds(ge=0))
    min_speed_kmh: float = field(default=5.0, metadata=bounds(ge=0, doc="from this speed"))


class TractionControl:
    def __init__(self, tuning: TractionTuning):
        self.t = tuning
        self.reset()

    def reset(self) -> None:
        self.integral = [0.0] * 4

    def update(self, slip: tuple[float, ...], plane_speed: tuple[float, ...], speed: float, driver_brakes: bool,
               dt: float) -> list[float]:
        """Each wheel's brake pressure against its spin, Pa (slip is negative for a spinning wheel)."""
        t = self.t
        if driver_brakes or speed < kmh_to_mps(t.min_speed_kmh):
            self.reset()
            return [0.0] * 4
        out = []
        pmax = bar_to_pa(t.max_pressure_bar)
        for i in range(4):
            e = (-slip[i] - t.spin_slip) * max(plane_speed[i], 1.0)        # m/s of spin beyond the threshold
            self.integral[i] = min(max(self.integral[i] + bar_to_pa(t.k_i_barps_per_mps) * e * dt, 0.0), pmax)
            out.append(min(max(self.integral[i] + bar_to_pa(t.k_p_bar_per_mps) * e, 0.0), pmax)
                       if self.integral[i] > 0.0 else 0.0)
        return out
