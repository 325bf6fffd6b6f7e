"""ecu.tyres against independent expectations: the plant's own TMeasy parameters at any load (the vehicle model's
static-load values and gradients must reproduce them), the closed-form inverse of the characteristic, the mu
scaling of the road, and an axle's kinematic slip against a brute-force solve of its two wheels."""
from __future__ import annotations

import math

import pytest

from ecu.tyres import Axles, LateralAxle, TyreCurve, curve, slip_for
from ecu.vehicle_model import VehicleModel
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle
from plant_sim.tyre_params import force_param, slip_param

VEHICLES = ("sedan", "suv")


@pytest.fixture(scope="module", params=VEHICLES)
def vehicle(request):
    veh = load_vehicle(request.param)
    return veh, vehicle_model(veh)


def test_characteristic_passes_its_points():
    df0, fm, sm, fs, ss = 80e3, 3650.0, 0.16, 3285.0, 0.48
    assert curve(0.0, df0, fm, sm, fs, ss) == 0.0
    assert curve(sm, df0, fm, sm, fs, ss) == pytest.approx(fm)
    assert curve(ss, df0, fm, sm, fs, ss) == pytest.approx(fs)
    assert curve(1.0, df0, fm, sm, fs, ss) == pytest.approx(fs)
    assert curve(-0.05, df0, fm, sm, fs, ss) == -curve(0.05, df0, fm, sm, fs, ss)
    h = 1e-7
    assert (curve(h, df0, fm, sm, fs, ss) / h) == pytest.approx(df0, rel=1e-5)


@pytest.mark.parametrize("s", [1e-4, 0.01, 0.05, 0.1, 0.15, -0.08])
def test_inverse_is_closed_form_exact(s):
    df0, fm, sm = 80e3, 3650.0, 0.16
    f = curve(s, df0, fm, sm, 3285.0, 0.48)
    assert slip_for(f, df0, fm, sm) == pytest.approx(s, rel=1e-9)
    assert slip_for(fm * 1.2, df0, fm, sm) == sm                # beyond the peak: the peak's slip


@pytest.mark.parametrize("direction", ["lat", "long"])
@pytest.mark.parametrize("axle", ["front", "rear"])
@pytest.mark.parametrize("load_share", [0.3, 1.0, 1.7])
def test_tyre_data_reproduce_the_plants_parameters_at_any_load(vehicle, direction, axle, load_share):
    veh, vm = vehicle
    tyre = veh.front_tyre if axle == "front" else veh.rear_tyre
    c = tyre.lateral if direction == "lat" else tyre.longitudinal
    fz0 = vm.static_wheel_load_n[0 if axle == "front" else 1]
    fz = load_share * fz0
    q = fz / tyre.nominal_load_n
    k = 1.0 / tyre.reference_friction
    expected = (force_param(q, *c.initial_slope_n), force_param(q, *c.max_force_n) * k,
                slip_param(q, *c.slip_at_max) * k, force_param(q, *c.sliding_force_n) * k,
                slip_param(q, *c.slip_at_sliding) * k)
    got = TyreCurve.of(vm, direction, axle).at(fz)
    if direction == "lat":
        # the lateral slope comes from the cornering stiffness (the tyres' own, without compliance steer)
        assert got[0] == pytest.approx(max(expected[0], 2 * expected[1] / expected[2]), rel=2e-3)
    else:
        assert got[0] == pytest.approx(max(expected[0], 2 * expected[1] / expected[2]), rel=1e-9)
    assert got[1:] == pytest.approx(expected[1:], rel=1e-9)


@pytest.mark.parametrize("mu", [0.3, 0.6, 1.2])
def test_the_road_scales_force_and_slip_alike(mu):
    t = TyreCurve(fz0=4000.0, slope=22.0, peak=1.03, peak_slip=0.17, sliding=0.93, sliding_slip=0.51)
    for s in (0.02, 0.1, 0.2, 0.6):
        assert t.force(mu * s, 4000.0, mu) == pytest.approx(mu * t.force(s, 4000.0, 1.0), rel=1e-12)


def brute_axle_slip(axle: LateralAxle, force: float, lat_accel: float, mu: float) -> float:
    """Bisection on the kinematic slip angle: each wheel's force solves F_i = f(alpha - sign c F_i) by a fixed
    point, at the loads the lateral acceleration transfers."""
    w = axle.chi * abs(lat_accel)
    loads = (axle.fz0 - w, axle.fz0 + w)

    def axle_force(alpha: float) -> float:
        total = 0.0
        for fz in loads:
            f = 0.0
            for _ in range(200):
                f = 0.5 * f + 0.5 * axle.curve.force(alpha - axle.sign * axle.c * f, fz, mu)
            total += f
        return total

    lo, hi = 0.0, 0.6
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if axle_force(mid) < force else (lo, mid)
    return 0.5 * (lo + hi) + axle.sign * axle.e * lat_accel


@pytest.mark.parametrize("axle_name", ["front", "rear"])
@pytest.mark.parametrize("mu, share", [(1.0, 0.3), (1.0, 0.8), (0.6, 0.6), (0.3, 0.9)])
def test_axle_slip_matches_a_brute_force_solve_of_both_wheels(vehicle, axle_name, mu, share):
    _, vm = vehicle
    axle = LateralAxle.of(vm, axle_name)
    ay = share * mu * 9.81
    force = share * axle.capacity(ay, mu)
    alpha, u = axle.slip(force, ay, mu)
    assert u == pytest.approx(share, rel=1e-9)
    # the table interpolates: within 1.5 % of the slip (and its small-angle form tan(alpha) ~ alpha)
    assert alpha == pytest.approx(brute_axle_slip(axle, force, ay, mu), rel=0.015, abs=2e-4)


def test_axle_slip_is_odd_and_its_force_inverts_it(vehicle):
    _, vm = vehicle
    ax = Axles.of(vm)
    for f in (1000.0, 4000.0):
        a, _ = ax.front.slip(f, 3.0, 0.8)
        b, _ = ax.front.slip(-f, -3.0, 0.8)
        assert b == pytest.approx(-a)
        assert ax.front.force(a, 3.0, 0.8) == pytest.approx(f, rel=0.02)


def test_a_loaded_axle_carries_more_at_the_same_slip(vehicle):
    _, vm = vehicle
    front = LateralAxle.of(vm, "front")
    a1, u1 = front.slip(5000.0, 4.0, 1.0)
    a2, u2 = front.slip(5000.0, 4.0, 1.0, load=1.2)
    assert u2 < u1 and a2 < a1
    assert front.capacity(4.0, 1.0, load=1.2) == pytest.approx(1.2 * front.capacity(4.0, 1.0), rel=0.05)


def test_hand_written_vehicle_model_gets_a_generic_tyre():
    vm = VehicleModel(name="hand", mass_kg=1500.0, yaw_inertia_kgm2=2500.0, lf_m=1.2, lr_m=1.6,
                      cornering_stiffness_front_npr=160e3, cornering_stiffness_rear_npr=140e3,
                      understeer_gradient_s2pm=0.002, steering_ratio=16.0, track_front_m=1.6, track_rear_m=1.58,
                      wheel_radius_m=0.32, brake_gain_front_nmpbar=30.0, brake_gain_rear_nmpbar=20.0,
                      max_brake_pressure_bar=180.0, afs_max_deg=4.0, afs_rate_dps=30.0, roll_gradient_radpmps2=0.0)
    vm.validate()
    ax = Axles.of(vm)
    fz = vm.static_wheel_load_n[0]
    # its initial slope is the cornering stiffness, per tyre
    a, _ = ax.front.slip(1.0, 0.0, 1.0)
    assert 1.0 / a == pytest.approx(160e3, rel=5e-3)
    assert ax.front.capacity(0.0, 1.0) == pytest.approx(2 * 1.03 * fz)
    assert math.isfinite(ax.rear.peak_slip(0.0, 1.0))
