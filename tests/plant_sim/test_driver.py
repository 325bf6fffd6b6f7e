"""The path-following driver on the straight lane: the Stanley law it is (heading error plus the atan of the lateral
error over speed, through the steering ratio), the heading error wrapped once the car has turned round, and the
lane kept in a braking run whose wheels keep rolling."""
import math

import numpy as np
import pytest

from plant_sim import course
from plant_sim import layout as L
from plant_sim.driver import path_follower
from plant_sim.params import load_vehicle
from plant_sim.plant import initial_state
from plant_sim.scenario import load_scenario, prepare
from plant_sim.signals import truth_columns
from plant_sim.simulate import simulate


@pytest.fixture(scope="module")
def prepared():
    veh = load_vehicle("sedan")
    return veh, prepare(load_scenario("straight_braking"), veh)


def state(prep, y=0.0, yaw=0.0, speed=20.0):
    x = initial_state(prep.derived, speed)
    x[L.X], x[L.Y], x[L.YAW] = 30.0, y, yaw
    return x


def stanley(veh, y, yaw, speed):
    """REFERENCE for a straight line on y = 0 (no curvature, so no feed-forward): road-wheel angle = heading
    error + atan(k e / v), e the lateral error towards the line, times the steering ratio."""
    k = load_scenario("straight_braking").steering.gain_per_s
    return veh.spec.steering.ratio * (-yaw + math.atan(k * (0.0 - y) / speed))


def test_the_straight_course_is_the_lane_the_car_starts_in():
    line = course.line("straight", 1.84, 40.0, 0.1, 500.0)
    assert np.all(line[:, 1] == 0.0) and line[0, 0] < 0.0 <= line[-1, 0] - 500.0 + course.LINE_SPACING_M
    assert np.all(np.diff(line[:, 0]) == pytest.approx(course.LINE_SPACING_M))
    assert np.array_equal(course.line("iso3888_2", 1.84, 40.0, 0.1, 500.0),
                          course.reference_line(1.84, 40.0, 0.1, 500.0))
    with pytest.raises(ValueError, match="unknown course type 'oval'"):
        course.line("oval", 1.84, 40.0, 0.1, 500.0)


@pytest.mark.parametrize("y,yaw,speed", [(0.0, 0.0, 20.0), (0.5, 0.0, 20.0), (-1.2, 0.0, 8.0), (0.0, 0.05, 25.0),
                                         (0.3, -0.1, 15.0)])
def test_the_driver_steers_by_the_stanley_law(prepared, y, yaw, speed):
    veh, prep = prepared
    got = path_follower(state(prep, y, yaw, speed), prep.driver, prep.path)
    assert got == pytest.approx(stanley(veh, y, yaw, speed), abs=1e-12)


@pytest.mark.parametrize("turns", [1, -1, 3])
def test_a_car_turned_round_whole_turns_steers_as_if_it_had_not(prepared, turns):
    veh, prep = prepared
    for yaw in (0.1, -0.4, 2.5):
        spun = path_follower(state(prep, 0.2, yaw + 2 * math.pi * turns), prep.driver, prep.path)
        assert spun == pytest.approx(path_follower(state(prep, 0.2, yaw), prep.driver, prep.path), abs=1e-9)
        assert abs(spun) <= veh.spec.steering.ratio * (math.pi + math.pi / 2)


def test_with_rolling_wheels_the_driver_keeps_the_lane_on_split_friction():
    """20 bar on split friction locks the icy side only: the dry side's braking force yaws the car to the right.
    The lane-keeping driver holds it within a lane (the same braking with the handwheel straight leaves it)."""
    veh = load_vehicle("sedan")
    held = truth_columns(simulate(load_scenario("split_mu_braking", {"brake.pressure_bar": 20.0}), veh).rec)
    free = truth_columns(simulate(load_scenario("split_mu_braking", {"brake.pressure_bar": 20.0,
                                                                     "steering.type": "none"}), veh).rec)
    moving = held["speed_mps"] > 3.0
    assert np.min(held["omega_fr_radps"][moving]) > 0.0 and np.min(held["omega_fl_radps"][moving]) == 0.0
    assert np.max(np.abs(held["y_m"])) < 0.5 and np.max(np.abs(held["yaw_rad"])) < math.radians(5.0)
    assert np.max(held["handwheel_rad"]) > math.radians(5.0)        # it counter-steers, to the left
    assert np.max(np.abs(free["y_m"])) > 3.0 and np.max(np.abs(free["yaw_rad"])) > math.radians(45.0)
