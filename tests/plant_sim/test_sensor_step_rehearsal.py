"""The real-time plant's rehearsal of its sensor step (plant_sim.process.Rehearsal) moves nothing of the run: with
one before every sensor step, the frames sent (noise draws, counters, freshness and MACs included) and the state are
byte-identical to a run without."""
from dataclasses import replace

import numpy as np

from plant_sim.frames import PlantFrames
from plant_sim.params import load_vehicle
from plant_sim.actuators import request_limits
from plant_sim.process import Rehearsal
from plant_sim.scenario import load_scenario
from plant_sim.sensors import SensorCluster
from plant_sim.simulate import Run

KEY = bytes(range(16))


def sensor_steps(rehearse: bool, n: int = 60) -> tuple[list, np.ndarray]:
    sedan = load_vehicle("sedan")
    noisy = replace(sedan.spec.sensors, yaw_rate_noise_radps=0.01, accel_noise_mps2=0.05, seed=3)
    vehicle = replace(sedan, spec=replace(sedan.spec, sensors=noisy))
    run = Run(load_scenario("fmvss126_swd", {"duration_s": 2.0}), vehicle)
    sensors, frames = SensorCluster.for_run(run), PlantFrames(KEY, request_limits(vehicle))
    rehearsal = Rehearsal(run, KEY, request_limits(vehicle)) if rehearse else None
    assert sensors._noisy, "a reading without noise draws would not show a rehearsal taking one"
    sent = []
    for _ in range(n):
        if rehearsal:
            x, u = run.x.copy(), run.u.copy()
            rehearsal(run.x, run.u, 0.01, run.t)
            assert np.array_equal(run.x, x) and np.array_equal(run.u, u)
        sent.append(frames.sensor_frames(sensors.read(run.x, run.u, 0.01, run.t), run.t))
        run.advance(10)
    return sent, run.x.copy()


def test_a_rehearsed_sensor_step_sends_the_same_bytes():
    plain, rehearsed = sensor_steps(False), sensor_steps(True)
    assert plain[0] == rehearsed[0]
    assert np.array_equal(plain[1], rehearsed[1])
    assert len(plain[0][0]) == 5                    # four sensor frames and their authenticator
