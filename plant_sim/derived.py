"""Values derived from a vehicle's parameters: static loads, sprung-mass properties, effective axle cornering
stiffnesses, understeer gradient, roll gradient.

Everything here is closed-form theory, independent of the simulation, so tests can compare the two.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from common.units import G

from .params import Tyre, Vehicle
from .tyre_params import force_param


@dataclass(frozen=True)
class Derived:
    mass_kg: float
    sprung_mass_kg: float
    yaw_inertia_kgm2: float
    wheelbase_m: float
    lf_m: float
    lr_m: float
    track_front_m: float
    track_rear_m: float
    cg_height_m: float
    sprung_cg_height_m: float
    sprung_cg_to_front_axle_m: float
    static_wheel_loads_n: tuple[float, float, float, float]
    wheel_centre_heights_m: tuple[float, float, float, float]
    dynamic_radii_m: tuple[float, float, float, float]
    chassis_inertia_kgm2: tuple[float, float, float]
    tyre_cornering_stiffness_front_npr: float
    tyre_cornering_stiffness_rear_npr: float
    cornering_stiffness_front_npr: float
    cornering_stiffness_rear_npr: float
    understeer_tyres_s2pm: float
    understeer_roll_steer_s2pm: float
    understeer_gradient_s2pm: float
    understeer_gradient_deg_per_g: float
    characteristic_speed_mps: float | None
    roll_gradient_radpmps2: float
    suspension_roll_front_radpmps2: float
    suspension_roll_rear_radpmps2: float
    roll_stiffness_front_nmprad: float
    roll_stiffness_rear_nmprad: float

    def as_dict(self) -> dict:
        return asdict(self)


def tyre_stiffness(tyre: Tyre, fz: float) -> float:
    """Lateral cornering stiffness of one tyre at load fz, N/rad (TMeasy dF_y^0 at that load)."""
    c = tyre.lateral.initial_slope_n
    return force_param(fz / tyre.nominal_load_n, c[0], c[1])


def _axle_geometry(veh: Vehicle):
    b = veh.spec.body
    lf = b.cg_to_front_axle_m
    lr = b.wheelbase_m - lf
    fz_f = b.mass_kg * G * lr / b.wheelbase_m / 2
    fz_r = b.mass_kg * G * lf / b.wheelbase_m / 2
    return lf, lr, fz_f, fz_r


def derive(veh: Vehicle) -> Derived:
    s = veh.spec
    b, fa, ra = s.body, s.front, s.rear
    lf, lr, fz_f, fz_r = _axle_geometry(veh)
    tf, tr = veh.front_tyre, veh.rear_tyre
    hwc_f = tf.unloaded_radius_m - fz_f / tf.vertical_stiffness_npm
    hwc_r = tr.unloaded_radius_m - fz_r / tr.vertical_stiffness_npm
    mu_f, mu_r = fa.unsprung_mass_kg, ra.unsprung_mass_kg
    ms = b.mass_kg - 2 * mu_f - 2 * mu_r
    if ms <= 0:
        raise ValueError(f"front.unsprung_mass_kg: four unsprung masses exceed the vehicle mass {b.mass_kg} kg")
    xs = (b.mass_kg * lf - 2 * mu_r * b.wheelbase_m) / ms            # sprung CG behind the front axle
    hs = (b.mass_kg * b.cg_height_m - 2 * mu_f * hwc_f - 2 * mu_r * hwc_r) / ms
    inertia = _chassis_inertia(veh, lf, xs, hs, hwc_f, hwc_r, ms)
    cf_t = 2 * tyre_stiffness(tf, fz_f)
    cr_t = 2 * tyre_stiffness(tr, fz_r)
    # lateral-force compliance steer: front steers out of the turn, rear into it (both understeer)
    cf = cf_t / (1 + fa.compliance_steer_radpn * cf_t / 2)
    cr = cr_t / (1 - ra.compliance_steer_radpn * cr_t / 2)
    wb = b.wheelbase_m
    k_tyres = b.mass_kg * (lr * cr - lf * cf) / (wb * cf * cr)
    roll = _roll_gradients(veh, ms, hs, xs, hwc_f, hwc_r, lf, lr)
    k_roll = fa.roll_steer * roll["susp_f"] + ra.roll_steer * roll["susp_r"]
    kus = k_tyres + k_roll
    rd = tuple(_dynamic_radius(t, fz) for t, fz in ((tf, fz_f), (tf, fz_f), (tr, fz_r), (tr, fz_r)))
    return Derived(
        mass_kg=b.mass_kg, sprung_mass_kg=ms, yaw_inertia_kgm2=b.yaw_inertia_kgm2, wheelbase_m=wb,
        lf_m=lf, lr_m=lr, track_front_m=fa.track_m, track_rear_m=ra.track_m, cg_height_m=b.cg_height_m,
        sprung_cg_height_m=hs, sprung_cg_to_front_axle_m=xs,
        static_wheel_loads_n=(fz_f, fz_f, fz_r, fz_r), wheel_centre_heights_m=(hwc_f, hwc_f, hwc_r, hwc_r),
        dynamic_radii_m=rd, chassis_inertia_kgm2=inertia,
        tyre_cornering_stiffness_front_npr=cf_t, tyre_cornering_stiffness_rear_npr=cr_t,
        cornering_stiffness_front_npr=cf, cornering_stiffness_rear_npr=cr,
        understeer_tyres_s2pm=k_tyres, understeer_roll_steer_s2pm=k_roll, understeer_gradient_s2pm=kus,
        understeer_gradient_deg_per_g=math.degrees(kus * G),
        characteristic_speed_mps=math.sqrt(wb / kus) if kus > 0 else None,
        roll_gradient_radpmps2=roll["body"], suspension_roll_front_radpmps2=roll["susp_f"],
        suspension_roll_rear_radpmps2=roll["susp_r"],
        roll_stiffness_front_nmprad=roll["ks_f"], roll_stiffness_rear_nmprad=roll["ks_r"],
    )


def _dynamic_radius(t: Tyre, fz: float) -> float:
    rs = t.unloaded_radius_m - fz / t.vertical_stiffness_npm
    return (2 * t.unloaded_radius_m + rs) / 3      # Rill: r_D ~ 2/3 r_0 + 1/3 r_S


def _chassis_inertia(veh, lf, xs, hs, hwc_f, hwc_r, ms):
    """Whole-vehicle inertias minus the unsprung point masses and the sprung CG offset (parallel axes)."""
    b, fa, ra = veh.spec.body, veh.spec.front, veh.spec.rear
    h = b.cg_height_m
    dx, dz = xs - lf, hs - h
    ixx, iyy, izz = b.roll_inertia_kgm2, b.pitch_inertia_kgm2, b.yaw_inertia_kgm2
    ixx -= ms * dz ** 2
    iyy -= ms * (dx ** 2 + dz ** 2)
    izz -= ms * dx ** 2
    for axle, x, hwc in ((fa, 0.0, hwc_f), (ra, b.wheelbase_m, hwc_r)):
        for y in (axle.track_m / 2, -axle.track_m / 2):
            m = axle.unsprung_mass_kg
            ixx -= m * (y ** 2 + (hwc - h) ** 2)
            iyy -= m * ((x - lf) ** 2 + (hwc - h) ** 2)
            izz -= m * ((x - lf) ** 2 + y ** 2)
    for name, v in (("roll_inertia_kgm2", ixx), ("pitch_inertia_kgm2", iyy), ("yaw_inertia_kgm2", izz)):
        if v <= 0:
            raise ValueError(f"body.{name}: too small for the unsprung masses and geometry; the sprung body's"
                             f" inertia would be {v:.1f} kg m^2")
    return (ixx, iyy, izz)


def _roll_gradients(veh, ms, hs, xs, hwc_f, hwc_r, lf, lr):
    """Steady-state roll per unit lateral acceleration (rad per m/s^2).

    The sprung mass rolls about the roll axis through both roll centres against the suspensions (springs and
    anti-roll bars), and each axle rolls on its tyres under its own load transfer: spring moment + geometric part
    (lateral force at roll-centre height) + unsprung inertia.
    """
    b, fa, ra = veh.spec.body, veh.spec.front, veh.spec.rear
    wb = b.wheelbase_m
    ks = [a.spring_rate_npm * a.track_m ** 2 / 2 + a.antiroll_nmprad for a in (fa, ra)]
    kt = [t.vertical_stiffness_npm * a.track_m ** 2 / 2 for a, t in ((fa, veh.front_tyre), (ra, veh.rear_tyre))]
    h_ra = fa.roll_center_height_m + (ra.roll_center_height_m - fa.roll_center_height_m) * xs / wb
    arm = hs - h_ra
    ay = 1.0
    fy = [b.mass_kg * ay * lr / wb, b.mass_kg * ay * lf / wb]
    geo = [fy[0] * fa.roll_center_height_m + 2 * fa.unsprung_mass_kg * ay * hwc_f,
           fy[1] * ra.roll_center_height_m + 2 * ra.unsprung_mass_kg * ay * hwc_r]
    series = sum(k * t / (k + t) for k, t in zip(ks, kt))
    phi = (ms * ay * arm + sum(k * g / (k + t) for k, g, t in zip(ks, geo, kt))) / (series - ms * G * arm)
    susp = [(t * phi - g) / (t + k) for k, g, t in zip(ks, geo, kt)]
    return {"body": phi / ay, "susp_f": susp[0] / ay, "susp_r": susp[1] / ay, "ks_f": ks[0], "ks_r": ks[1]}
