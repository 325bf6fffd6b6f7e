"""The flat parameter vector the compiled model reads (laid out by `layout.PARAMS`), from a vehicle and its
derived values; each actuator packs its own part."""
from __future__ import annotations

import math

import numpy as np

from common.units import G
from common.wheels import is_front, side

from . import actuators
from . import layout as L
from .derived import derive
from .layout import N_TYRE
from .params import Axle, Vehicle
from .tyre_params import pack_tyre


def pack_vehicle(veh: Vehicle) -> np.ndarray:
    """The flat parameter vector the compiled model reads (indices in `layout`)."""
    d = derive(veh)
    s = veh.spec
    p = np.zeros(L.N_PARAMS)
    p[L.P_MC] = d.sprung_mass_kg
    p[L.P_IC:L.P_IC + 3] = d.chassis_inertia_kgm2
    p[L.P_G] = G
    a_s = d.sprung_cg_to_front_axle_m
    b_s = s.body.wheelbase_m - a_s
    axles: tuple[Axle, ...] = (s.front, s.front, s.rear, s.rear)
    tyres = (veh.front_tyre, veh.front_tyre, veh.rear_tyre, veh.rear_tyre)
    for i, (ax, ty) in enumerate(zip(axles, tyres)):
        front = is_front(i)
        sign = -1.0 if front else 1.0         # understeer sign of roll and compliance steer
        p[L.P_MK + i] = ax.unsprung_mass_kg
        p[L.P_AX + i] = a_s if front else -b_s
        p[L.P_AY + i] = side(i) * ax.track_m / 2
        p[L.P_AZ + i] = d.wheel_centre_heights_m[i] - d.sprung_cg_height_m
        p[L.P_PRELOAD + i] = d.static_wheel_loads_n[i] - ax.unsprung_mass_kg * G
        p[L.P_KS + i] = ax.spring_rate_npm
        p[L.P_CBUMP + i] = ax.damper_bump_nspm
        p[L.P_CREB + i] = ax.damper_rebound_nspm
        p[L.P_KARB + i] = ax.antiroll_nmprad / ax.track_m ** 2
        p[L.P_HRC + i] = ax.roll_center_height_m
        p[L.P_CLEAR_BUMP + i] = ax.bump_stop_clearance_m
        p[L.P_CLEAR_REB + i] = ax.rebound_stop_clearance_m
        p[L.P_KSTOP + i] = ax.stop_rate_npm
        p[L.P_ROLL_STEER + i] = sign * ax.roll_steer
        p[L.P_COMPLIANCE + i] = sign * ax.compliance_steer_radpn
        share = s.powertrain.front_drive_fraction if front else 1.0 - s.powertrain.front_drive_fraction
        p[L.P_DRIVE_SPLIT + i] = share / 2
        p[L.P_DRIVER_STEER + i] = 1.0 if front else 0.0
        p[L.P_TYRE + i * N_TYRE:L.P_TYRE + (i + 1) * N_TYRE] = pack_tyre(ty)
    st = s.steering
    p[L.P_STEER_RATIO] = st.ratio
    p[L.P_MAX_STEER] = math.radians(st.max_road_wheel_deg)
    p[L.P_DRAG] = 0.5 * s.aero.air_density_kgpm3 * s.aero.drag_area_m2
    p[L.P_MAX_DRIVE] = s.powertrain.max_drive_torque_nm
    actuators.pack(p, veh)
    return p
