"""A scenario's sensor faults seen from the ECU's side of the wire: a dropout arrives as an input its sensor
disowns (no value, named in Inputs.invalid); an offset arrives as a reading off by the offset."""
import math

import pytest

from ecu.frames import EcuFrames
from plant_sim.frames import PlantFrames
from plant_sim.params import load_vehicle
from plant_sim.scenario import load_scenario
from plant_sim.sensors import SensorCluster
from plant_sim.simulate import Run


def ecu_inputs(faults: list[dict], t: float):
    """What the ECU decodes of the plant's sensor frames at t, the faults active (straight at 80 km/h)."""
    run = Run(load_scenario("straight", {"sensor_faults": faults}), load_vehicle("sedan"))
    run.advance(int(round(t / run.h)))
    cluster, frames, ecu = SensorCluster.for_run(run), PlantFrames(), EcuFrames("none")
    for fid, data in frames.sensor_frames(cluster.read(run.x, run.u, 0.01, run.t), run.t, cluster.invalid(run.t)):
        ecu.feed(fid, data, run.t)
    return ecu.inputs(run.t)


def test_a_dropout_reaches_the_ecu_as_an_invalid_input():
    got = ecu_inputs([{"signal": "wheel_speed_fl", "kind": "dropout", "start_s": 0.5}], 1.0)
    assert got.invalid == frozenset({"wheel_speed_fl"}) and math.isnan(got.wheel_speed[0])
    assert all(v == pytest.approx(80 / 3.6, rel=0.02) for v in got.wheel_speed[1:])
    assert not math.isnan(got.yaw_rate) and not got.timeout
    assert ecu_inputs([{"signal": "wheel_speed_fl", "kind": "dropout", "start_s": 1.5}], 1.0).invalid == frozenset()


def test_an_offset_reaches_the_ecu_within_the_signals_resolution():
    got = ecu_inputs([{"signal": "yaw_rate", "kind": "offset", "value": 15.0, "unit": "deg/s", "start_s": 0.5}],
                     1.0)
    assert math.degrees(got.yaw_rate) == pytest.approx(15.0, abs=0.01)          # YawRate: 0.01 deg/s per bit
    assert got.invalid == frozenset()
