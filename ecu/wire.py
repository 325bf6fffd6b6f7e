"""The ECU's wire table: which DBC signal carries which of its fields (sensor inputs in; commands and status
out), checked against the DBC on import (dbc.wire)."""
from __future__ import annotations

from common.layout import fields_of
from common.wheels import WHEELS
from dbc.wire import ECHOED_FRAME, TIME_FRAME, Link, Wire

from .signals import Commands, CycleLog, Faults, Inputs

_UNITS = {f"{f.name}_{w}" if f.wheels else f.name: f.unit for cls in (Inputs, Commands, CycleLog)
          for f in fields_of(cls) for w in (WHEELS if f.wheels else (None,))}
_UNITS.update({f"fault_{f.name}": f.unit for f in fields_of(Faults)})
_UNITS.update({"degraded": "-", "sensor_counter": "-", "mode": "-", "sim_time": "s", "running": "-"})


def _link(signal: str, field: str) -> Link:
    return Link(signal, field, _UNITS[field])


SENSOR_LINKS = (
    *(_link(f"ESC_WheelSpeeds.WhlSpd_{w.upper()}", f"wheel_speed_{w}") for w in WHEELS),
    _link(f"{ECHOED_FRAME}.YawRate", "yaw_rate"),
    _link(f"{ECHOED_FRAME}.LatAccel", "lat_accel"),
    _link(f"{ECHOED_FRAME}.LongAccel", "long_accel"),
    _link("ESC_Driver.SteeringWheelAngle", "handwheel"),
    _link("ESC_Driver.MasterCylPressure", "master_pressure"),
    _link(f"{TIME_FRAME}.SimRunning", "running"),
    _link(f"{TIME_FRAME}.SimTime", "sim_time"),
)
COMMAND_LINKS = (
    _link("ECU_BrakeCmd.BrakeCmd_SensorEcho", "sensor_counter"),
    *(_link(f"ECU_BrakeCmd.PressReq_{w.upper()}", f"pressure_cmd_{w}") for w in WHEELS),
    _link("ECU_AfsCmd.AfsCmd_SensorEcho", "sensor_counter"),
    _link("ECU_AfsCmd.AfsAngleReq", "afs_cmd"),
    _link("ECU_AfsCmd.AfsActive", "afs_active"),
    _link("ECU_AfsCmd.EspActive", "esp_active"),
)
STATUS_LINKS = (
    _link("ECU_Status.EcuMode", "mode"),
    _link("ECU_Status.AfsActive", "afs_active"),
    _link("ECU_Status.EspActive", "esp_active"),
    _link("ECU_Status.Oversteer", "oversteer"),
    _link("ECU_Status.Understeer", "understeer"),
    _link("ECU_Status.FaultSensorTimeout", "fault_timeout"),
    _link("ECU_Status.FaultSensorE2E", "fault_e2e"),
    _link("ECU_Status.FaultSensorRange", "fault_range"),
    _link("ECU_Status.FaultDegraded", "degraded"),
    _link("ECU_Status.YawMomentReq", "yaw_moment"),
    _link("ECU_Status.RefYawRate", "ref_yaw_rate"),
    _link("ECU_Status.BetaEst", "beta_est"),
)
SENSORS = ("ESC_WheelSpeeds", ECHOED_FRAME, "ESC_Driver")        # the frames an input sample is made of
WIRE = Wire("ECU", SENSOR_LINKS + COMMAND_LINKS + STATUS_LINKS)
