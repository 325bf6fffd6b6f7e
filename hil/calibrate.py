"""The ECU's vehicle model, written from the plant's derived parameters (the one source of vehicle facts)."""
from __future__ import annotations

from pathlib import Path

from ecu.vehicle_model import VehicleModel, load_vehicle_model, write_vehicle_model
from plant_sim.derived import derive
from plant_sim.params import Vehicle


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
    }


def write_for(veh: Vehicle, path: str | Path) -> VehicleModel:
    write_vehicle_model(path, vehicle_model_dict(veh))
    return load_vehicle_model(path)


def vehicle_model(veh: Vehicle) -> VehicleModel:
    return VehicleModel(**vehicle_model_dict(veh))
