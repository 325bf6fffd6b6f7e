"""What the ECU knows of the vehicle: single-track data, brake gains and actuator limits, and what the friction and
sideslip estimators need of the axles and tyres beyond the linear range (load transfer, compliance and roll steer,
the tyres' TMeasy characteristic per axle and direction), as a supplier gets them from the vehicle manufacturer and
the tyre maker. The harness writes the file from the plant's derived parameters and tyre data (hil.calibrate); a
bench user writes it by hand, and may leave out everything past `imu_x_m` (the defaults: no load transfer, no
compliance or roll steer, a generic road tyre). TOML, flat keys; a bad file names the file and the key.

Tyre data are at the axle's static wheel load and the reference friction 1.0 (the road's friction scales the peak
and sliding forces and slips, not the initial slope), each with its change per kN of wheel load (TMeasy's load
dependence: force coefficients F/F_z and slips are linear in the load). The lateral initial slope is not given:
it is the axle's cornering stiffness without its compliance steer.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from common.units import G
from typedtoml import bounds, load

POS = bounds(gt=0)
TYRE_DIRECTIONS = ("lat", "long")
AXLES = ("front", "rear")
# a tyre characteristic's values (at the static load) and their load gradients, as field-name suffixes
TYRE_VALUES = ("slope", "peak", "peak_slip", "sliding", "sliding_slip")


def _coef(default: float, doc: str):
    return field(default=default, metadata=bounds(gt=0, doc=doc))


def _grad(doc: str):
    return field(default=0.0, metadata=bounds(doc=doc + " per kN of wheel load"))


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
    max_road_wheel_deg: float = field(default=35.0, metadata=bounds(gt=0, doc="the driver's steering's stop"))
    brake_time_constant_s: float = field(default=0.04, metadata=bounds(gt=0, doc="wheel brake hydraulics' lag"))
    brake_build_rate_barps: float = field(default=600.0, metadata=POS)
    brake_release_rate_barps: float = field(default=1200.0, metadata=POS)
    # --- beyond the linear range (friction and sideslip estimation) ---
    cg_height_m: float = field(default=0.55, metadata=bounds(gt=0, doc="for the load transfer under braking"))
    pitch_gradient_radpmps2: float = field(default=0.0, metadata=bounds(
        ge=0, doc="body pitch per m/s^2 of longitudinal acceleration (the accelerometer's gravity error)"))
    drive_front_share: float = field(default=0.5, metadata=bounds(
        ge=0, le=1, doc="share of the drive torque at the front axle (1: front-drive, its rear wheels roll freely)"))
    rolling_radius_per_load_front_mpn: float = field(default=0.0, metadata=bounds(
        ge=0, doc="a front tyre's rolling radius shrinks this much per N of load (its wheel speed reads fast)"))
    rolling_radius_per_load_rear_mpn: float = field(default=0.0, metadata=bounds(ge=0, doc="the same, rear"))
    lat_load_transfer_front_kg: float = field(default=0.0, metadata=bounds(
        ge=0, doc="each front wheel's load change per m/s^2 of lateral acceleration, N/(m/s^2)"))
    lat_load_transfer_rear_kg: float = field(default=0.0, metadata=bounds(ge=0, doc="the same, rear"))
    compliance_steer_front_radpn: float = field(default=0.0, metadata=bounds(
        ge=0, doc="understeer of a front wheel per N of its lateral force"))
    compliance_steer_rear_radpn: float = field(default=0.0, metadata=bounds(ge=0, doc="the same, rear"))
    roll_steer_front_radpmps2: float = field(default=0.0, metadata=bounds(
        doc="understeer of the front wheels per m/s^2 of lateral acceleration, through the body's roll"))
    roll_steer_rear_radpmps2: float = field(default=0.0, metadata=bounds(doc="the same, rear"))
    tyre_lat_front_peak: float = _coef(1.03, "F^M/F_z, lateral, front")
    tyre_lat_front_peak_slip: float = _coef(0.17, "s^M, lateral slip at the peak, front")
    tyre_lat_front_sliding: float = _coef(0.93, "F^S/F_z, lateral, front")
    tyre_lat_front_sliding_slip: float = _coef(0.51, "s^S, front")
    tyre_lat_front_slope_pkn: float = _grad("dF^0/F_z, lateral, front,")
    tyre_lat_front_peak_pkn: float = _grad("F^M/F_z, lateral, front,")
    tyre_lat_front_peak_slip_pkn: float = _grad("s^M, lateral, front,")
    tyre_lat_front_sliding_pkn: float = _grad("F^S/F_z, lateral, front,")
    tyre_lat_front_sliding_slip_pkn: float = _grad("s^S, lateral, front,")
    tyre_lat_rear_peak: float = _coef(1.03, "F^M/F_z, lateral, rear")
    tyre_lat_rear_peak_slip: float = _coef(0.17, "s^M, rear")
    tyre_lat_rear_sliding: float = _coef(0.93, "F^S/F_z, lateral, rear")
    tyre_lat_rear_sliding_slip: float = _coef(0.51, "s^S, lateral, rear")
    tyre_lat_rear_slope_pkn: float = _grad("dF^0/F_z, lateral, rear,")
    tyre_lat_rear_peak_pkn: float = _grad("F^M/F_z, lateral, rear,")
    tyre_lat_rear_peak_slip_pkn: float = _grad("s^M, lateral, rear,")
    tyre_lat_rear_sliding_pkn: float = _grad("F^S/F_z, lateral, rear,")
    tyre_lat_rear_sliding_slip_pkn: float = _grad("s^S, lateral, rear,")
    tyre_long_front_slope: float = _coef(28.0, "dF^0/F_z, longitudinal, front, per unit slip")
    tyre_long_front_peak: float = _coef(1.10, "F^M/F_z, longitudinal, front")
    tyre_long_front_peak_slip: float = _coef(0.12, "s^M, longitudinal, front")
    tyre_long_front_sliding: float = _coef(0.99, "F^S/F_z, longitudinal, front")
    tyre_long_front_sliding_slip: float = _coef(0.36, "s^S, longitudinal, front")
    tyre_long_front_slope_pkn: float = _grad("dF^0/F_z, longitudinal, front,")
    tyre_long_front_peak_pkn: float = _grad("F^M/F_z, longitudinal, front,")
    tyre_long_front_peak_slip_pkn: float = _grad("s^M, longitudinal, front,")
    tyre_long_front_sliding_pkn: float = _grad("F^S/F_z, longitudinal, front,")
    tyre_long_front_sliding_slip_pkn: float = _grad("s^S, longitudinal, front,")
    tyre_long_rear_slope: float = _coef(28.0, "dF^0/F_z, longitudinal, rear, per unit slip")
    tyre_long_rear_peak: float = _coef(1.10, "F^M/F_z, longitudinal, rear")
    tyre_long_rear_peak_slip: float = _coef(0.12, "s^M, longitudinal, rear")
    tyre_long_rear_sliding: float = _coef(0.99, "F^S/F_z, longitudinal, rear")
    tyre_long_rear_sliding_slip: float = _coef(0.36, "s^S, longitudinal, rear")
    tyre_long_rear_slope_pkn: float = _grad("dF^0/F_z, longitudinal, rear,")
    tyre_long_rear_peak_pkn: float = _grad("F^M/F_z, longitudinal, rear,")
    tyre_long_rear_peak_slip_pkn: float = _grad("s^M, longitudinal, rear,")
    tyre_long_rear_sliding_pkn: float = _grad("F^S/F_z, longitudinal, rear,")
    tyre_long_rear_sliding_slip_pkn: float = _grad("s^S, longitudinal, rear,")

    def validate(self) -> None:
        if self.compliance_steer_front_radpn * self.cornering_stiffness_front_npr / 2 >= 1.0:
            raise ValueError("compliance_steer_front_radpn: with the front cornering stiffness it leaves the tyres no"
                             " stiffness of their own (c C_f / 2 >= 1)")
        for d in TYRE_DIRECTIONS:
            for a in AXLES:
                t = self.tyre(d, a)
                if t["sliding"] > t["peak"] or t["sliding_slip"] <= t["peak_slip"]:
                    raise ValueError(f"tyre_{d}_{a}_sliding: the sliding force must not exceed the peak and its"
                                     " slip must lie beyond the peak's")
                if t["slope"] * t["peak_slip"] < 2 * t["peak"]:
                    raise ValueError(f"tyre_{d}_{a}_peak_slip: TMeasy needs dF^0 s^M >= 2 F^M (the curve would"
                                     f" overshoot its peak): slope {t['slope']:.3g} x s^M {t['peak_slip']:.3g} <"
                                     f" 2 x {t['peak']:.3g}")

    @property
    def wheelbase_m(self) -> float:
        return self.lf_m + self.lr_m

    def road_wheel(self, handwheel_rad: float) -> float:
        """The driver's road-wheel angle: the handwheel through the ratio, up to the steering's stop."""
        lim = math.radians(self.max_road_wheel_deg)
        return max(-lim, min(lim, handwheel_rad / self.steering_ratio))

    @cached_property
    def static_wheel_load_n(self) -> tuple[float, float]:
        """Each front and each rear wheel's static load (front, rear), N."""
        w = self.mass_kg * G / (2 * self.wheelbase_m)
        return (w * self.lr_m, w * self.lf_m)

    def tyre(self, direction: str, axle: str) -> dict[str, float]:
        """One tyre characteristic: its values at the static load and their gradients per kN, by TYRE_VALUES
        name (the gradients as NAME_pkn); the lateral slope from the cornering stiffness less the compliance."""
        out = {}
        for name in TYRE_VALUES:
            key = f"tyre_{direction}_{axle}_{name}"
            if hasattr(self, key):
                out[name] = getattr(self, key)
            out[name + "_pkn"] = getattr(self, key + "_pkn")
        if direction == "lat":
            out["slope"] = self.tyre_cornering_stiffness_npr(axle) / (2 * self.static_wheel_load_n[AXLES.index(axle)])
        return out

    def tyre_cornering_stiffness_npr(self, axle: str) -> float:
        """The axle's cornering stiffness of its tyres alone: the effective one without the compliance steer
        (which steers the front out of a turn and the rear into it: both understeer)."""
        if axle == "front":
            c = self.cornering_stiffness_front_npr
            return c / (1.0 - self.compliance_steer_front_radpn * c / 2)
        c = self.cornering_stiffness_rear_npr
        return c / (1.0 + self.compliance_steer_rear_radpn * c / 2)

    def wheel_loads_n(self, lat_accel: float, long_accel: float) -> tuple[float, float, float, float]:
        """Each wheel's load (fl, fr, rl, rr) at these accelerations (m/s^2 at the CG; braking is negative):
        static, plus the longitudinal transfer m a_x h / L between the axles and each axle's lateral one."""
        f0, r0 = self.static_wheel_load_n
        shift = -self.mass_kg * long_accel * self.cg_height_m / (2 * self.wheelbase_m)
        lf, lr = self.lat_load_transfer_front_kg * lat_accel, self.lat_load_transfer_rear_kg * lat_accel
        return (f0 + shift - lf, f0 + shift + lf, r0 - shift - lr, r0 - shift + lr)

    @cached_property
    def wheel_y_m(self) -> tuple[float, float, float, float]:
        """Each wheel's lateral position (fl, fr, rl, rr), ISO 8855: left of the centre line positive."""
        return (self.track_front_m / 2, -self.track_front_m / 2, self.track_rear_m / 2, -self.track_rear_m / 2)


def load_vehicle_model(path: str | Path) -> VehicleModel:
    return load(VehicleModel, Path(path))


def write_vehicle_model(path: str | Path, vm: dict) -> None:
    """Write a vehicle model TOML (flat keys) that `load_vehicle_model` reads back."""
    lines = ["# Vehicle model for the ECU: single-track data, brake gains, actuator limits, axle and tyre data."]
    for k, v in vm.items():
        lines.append(f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {float(v)!r}")
    Path(path).write_text("\n".join(lines) + "\n")
