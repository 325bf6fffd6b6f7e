"""The plant against theory: linear single-track gains, statics, roll, braking, energy, step-size convergence.

Expectations come from closed-form theory (`python -m plant_sim params` output) or physical laws, never from
stored simulation results.
"""
import functools
import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from common.wheels import WHEELS
from plant_sim import layout as L
from plant_sim.derived import derive
from plant_sim.params import load_vehicle
from plant_sim.scenario import load_scenario
from plant_sim.signals import truth_columns
from plant_sim.simulate import simulate

G = 9.81
VEHICLES = ["sedan", "suv"]


def run(scenario, vehicle, sets=None, step=0.001, veh=None):
    v = veh or load_vehicle(vehicle)
    return truth_columns(simulate(load_scenario(scenario, sets), v, step_s=step).rec), v


@functools.cache
def ramp(name):
    """The ramp steer of one vehicle, simulated once for the tests that read it (none changes it)."""
    return run("ramp_steer", name)


@pytest.fixture(scope="module", params=VEHICLES)
def params_json(request):
    out = subprocess.run([sys.executable, "-m", "plant_sim", "params", "--vehicle", request.param],
                         check=True, capture_output=True, text=True).stdout
    return request.param, json.loads(out)["derived"]


def test_linear_steady_state_yaw_rate(params_json):
    name, d = params_json
    c, v = run("iso7401_step", name, {"steering.target_lat_accel_mps2": 1.0, "duration_s": 8.0})
    speed, r = c["vx_mps"][-1], c["yaw_rate_radps"][-1]
    delta = c["handwheel_rad"][-1] / v.spec.steering.ratio
    expected = speed * delta / (d["wheelbase_m"] + d["understeer_gradient_s2pm"] * speed ** 2)
    assert speed == pytest.approx(80 / 3.6, rel=0.01)
    assert c["ay_mps2"][-1] == pytest.approx(1.0, abs=0.15)
    assert r == pytest.approx(expected, rel=0.05)


def test_ramp_steer_recovers_understeer_gradient(params_json):
    name, d = params_json
    c, v = ramp(name)
    ay = c["ay_mps2"]
    # the linear range: TMeasy's curve bends from the first degree of slip (F ~ dF0 s (1 - (k - 2) s/sM))
    sel = (ay > 0.2) & (ay < 1.2)
    delta = c["handwheel_rad"] / v.spec.steering.ratio
    path_steer = d["wheelbase_m"] * c["yaw_rate_radps"] / c["vx_mps"]          # L / R
    k_us = np.polyfit(ay[sel], (delta - path_steer)[sel], 1)[0]
    assert k_us == pytest.approx(d["understeer_gradient_s2pm"], rel=0.10)


def test_roll_gradient_from_roll_stiffnesses(params_json):
    name, d = params_json
    c, _ = ramp(name)
    ay = c["ay_mps2"]
    sel = (ay > 0.2) & (ay < 2.0)
    gradient = np.polyfit(ay[sel], c["roll_rad"][sel], 1)[0]
    assert gradient > 0                                      # ISO 8855: left turn rolls the body to the right
    assert gradient == pytest.approx(d["roll_gradient_radpmps2"], rel=0.20)


@pytest.mark.parametrize("name", VEHICLES)
def test_static_wheel_loads(name):
    c, v = run("straight", name, {"speed.initial_kmh": 0.0, "speed.mode": "coast", "duration_s": 2.0})
    b = v.spec.body
    fz = np.array([c[f"fz_{w}_n"][-1] for w in WHEELS])
    assert fz.sum() == pytest.approx(b.mass_kg * G, rel=1e-4)
    lf = b.cg_to_front_axle_m
    assert fz[:2].sum() == pytest.approx(b.mass_kg * G * (b.wheelbase_m - lf) / b.wheelbase_m, rel=1e-3)
    assert fz[0] == pytest.approx(fz[1], rel=1e-9) and fz[2] == pytest.approx(fz[3], rel=1e-9)


def test_standstill_with_brakes_held_does_not_creep():
    sets = {"speed.initial_kmh": 0.0, "speed.mode": "coast", "brake.pressure_bar": 30.0, "brake.start_s": 0.0,
            "brake.rate_barps": 3000.0, "duration_s": 10.0}
    c, _ = run("straight", "sedan", sets)
    assert all(np.all(np.isfinite(a)) for a in c.values())
    moved = math.hypot(c["x_m"][-1] - c["x_m"][0], c["y_m"][-1] - c["y_m"][0])
    assert moved < 1e-3
    assert np.max(np.abs(c["vx_mps"])) < 1e-3


@functools.cache
def brake_stop(mu, veh="sedan"):
    """A locked-wheel stop from 100 km/h, simulated once per friction for the tests that read it."""
    sets = {"speed.initial_kmh": 100.0, "speed.mode": "coast", "brake.pressure_bar": 180.0, "brake.start_s": 0.5,
            "brake.rate_barps": 3000.0, "duration_s": 14.0, "road.mu": mu}
    return run("straight", veh, sets)[0]


def test_locked_wheel_stop_ends_at_rest_without_oscillation():
    c = brake_stop(1.0)
    locked = np.array([c[f"omega_{w}_radps"] for w in WHEELS])[:, (c["time_s"] > 1.0) & (c["speed_mps"] > 1.0)]
    assert np.all(locked == 0.0)                               # the brakes lock all four wheels
    assert np.min(np.array([c[f"omega_{w}_radps"] for w in WHEELS])) >= 0.0   # never spun backwards
    stop = int(np.argmax(c["speed_mps"] < 0.01))
    n = int(round(0.5 / (c["time_s"][1] - c["time_s"][0])))
    # after the stop the body pitches back on its springs and the tyres unwind: a damped rock, no stick-slip
    # chatter: each half-second window moves less than the one before, and the wheels stay locked
    peaks = [np.max(np.abs(c["vx_mps"][stop + k * n:stop + (k + 1) * n])) for k in range(6)]
    assert all(b < a for a, b in zip(peaks, peaks[1:]) if a > 1e-4)
    assert peaks[-1] < 1e-3 and c["speed_mps"][-1] < 1e-3
    assert np.ptp(c["x_m"][stop + 6 * n:]) < 1e-3
    spins = np.array([c[f"omega_{w}_radps"][stop:] for w in WHEELS])
    assert np.all(spins == 0.0)


def test_stopping_distance_ratio_follows_friction():
    d = {}
    for mu in (1.0, 0.3):
        c = brake_stop(mu)
        start = int(np.searchsorted(c["time_s"], 0.5))
        stop = int(np.argmax(c["speed_mps"] < 0.01))
        d[mu] = c["x_m"][stop] - c["x_m"][start]
    # sliding tyres: deceleration proportional to friction, so distance inversely (drag makes it a bit shorter
    # on ice, where it acts for longer)
    assert d[0.3] / d[1.0] == pytest.approx(1 / 0.3, rel=0.10)
    # locked wheels on dry road: v^2 / (2 g mu_slide) with mu_slide = F^S / F_z of the tyre at static load
    v0 = 100 / 3.6
    veh = load_vehicle("sedan")
    fs = veh.front_tyre.longitudinal.sliding_force_n[0] / veh.front_tyre.nominal_load_n
    assert d[1.0] == pytest.approx(v0 ** 2 / (2 * G * fs), rel=0.10)


def kinetic_energy(c, veh):
    d = derive(veh)
    m = veh.spec.body.mass_kg
    ix, iy, iz = d.chassis_inertia_kgm2
    j = [veh.front_tyre.spin_inertia_kgm2] * 2 + [veh.rear_tyre.spin_inertia_kgm2] * 2
    v2 = c["vx_body_mps"] ** 2 + c["vy_body_mps"] ** 2 + c["vz_body_mps"] ** 2
    rot = ix * c["roll_rate_radps"] ** 2 + iy * c["pitch_rate_radps"] ** 2 + iz * c["yaw_rate_body_radps"] ** 2
    spin = sum(ji * c[f"omega_{w}_radps"] ** 2 for ji, w in zip(j, WHEELS))
    return 0.5 * (m * v2 + rot + spin)


def test_coasting_without_losses_keeps_kinetic_energy():
    veh = load_vehicle("sedan", {"aero.drag_area_m2": 0.0})
    veh = replace(veh, front_tyre=replace(veh.front_tyre, rolling_resistance=0.0),
                  rear_tyre=replace(veh.rear_tyre, rolling_resistance=0.0))
    c, _ = run("straight", "sedan", {"speed.mode": "coast", "duration_s": 10.0}, veh=veh)
    ke = kinetic_energy(c, veh)
    assert np.max(np.abs(ke / ke[0] - 1)) < 1e-3


@pytest.mark.parametrize("name,amplitude", [("sedan", 90.0), ("suv", 90.0), ("sedan", 140.0)])
def test_halving_the_step_converges(name, amplitude):
    sets = {"steering.amplitude_deg": amplitude}
    a, _ = run("fmvss126_swd", name, sets, step=0.001)
    b, _ = run("fmvss126_swd", name, sets, step=0.0005)
    r1, r2 = a["yaw_rate_radps"], b["yaw_rate_radps"]
    assert np.sqrt(np.mean((r1 - r2) ** 2)) < 0.01 * np.sqrt(np.mean(r2 ** 2))


def test_lifted_wheel_carries_no_force():
    c, _ = run("fmvss126_swd", "suv", {"steering.amplitude_deg": 270.0})
    lifts = 0
    for w in WHEELS:
        lifted = c[f"fz_{w}_n"] <= 0.0
        lifts += int(lifted.sum())
        assert np.all(c[f"fx_{w}_n"][lifted] == 0.0) and np.all(c[f"fy_{w}_n"][lifted] == 0.0)
    assert lifts > 0, "no wheel lifted: the run no longer tests a lifted wheel"


def test_split_mu_braking_pulls_to_the_high_friction_side():
    c, _ = run("split_mu_braking", "sedan")
    k = int(np.searchsorted(c["time_s"], 1.2))
    assert c["mu_fl"][k] == pytest.approx(0.2) and c["mu_fr"][k] == pytest.approx(1.0)
    # left wheels on ice: the right side brakes harder and yaws the car to the right (negative yaw)
    assert c["yaw_rad"][-1] < -math.radians(5)


def test_runs_are_deterministic():
    a, _ = run("fmvss126_swd", "sedan")
    b, _ = run("fmvss126_swd", "sedan")
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@functools.cache
def panic_stop(scenario, veh="sedan"):
    return run(scenario, veh)[0]


@pytest.mark.parametrize("name", VEHICLES)
def test_straight_braking_locks_the_wheels_keeps_the_lane_and_rests(name):
    """The panic pedal locks every wheel without ABS; the lane-keeping driver has nothing to correct on a uniform
    road; after the stop the plant goes on simulating at rest (finite, still, wheels locked)."""
    c = panic_stop("straight_braking", name)
    assert all(np.all(np.isfinite(a)) for a in c.values())
    t = c["time_s"]
    omega = np.array([c[f"omega_{w}_radps"] for w in WHEELS])
    assert np.all(omega[:, (t > 1.5) & (c["speed_mps"] > 1.0)] == 0.0)
    assert np.max(np.abs(c["y_m"])) < 0.05 and np.max(np.abs(c["yaw_rad"])) < math.radians(0.5)
    stop = int(np.argmax(c["speed_mps"] < 0.5))
    assert 0 < stop and t[stop] < 6.0 and t[-1] - t[stop] > 5.0               # stopped well before the end
    assert np.max(c["speed_mps"][stop:]) < 0.5                                 # it does not start again
    rest = t > t[-1] - 3.0                                                     # the body has stopped rocking
    assert np.max(c["speed_mps"][rest]) < 1e-3 and np.ptp(c["x_m"][rest]) < 1e-3


@pytest.mark.parametrize("name", VEHICLES)
def test_split_mu_panic_braking_without_abs_turns_far_and_stops(name):
    """Locked wheels cannot steer: the lane-keeping driver counter-steers, and the car still yaws far to the dry
    side (right, negative yaw); it comes to rest inside the run."""
    c = panic_stop("split_mu_braking", name)
    assert all(np.all(np.isfinite(a)) for a in c.values())
    t = c["time_s"]
    early = (t > 1.0) & (t < 1.6)
    assert np.min(c["yaw_rad"][early]) < 0.0 and np.max(c["handwheel_rad"][early]) > 0.0
    assert np.min(c["yaw_rad"]) < -math.radians(90.0)
    stop = int(np.argmax(c["speed_mps"] < 0.5))
    assert 0 < stop and t[-1] - t[stop] > 2.0 and np.max(c["speed_mps"][stop:]) < 0.5
    assert np.max(c["speed_mps"][t > t[-1] - 1.0]) < 0.02                    # rocking out on the ice
