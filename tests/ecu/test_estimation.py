"""The ECU's estimator on its own, fed with the inputs of states whose speed and sideslip theory gives: straight
driving, the linear single-track model's steady state (with and without a brake yaw moment), the sideslip
kinematics, braked wheels and the accelerometer's bound on the speed."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ecu.vehicle_model import VehicleModel
from ecu.estimation import Estimation, Estimator
from ecu.signals import Inputs

G = 9.81
M, IZ, LF, LR, CF, CR = 1500.0, 2500.0, 1.2, 1.6, 100e3, 120e3       # axle cornering stiffnesses, N/rad
L_WB = LF + LR
K_US = M * (LR * CR - LF * CF) / (L_WB * CF * CR)                      # REFERENCE: s^2/m
TRACK_F, TRACK_R = 1.6, 1.58
DT = 0.01
NOT_BRAKED = (False,) * 4


# the linear single-track theory holds where the tyres are linear: these tyres peak far beyond the forces here (the
# estimator's rear axle is then linear to 1e-9; its characteristic is a table, so agreement is to 1e-6 rad)
LINEAR_TYRES = {f"tyre_lat_{axle}_{k}": v for axle in ("front", "rear")
                for k, v in (("peak", 1e6), ("peak_slip", 2e5), ("sliding", 9e5), ("sliding_slip", 6e5))}


def vehicle_model(roll_gradient: float = 0.0) -> VehicleModel:
    return VehicleModel(name="hand", mass_kg=M, yaw_inertia_kgm2=IZ, lf_m=LF, lr_m=LR,
                        cornering_stiffness_front_npr=CF, cornering_stiffness_rear_npr=CR,
                        understeer_gradient_s2pm=K_US, steering_ratio=16.0, track_front_m=TRACK_F,
                        track_rear_m=TRACK_R, wheel_radius_m=0.32, brake_gain_front_nmpbar=30.0,
                        brake_gain_rear_nmpbar=20.0, max_brake_pressure_bar=180.0, afs_max_deg=4.0,
                        afs_rate_dps=30.0, roll_gradient_radpmps2=roll_gradient, **LINEAR_TYRES)


def wheel_speeds(v: float, r: float) -> tuple[float, float, float, float]:
    """Each wheel's speed over ground in a turn at yaw rate r: v - r y, y its lateral position (left positive)."""
    return (v - r * TRACK_F / 2, v + r * TRACK_F / 2, v - r * TRACK_R / 2, v + r * TRACK_R / 2)


def inputs(k: int, wheels, r: float = 0.0, ay: float = 0.0, ax: float = 0.0) -> Inputs:
    return Inputs(k * DT, tuple(wheels), r, ay, ax, 0.0, 0.0)


def steady_state(v: float, delta: float, moment: float = 0.0) -> tuple[float, float]:
    """[r, beta] where the linear single-track model of REFERENCE is at rest: A x + B u = 0."""
    a = np.array([[-(LF ** 2 * CF + LR ** 2 * CR) / (IZ * v), (LR * CR - LF * CF) / IZ],
                  [(LR * CR - LF * CF) / (M * v ** 2) - 1.0, -(CF + CR) / (M * v)]])
    b = np.array([LF * CF / IZ * delta + moment / IZ, CF / (M * v) * delta])
    r, beta = np.linalg.solve(a, -b)
    return float(r), float(beta)


# --- the hand-derived steady state itself -------------------------------------------------------------------

@pytest.mark.parametrize("v, delta", [(15.0, 0.03), (25.0, 0.01), (30.0, -0.015)])
def test_steady_state_matches_the_closed_forms(v, delta):
    r, beta = steady_state(v, delta)
    assert r == pytest.approx(v * delta / (L_WB + K_US * v ** 2), rel=1e-12)
    assert beta == pytest.approx(delta * (LR - LF * M * v ** 2 / (CR * L_WB)) / (L_WB + K_US * v ** 2), rel=1e-12)


# --- speed --------------------------------------------------------------------------------------------------

def test_straight_at_constant_speed_gives_the_wheel_speed_and_no_sideslip():
    est = Estimator(vehicle_model(), Estimation())
    for k in range(300):
        e = est.update(inputs(k, (25.0,) * 4), DT, 0.0, NOT_BRAKED)
        assert e.speed_mps == 25.0 and e.beta_rad == 0.0 and e.beta_rate_radps == 0.0, k


def test_speed_is_the_mean_of_the_slowest_two_wheels_unbraked():
    """Nobody brakes: driven wheels spin (faster than the ground), so the slowest two are nearest the speed."""
    est = Estimator(vehicle_model(), Estimation())
    assert est.update(inputs(0, (25.0, 25.2, 24.6, 25.4)), DT, 0.0, NOT_BRAKED).speed_mps == pytest.approx(24.8)


def test_loaded_wheels_read_fast_by_their_smaller_rolling_radius():
    """A wheel loaded by dF rolls on a radius smaller by k dF: at the true speed it spins faster, and the reading
    (at the nominal radius) is corrected back; in a turn the outer wheels are the loaded ones."""
    k, chi = 1.0 / (3 * 200e3), 300.0
    vm = dataclasses.replace(vehicle_model(), rolling_radius_per_load_front_mpn=k,
                             rolling_radius_per_load_rear_mpn=k, lat_load_transfer_front_kg=chi,
                             lat_load_transfer_rear_kg=chi)
    v, r = 20.0, 0.4
    ay = v * r
    wheels = [w / (1.0 - k * dfz / vm.wheel_radius_m)
              for w, dfz in zip(wheel_speeds(v, r), (-chi * ay, chi * ay, -chi * ay, chi * ay))]
    est = Estimator(vm, Estimation())
    assert est.update(inputs(0, wheels, r, ay), DT, 0.0, NOT_BRAKED).speed_mps == pytest.approx(v, rel=1e-6)


def test_speed_is_the_mean_of_the_fastest_two_wheels_while_the_driver_brakes():
    """Braking slows every wheel: the least braked, the fastest, are nearest the speed."""
    est = Estimator(vehicle_model(), Estimation())
    inp = dataclasses.replace(inputs(0, (25.0, 25.2, 24.6, 25.4)), master_pressure=20e5)
    assert est.update(inp, DT, 0.0, NOT_BRAKED).speed_mps == pytest.approx(25.3)


def test_locked_wheels_under_the_drivers_brake_pull_the_speed_down_only_as_the_accelerometer_says():
    """While the driver brakes, the speed falls at most speed_decel_margin_braking_mps2 faster than the
    pitch-corrected accelerometer says (every wheel may slip: none measures the speed)."""
    cal = Estimation()
    vm = vehicle_model()
    est = Estimator(vm, cal)
    est.update(inputs(0, (25.0,) * 4), DT, 0.0, NOT_BRAKED)
    v, ax = 25.0, -8.0
    for k in range(1, 40):
        inp = dataclasses.replace(inputs(k, (0.0,) * 4, ax=ax), master_pressure=80e5)
        got = est.update(inp, DT, 0.0, NOT_BRAKED).speed_mps
        v += (ax / (1.0 + G * vm.pitch_gradient_radpmps2) - cal.speed_decel_margin_braking_mps2) * DT
        assert got == pytest.approx(v, abs=1e-9), k


@pytest.mark.parametrize("r", [0.3, -0.3])
def test_wheel_speeds_in_a_turn_are_taken_to_the_cg(r):
    est = Estimator(vehicle_model(), Estimation())
    for k in range(50):
        e = est.update(inputs(k, wheel_speeds(20.0, r), r, 20.0 * r), DT, 0.0, NOT_BRAKED)
    assert e.speed_mps == pytest.approx(20.0, rel=1e-4)     # its wheels read v, not v cos beta


def test_braked_wheels_are_left_out_of_the_speed():
    """Three wheels braked and slow: only the free one counts (the slowest two of all four would read 17.5)."""
    est = Estimator(vehicle_model(), Estimation())
    wheels, braked = (18.0, 19.0, 17.0, 24.0), (True, True, True, False)
    assert est.update(inputs(0, wheels), DT, 0.0, braked).speed_mps == 24.0
    for k in range(1, 20):
        assert est.update(inputs(k, wheels), DT, 0.0, braked).speed_mps == 24.0
    other = Estimator(vehicle_model(), Estimation())
    assert other.update(inputs(0, wheels), DT, 0.0, NOT_BRAKED).speed_mps == 17.5


@pytest.mark.parametrize("ax", [0.0, 1.0, -3.0])
def test_spinning_wheels_cannot_pull_the_speed_faster_than_the_accelerometer_allows(ax):
    cal = Estimation(speed_accel_margin_mps2=2.0)
    est = Estimator(vehicle_model(), cal)
    est.update(inputs(0, (20.0,) * 4), DT, 0.0, NOT_BRAKED)
    v = 20.0
    for k in range(1, 40):
        got = est.update(inputs(k, (35.0,) * 4, ax=ax), DT, 0.0, NOT_BRAKED).speed_mps
        v += (ax + 2.0) * DT                                               # the bound's upper edge each cycle
        assert got == pytest.approx(v, abs=1e-9), k


@pytest.mark.parametrize("ax", [0.0, -8.0])
def test_locked_wheels_cannot_pull_the_speed_down_faster_than_the_accelerometer_allows(ax):
    est = Estimator(vehicle_model(), Estimation(speed_accel_margin_mps2=2.0))
    est.update(inputs(0, (25.0,) * 4), DT, 0.0, NOT_BRAKED)
    v = 25.0
    for k in range(1, 40):
        got = est.update(inputs(k, (0.0,) * 4, ax=ax), DT, 0.0, NOT_BRAKED).speed_mps
        v += (ax - 2.0) * DT
        assert got == pytest.approx(v, abs=1e-9), k


def test_wheels_within_the_accelerometer_band_are_followed():
    est = Estimator(vehicle_model(), Estimation(speed_accel_margin_mps2=2.0))
    for k in range(100):
        wheel = 20.0 + 1.5 * k * DT                                        # accelerating at 1.5 m/s^2 ...
        got = est.update(inputs(k, (wheel,) * 4, ax=1.0), DT, 0.0, NOT_BRAKED).speed_mps   # ... the IMU says 1
        assert got == pytest.approx(wheel, abs=1e-12), k


# --- sideslip -----------------------------------------------------------------------------------------------

def run_steady(est: Estimator, v: float, r: float, ay_sensor: float, moment: float = 0.0, seconds: float = 15.0):
    e = None
    for k in range(int(round(seconds / DT))):
        e = est.update(inputs(k, wheel_speeds(v, r), r, ay_sensor), DT, moment, NOT_BRAKED)
    return e


@pytest.mark.parametrize("v, delta", [(15.0, 0.03), (25.0, 0.01), (30.0, -0.015)])
def test_steady_cornering_converges_to_the_single_track_sideslip(v, delta):
    r, beta_ss = steady_state(v, delta)
    assert abs(beta_ss) > 1e-3                                             # a sideslip to find (either sign)
    e = run_steady(Estimator(vehicle_model(), Estimation()), v, r, ay_sensor=v * r)
    assert e.speed_mps == pytest.approx(v, rel=1e-4)     # its wheels read v, not v cos beta
    assert e.beta_model_rad == pytest.approx(beta_ss, abs=1e-5)            # the rear-axle estimate is exact here
    assert e.beta_rad == pytest.approx(beta_ss, abs=1e-5)
    assert abs(e.beta_rate_radps) < 1e-6 and e.trust == 1.0


def test_steady_cornering_with_a_rolled_accelerometer():
    """The accelerometer reads a_y + g sin(roll), roll = gradient a_y; the estimator takes the roll out."""
    k_roll = math.radians(4.0) / G                                         # 4 deg at 1 g
    v, delta = 20.0, 0.02
    r, beta_ss = steady_state(v, delta)
    ay = v * r
    e = run_steady(Estimator(vehicle_model(k_roll), Estimation()), v, r, ay_sensor=ay + G * math.sin(k_roll * ay))
    assert e.lat_accel_mps2 == pytest.approx(ay, rel=1e-4)
    assert e.beta_rad == pytest.approx(beta_ss, abs=1e-5)


def test_steady_cornering_under_a_brake_yaw_moment():
    """A brake yaw moment shifts the steady state; the rear-axle estimate accounts for it."""
    v, delta, moment = 22.0, 0.015, -1500.0
    r, beta = steady_state(v, delta, moment)
    assert abs(beta - steady_state(v, delta)[1]) > 1e-3                    # the moment matters
    e = run_steady(Estimator(vehicle_model(), Estimation()), v, r, ay_sensor=v * r, moment=moment)
    assert e.beta_rad == pytest.approx(beta, abs=1e-6)
    e = run_steady(Estimator(vehicle_model(), Estimation()), v, r, ay_sensor=v * r, moment=0.0)
    assert abs(e.beta_rad - beta) > 1e-3                                   # without it, a different answer


def test_sideslip_follows_the_kinematics_when_the_model_does_not_pull():
    """beta' = a_y / v - r at constant speed: yawing with no lateral acceleration turns the body against its path,
    beta = -r t."""
    est = Estimator(vehicle_model(), Estimation(sideslip_blend_per_s=1e-12))
    r, v = 0.1, 20.0
    for k in range(1, 101):
        beta = -r * (k - 1) * DT                             # the wheels read v cos(beta) - r y in their planes
        wheels = tuple(w - v + v * math.cos(beta) for w in wheel_speeds(v, r))
        e = est.update(inputs(k, wheels, r, 0.0), DT, 0.0, NOT_BRAKED)
        assert e.beta_rad == pytest.approx(-r * k * DT, rel=1e-6), k
    est = Estimator(vehicle_model(), Estimation(sideslip_blend_per_s=1e-12))
    for k in range(100):
        e = est.update(inputs(k, wheel_speeds(v, r), r, v * r), DT, 0.0, NOT_BRAKED)
    assert e.beta_rad == pytest.approx(0.0, abs=1e-9)                       # a_y = v r: on the path, no change


def test_no_sideslip_estimate_below_walking_speed():
    est = Estimator(vehicle_model(), Estimation())
    for k in range(50):
        e = est.update(inputs(k, wheel_speeds(1.5, 0.5), 0.5, 3.0), DT, 0.0, NOT_BRAKED)
        assert e.beta_rad == 0.0 and e.beta_rate_radps == 0.0
