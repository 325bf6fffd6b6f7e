"""Braking with ABS in the closed loop, judged on the plant's truth (hil.kpi.braking): straight braking on a dry
road stops shorter than with locked wheels, and split-mu braking from 100 km/h (0.2 / 1.0) with the lane-keeping
driver keeps the heading within 10 deg and the lane within 1 m in every mode with ABS (the issue's targets; the
stopping distance against 1.3x the ideal is reported in the README's table, not met by every mode)."""
import pytest

from hil.kpi import BRAKING_MAX_HEADING_DEG, BRAKING_MAX_LATERAL_M
from hil.runner import resolve, run_one

WITH_ABS = ["afs", "esp", "parallel", "integrated", "allocation"]


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
def test_abs_stops_shorter_than_locked_wheels(vehicle):
    locked = run_one(resolve("straight_braking", vehicle, "none")).report["braking"]
    b = run_one(resolve("straight_braking", vehicle, "esp")).report["braking"]
    assert b["stopped"] and b["stopping_distance_m"] < locked["stopping_distance_m"]
    assert b["stopping_distance_ratio"] < 1.06                   # within 6 % of the ideal v0^2 / (2 mu g)


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
@pytest.mark.parametrize("mode", WITH_ABS)
def test_split_mu_braking_keeps_the_car_in_its_lane(vehicle, mode):
    b = run_one(resolve("split_mu_braking", vehicle, mode)).report["braking"]
    assert b["stopped"]
    assert b["heading_change_deg"] <= BRAKING_MAX_HEADING_DEG and b["lateral_deviation_m"] <= BRAKING_MAX_LATERAL_M, b
    assert b["stopping_distance_ratio"] < 1.45, b


@pytest.mark.parametrize("speed, low, high", [(80.0, 0.3, 0.9), (120.0, 0.1, 1.0)])
def test_split_mu_braking_at_other_speeds_and_frictions(speed, low, high):
    sets = {"speed.initial_kmh": speed, "road.mu": high, "road.patches": [{"mu": low, "y_min_m": 0.0}]}
    for mode in ("esp", "integrated", "allocation"):
        b = run_one(resolve("split_mu_braking", "sedan", mode, sets=sets)).report["braking"]
        assert b["heading_change_deg"] <= BRAKING_MAX_HEADING_DEG and b["lateral_deviation_m"] <= 1.0, (mode, b)
