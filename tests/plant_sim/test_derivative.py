"""The plant's derivative at fixed states: `model.evaluate` at three stored states and inputs (a sine with dwell on
the sedan, a lane change on the SUV, split-mu braking with locked wheels) gives the stored generalised
accelerations, tyre forces, slips and per-step coefficients, so a reorganisation of the model is checked.

The stored values were taken from the model before it was split into chassis, knuckle, tyre, suspension and
wheel-spin parts (data/derivative.json names each value by its layout field).
"""
import json
from pathlib import Path

import numpy as np
import pytest

from plant_sim import layout as L
from plant_sim import model
from plant_sim.pack import pack_vehicle
from plant_sim.params import load_vehicle

CASES = json.loads((Path(__file__).parent / "data" / "derivative.json").read_text())["cases"]


def vector(layout, values: dict) -> np.ndarray:
    v = np.zeros(layout.size)
    for name, value in values.items():
        f = layout[name]
        v[f.offset:f.offset + f.n] = value
    return v


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_derivative_at_a_stored_state(case):
    x, u = vector(L.STATE, case["state"]), vector(L.INPUT, case["inputs"])
    p = pack_vehicle(load_vehicle(case["vehicle"]))
    ws, y = np.zeros(model.N_WS), np.zeros(L.N_OUT)
    model.evaluate(x, u, p, np.array(case["road"]), ws, y)
    exp = case["expected"]
    got = {"accelerations": ws[model.WS_ACC:model.WS_ACC + 10]}
    for name in ("fz", "fx", "fy", "slip_x", "slip_y", "steer", "mu", "rd", "susp_force", "drive_torque"):
        f = L.OUTPUT[name]
        got[name] = y[f.offset:f.offset + 4]
    for name in ("wheel_torque", "brake_capacity", "defl_x_a", "defl_x_b", "defl_y_a", "defl_y_b"):
        f = model.WORKSPACE[name]
        got[name] = ws[f.offset:f.offset + 4]
    for name, want in exp.items():
        np.testing.assert_allclose(got[name], want, rtol=1e-12, atol=1e-12, err_msg=f"{case['name']}: {name}")


def test_the_stored_states_exercise_the_model():
    """The cases are not trivial: the car turns, a wheel is braked to a lock, the AFS steers."""
    by = {c["name"]: c for c in CASES}
    assert abs(by["swd_sedan"]["state"]["yaw_rate_body"]) > 0.3
    assert max(abs(s) for s in by["splitmu_sedan"]["expected"]["slip_x"]) > 0.5
    assert abs(by["swd_sedan"]["state"]["afs_angle"]) > 1e-3
