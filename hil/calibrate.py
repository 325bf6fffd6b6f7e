"""The ECU's vehicle model, written from the plant's derived parameters and tyre data (the one source of vehicle
facts): single-track data, limits, and for the estimators the axles' load transfer, compliance and roll steer and
each axle's tyre characteristic at its static load."""
from __future__ import annotations

from pathlib import Path

from common.units import G
from ecu.vehicle_model import VehicleModel, load_vehicle_model, write_vehicle_model
from plant_sim.derived import Derived, derive
from plant_sim.params import Tyre, TyreCurve, Vehicle


def vehicle_model_dict(veh: Vehicle) -> dict:
    d = derive(veh)
    s = veh.spec
    return {
        "name": veh.name, "mass_kg": d.mass_kg, "cg_height_m": d.cg_height_m, "yaw_inertia_kgm2": d.yaw_inertia_kgm2, "lf_m": d.lf_m,
        "lr_m": d.lr_m, "cornering_stiffness_front_npr": d.cornering_stiffness_front_npr,
        "cornering_stiffness_rear_npr": d.cornering_stiffness_rear_npr,
        "understeer_gradient_s2pm": d.understeer_gradient_s2pm, "steering_ratio": s.steering.ratio,
        "track_front_m": s.front.track_m, "track_rear_m": s.rear.track_m,
        "wheel_radius_m": sum(d.dynamic_radii_m) / 4, "brake_gain_front_nmpbar": s.front.brake_gain_nmpbar,
        "brake_gain_rear_nmpbar": s.rear.brake_gain_nmpbar, "max_brake_pressure_bar": s.brakes.max_pressure_bar,
        "brake_time_constant_s": s.brakes.time_constant_s, "brake_build_rate_barps": s.brakes.build_rate_barps,
        "brake_release_rate_barps": s.brakes.release_rate_barps,
        "afs_max_deg": s.steering.afs_max_deg,
        "max_road_wheel_deg": s.steering.max_road_wheel_deg, "afs_rate_dps": s.steering.afs_rate_dps,
        "roll_gradient_radpmps2": d.roll_gradient_radpmps2, "imu_x_m": s.sensors.imu_position_m[0],
        "cg_height_m": s.body.cg_height_m, "pitch_gradient_radpmps2": pitch_gradient(veh, d),
        "drive_front_share": s.powertrain.front_drive_fraction,
        "rolling_radius_per_load_front_mpn": 1.0 / (3.0 * veh.front_tyre.vertical_stiffness_npm),
        "rolling_radius_per_load_rear_mpn": 1.0 / (3.0 * veh.rear_tyre.vertical_stiffness_npm),
        "lat_load_transfer_front_kg": lat_load_transfer(veh, d)[0],
        "lat_load_transfer_rear_kg": lat_load_transfer(veh, d)[1],
        "compliance_steer_front_radpn": s.front.compliance_steer_radpn,
        "compliance_steer_rear_radpn": s.rear.compliance_steer_radpn,
        "roll_steer_front_radpmps2": s.front.roll_steer * d.suspension_roll_front_radpmps2,
        "roll_steer_rear_radpmps2": s.rear.roll_steer * d.suspension_roll_rear_radpmps2,
    } | tyre_data(veh, d)


# Rill's dynamic rolling radius r_D = (2 r_0 + r_S) / 3 with the static radius r_S = r_0 - F_z / c_z: it shrinks by
# 1 / (3 c_z) per N of load (the plant's tyres, plant_sim.model).


def pitch_gradient(veh: Vehicle, d: Derived) -> float:
    """Body pitch per m/s^2 of steady longitudinal acceleration (rad per m/s^2): the load m a h / L moves from
    one axle to the other through springs and tyres in series (no anti-dive or anti-squat geometry)."""
    s = veh.spec
    compliance = 0.0
    for axle, tyre in ((s.front, veh.front_tyre), (s.rear, veh.rear_tyre)):
        k, kt = axle.spring_rate_npm, tyre.vertical_stiffness_npm
        compliance += (1.0 / k + 1.0 / kt) / 2                  # per axle: two wheels
    return d.mass_kg * s.body.cg_height_m / d.wheelbase_m ** 2 * compliance


def lat_load_transfer(veh: Vehicle, d: Derived) -> tuple[float, float]:
    """Each wheel's load change per m/s^2 of steady lateral acceleration, front and rear (N per m/s^2): the
    axle's roll moment through its suspension (roll stiffness times the suspension's roll), its lateral force at
    the roll centre and its unsprung masses' inertia, over the track."""
    s = veh.spec
    out = []
    for axle, ks, roll, share, h_wc in ((s.front, d.roll_stiffness_front_nmprad, d.suspension_roll_front_radpmps2,
                                         d.lr_m / d.wheelbase_m, d.wheel_centre_heights_m[0]),
                                        (s.rear, d.roll_stiffness_rear_nmprad, d.suspension_roll_rear_radpmps2,
                                         d.lf_m / d.wheelbase_m, d.wheel_centre_heights_m[2])):
        moment = ks * roll + d.mass_kg * share * axle.roll_center_height_m + 2 * axle.unsprung_mass_kg * h_wc
        out.append(moment / axle.track_m)
    return out[0], out[1]


def tyre_data(veh: Vehicle, d: Derived) -> dict[str, float]:
    """Each axle's tyre characteristic at its static wheel load and reference friction 1.0, per direction:
    coefficients F/F_z and slips, and their change per kN (TMeasy's load dependence: force parameters are
    parabolas through (0, 0) and the two load points, so F/F_z is linear in F_z; slips are linear)."""
    out = {}
    for axle, tyre, fz in (("front", veh.front_tyre, d.static_wheel_loads_n[0]),
                           ("rear", veh.rear_tyre, d.static_wheel_loads_n[2])):
        for direction, curve in (("lat", tyre.lateral), ("long", tyre.longitudinal)):
            for name, value in _characteristic(tyre, curve, fz).items():
                if direction == "lat" and name == "slope":
                    continue                 # the ECU takes it from the cornering stiffness
                out[f"tyre_{direction}_{axle}_{name}"] = value
    return out


def _characteristic(t: Tyre, c: TyreCurve, fz: float) -> dict[str, float]:
    fzn, k = t.nominal_load_n, 1.0 / t.reference_friction
    q = fz / fzn
    out = {}
    for name, pair, scale in (("slope", c.initial_slope_n, 1.0), ("peak", c.max_force_n, k),
                              ("sliding", c.sliding_force_n, k)):
        y1, y2 = pair
        out[name] = (2 * y1 - y2 / 2 - (y1 - y2 / 2) * q) / fzn * scale       # Y(q)/F_z
        out[name + "_pkn"] = -(y1 - y2 / 2) / fzn ** 2 * scale * 1e3
    for name, pair in (("peak_slip", c.slip_at_max), ("sliding_slip", c.slip_at_sliding)):
        s1, s2 = pair
        out[name] = (s1 + (s2 - s1) * (q - 1.0)) * k
        out[name + "_pkn"] = (s2 - s1) / fzn * k * 1e3
    return out


def write_for(veh: Vehicle, path: str | Path) -> VehicleModel:
    write_vehicle_model(path, vehicle_model_dict(veh))
    return load_vehicle_model(path)


def vehicle_model(veh: Vehicle) -> VehicleModel:
    return VehicleModel(**vehicle_model_dict(veh))
