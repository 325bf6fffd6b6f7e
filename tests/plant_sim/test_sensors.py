"""The ESC sensor cluster: what it reads against the plant's truth, and its seeded noise, bias and resolution."""
import math
from dataclasses import replace

import numpy as np
import pytest

from plant_sim import layout as L
from plant_sim.params import load_vehicle
from plant_sim.scenario import load_scenario
from plant_sim.sensors import SensorCluster
from plant_sim.simulate import Run


@pytest.fixture(scope="module")
def sedan():
    return load_vehicle("sedan")


@pytest.fixture(scope="module")
def run(sedan):
    """A steady turn at about 4 m/s^2 (the end of a step steer); the tests only read it."""
    run = Run(load_scenario("iso7401_step", {"duration_s": 5.0}), sedan)
    run.advance(run.n_steps - 1)
    return run


def test_clean_reading_matches_truth(sedan, run):
    r = SensorCluster.for_run(run, sedan.spec.sensors).read(run.x, run.u, 0.01)
    assert r[L.S_YAW_RATE] == pytest.approx(run.x[L.R], abs=1e-12)
    v = run.x[L.U]
    assert np.allclose(r[L.S_WHEEL_SPEED:L.S_WHEEL_SPEED + 4], v, rtol=0.03)
    # steady turn at ~4 m/s^2: the accelerometer also sees g sin(roll) of the rolled body
    roll = run.x[L.ROLL]
    ay_true = v * run.x[L.R]
    assert r[L.S_LAT_ACCEL] == pytest.approx(ay_true + 9.81 * math.sin(roll), rel=0.03)
    assert r[L.S_HANDWHEEL] == run.u[L.U_HANDWHEEL]


def test_noise_is_seeded_and_resolution_quantises(sedan, run):
    cfg = replace(sedan.spec.sensors, yaw_rate_noise_radps=0.01, yaw_rate_bias_radps=0.02,
                  yaw_rate_resolution_radps=0.001, seed=7)
    a = SensorCluster.for_run(run, cfg).read(run.x, run.u, 0.01)[L.S_YAW_RATE]
    b = SensorCluster.for_run(run, cfg).read(run.x, run.u, 0.01)[L.S_YAW_RATE]
    assert a == b                                                   # same seed, same reading
    c = SensorCluster.for_run(run, replace(cfg, seed=8)).read(run.x, run.u, 0.01)[L.S_YAW_RATE]
    assert c != a
    assert abs(a / 0.001 - round(a / 0.001)) < 1e-9                 # on the resolution grid
    many = SensorCluster.for_run(run, cfg)
    samples = np.array([many.read(run.x, run.u, 0.01)[L.S_YAW_RATE] for _ in range(400)])
    assert np.mean(samples) - run.x[L.R] == pytest.approx(0.02, abs=0.003)     # the bias
    assert np.std(samples) == pytest.approx(0.01, rel=0.2)                      # the noise
