"""Wheel kinematics against the plant's truth: the ECU's slip of each wheel, from its velocity in its own wheel
plane, reads what the plant's tyres have (about zero for a free-rolling front wheel in a hard turn, where the
plain v - r y reads tens of percent), and against the rigid-body kinematics it is built on."""
import math

import numpy as np
import pytest

from ecu.wheels import wheel_motion
from hil.calibrate import vehicle_model
from hil.runner import resolve, run_one
from plant_sim.params import load_vehicle


def test_a_straight_rolling_car_has_no_slip_and_a_locked_wheel_full_slip():
    vm = vehicle_model(load_vehicle("sedan"))
    m = wheel_motion(vm, 20.0, 0.0, 0.0, 0.0, (20.0, 20.0, 0.0, 10.0))
    assert m.plane_speed == pytest.approx((20.0,) * 4)
    assert m.slip == pytest.approx((0.0, 0.0, 1.0, 0.5))


def test_the_plane_speed_is_the_wheel_velocity_on_its_heading():
    vm = vehicle_model(load_vehicle("sedan"))
    v, beta, r, d = 18.0, math.radians(-3.0), 0.6, math.radians(8.0)
    m = wheel_motion(vm, v, beta, r, d, (0.0,) * 4)
    x_fl, y_fl = vm.lf_m, vm.wheel_y_m[0]
    vel = np.array([v * math.cos(beta), v * math.sin(beta)]) + r * np.array([-y_fl, x_fl])   # v + r x p
    assert m.plane_speed[0] == pytest.approx(vel @ [math.cos(d), math.sin(d)], rel=1e-12)


@pytest.fixture(scope="module")
def lane_change():
    # the ISO 3888-2 lane change on ice without control: the driver steers to the stop (35 deg road wheel), the
    # car gets round with little sideslip, the tyres do not brake
    return run_one(resolve("iso3888_2", "sedan", "none", sets={"road.mu": 0.3, "speed.initial_kmh": 45.0}))


def test_the_slip_estimate_reads_the_truth_where_the_plain_difference_does_not(lane_change):
    vm = vehicle_model(load_vehicle("sedan"))
    r, T = lane_change, lane_change.truth
    te = np.array([e["time_s"] for e in r.ecu])
    v = np.array([e["speed_est_mps"] for e in r.ecu])
    yaw = np.interp(te, T["time_s"], T["yaw_rate_radps"])
    for i, w in enumerate(("fl", "fr", "rl", "rr")):
        true = -np.interp(te, T["time_s"], T[f"slip_x_{w}"])          # the plant's sign: positive driving
        moving = (v > 5.0) & (np.abs(true) < 0.3)
        est = np.array([e[f"slip_est_{i}"] for e in r.ecu])
        assert np.max(np.abs(est - true)[moving]) < 0.03, w
        plain = (v - yaw * vm.wheel_y_m[i] - np.interp(te, T["time_s"], T[f"wheel_speed_{w}_mps"])) / v
        if i < 2:                                                      # the steered wheels
            assert np.max(np.abs(plain - true)[moving]) > 0.1, w
