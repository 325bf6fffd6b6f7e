"""Rollover: the SUV without control rolls over in the sine with dwell at 270 deg. The plant ends the run at the
first recorded sample beyond the limit (common.definitions), and every verdict of that run fails with the reason."""
import math

import numpy as np
import pytest

from common.definitions import ROLLOVER_ROLL_DEG
from hil.runner import resolve, run_one
from plant_sim.params import load_vehicle
from plant_sim.scenario import load_scenario
from plant_sim.simulate import simulate


@pytest.fixture(scope="module")
def rolled():
    return run_one(resolve("fmvss126_swd", "suv", "none", sets={"steering.amplitude_deg": 270.0}))


def test_the_plant_ends_the_run_at_the_rollover(rolled):
    c = rolled.truth
    roll = np.degrees(np.abs(c["roll_rad"]))
    assert roll[-1] > ROLLOVER_ROLL_DEG and np.all(roll[:-1] <= ROLLOVER_ROLL_DEG)     # the last sample is it
    assert c["time_s"][-1] < 6.0                                                       # the scenario runs 6.5 s
    assert np.all(c["z_m"] > 0.0)                                                      # never through the road


def test_every_verdict_of_a_rolled_run_fails_with_the_reason(rolled):
    rep = rolled.report
    assert rep["rollover"]["rolled_over"] and rep["rollover"]["time_s"] == pytest.approx(rolled.truth["time_s"][-1])
    assert rep["kpi"]["rolled_over"] and rep["fmvss126"]["pass"] is False
    assert rep["fmvss126"]["fail_reason"].startswith("rolled over at t = ")


def test_the_open_loop_run_stops_too_and_a_controlled_suv_stays_upright():
    run = simulate(load_scenario("fmvss126_swd", {"steering.amplitude_deg": 270.0}), load_vehicle("suv"))
    assert run.rolled_over_s is not None and run.done and run.rec.t[-1] == run.rolled_over_s
    rep = run_one(resolve("fmvss126_swd", "suv", "esp", sets={"steering.amplitude_deg": 270.0})).report
    assert not rep["rollover"]["rolled_over"] and rep["kpi"]["peak_roll_deg"] < 20.0 and not math.isnan(
        rep["fmvss126"]["yaw_ratio_cos_1_00"])
