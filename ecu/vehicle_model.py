"""What the ECU knows of the vehicle: single-track data, brake gains and actuator limits, as a supplier gets them
from the vehicle manufacturer. The harness writes the file from the plant's derived parameters (hil.calibrate);
a bench user writes it by hand. TOML, flat keys; a bad file names the file and the key.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from typedtoml import bounds, load

POS = bounds(gt=0)


@dataclass(frozen=True)
class VehicleModel:
    name: str
    mass_kg: float = field(metadata=POS)
    yaw_inertia_kgm2: float = field(metadata=POS)
    lf_m: float = field(metadata=bounds(gt=0, doc="CG to front axle"))
    lr_m: float = field(metadata=bounds(gt=0, doc="CG to rear axle"))
    cornering_stiffness_front_npr: float = field(metadata=bounds(gt=0, doc="axle, effective"))
    cornering_stiffness_rear_npr: float = field(metadata=bounds(gt=0, doc="axle, effective"))
    understeer_gradient_s2pm: float = field(metadata=bounds(doc="K_us of eq. 16, rad per m/s^2"))
    steering_ratio: float = field(metadata=bounds(gt=1))
    track_front_m: float = field(metadata=POS)
    track_rear_m: float = field(metadata=POS)
    wheel_radius_m: float = field(metadata=bounds(gt=0, doc="dynamic rolling radius"))
    brake_gain_front_nmpbar: float = field(metadata=POS)
    brake_gain_rear_nmpbar: float = field(metadata=POS)
    max_brake_pressure_bar: float = field(metadata=POS)
    afs_max_deg: float = field(metadata=bounds(ge=0))
    afs_rate_dps: float = field(metadata=POS)
    roll_gradient_radpmps2: float = field(metadata=bounds(ge=0, doc="for the lateral accelerometer's roll error"))
    imu_x_m: float = field(default=0.0, metadata=bounds(doc="accelerometer ahead of the CG"))
    cg_height_m: float = field(default=0.55, metadata=bounds(gt=0, doc="above the ground, for the load transfer"))
    max_road_wheel_deg: float = field(default=35.0, metadata=bounds(gt=0, doc="the driver's steering's stop"))
    brake_time_constant_s: float = field(default=0.04, metadata=bounds(gt=0, doc="wheel brake hydraulics' lag"))
    brake_build_rate_barps: float = field(default=600.0, metadata=POS)
    brake_release_rate_barps: float = field(default=1200.0, metadata=POS)

    @property
    def wheelbase_m(self) -> float:
        return self.lf_m + self.lr_m

    def road_wheel(self, handwheel_rad: float) -> float:
        """The driver's road-wheel angle: the handwheel through the ratio, up to the steering's stop."""
        lim = math.radians(self.max_road_wheel_deg)
        return max(-lim, min(lim, handwheel_rad / self.steering_ratio))

    @cached_property
    def wheel_y_m(self) -> tuple[float, float, float, float]:
        """Each wheel's lateral position (fl, fr, rl, rr), ISO 8855: left of the centre line positive."""
        return (self.track_front_m / 2, -self.track_front_m / 2, self.track_rear_m / 2, -self.track_rear_m / 2)


def load_vehicle_model(path: str | Path) -> VehicleModel:
    return load(VehicleModel, Path(path))


def write_vehicle_model(path: str | Path, vm: dict) -> None:
    """Write a vehicle model TOML (flat keys) that `load_vehicle_model` reads back."""
    lines = ["# Vehicle model for the ECU: single-track data, brake gains and actuator limits."]
    for k, v in vm.items():
        lines.append(f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {float(v)!r}")
    Path(path).write_text("\n".join(lines) + "\n")
