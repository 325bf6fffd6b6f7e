"""A sensor fault injected by the scenario (plant_sim.faults) in the closed loop: the yaw-rate sensor's offset of
15 deg/s on a straight road is flagged within 300 ms and no wheel is braked beyond 10 bar (the issue's target, as
the report's sensor_fault section judges it from the plant's truth and ecu.csv); the sensor_flags section names
the sensor and tells a false alarm from a found fault."""
import pytest

from hil.kpi import FAULT_FLAG_WITHIN_S, FAULT_MAX_PRESSURE_BAR
from hil.runner import resolve, run_one


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
@pytest.mark.parametrize("mode", ["afs", "esp", "parallel", "integrated", "allocation"])
def test_a_yaw_rate_offset_on_a_straight_road(vehicle, mode):
    res = run_one(resolve("yaw_sensor_offset", vehicle, mode))
    sf = res.report["sensor_fault"]
    assert sf["latency_s"] is not None and sf["latency_s"] <= FAULT_FLAG_WITHIN_S, sf
    assert sf["peak_request_bar"] <= FAULT_MAX_PRESSURE_BAR and sf["pass"], sf
    assert res.report["kpi"]["peak_afs_deg"] < 0.5
    degraded = [r for r in res.ecu if r["time_s"] >= sf["flagged_s"]]
    assert degraded and all(r["degraded"] and r["fault_plausibility"] for r in degraded)
    flags = res.report["sensor_flags"]
    assert flags["sensors"] == ["yaw_rate"] and flags["flagged_s"] == sf["flagged_s"]
    assert flags["injected"] and not flags["false_alarm"]


def test_a_run_without_injected_faults_has_no_such_section():
    rep = run_one(resolve("straight_braking", "sedan", "esp")).report
    assert "sensor_fault" not in rep
    assert rep["sensor_flags"] == {"flagged_s": None, "sensors": [], "injected": False, "false_alarm": False}
