"""The plant's wire table: which DBC signal carries which of its fields (sensor slots out, actuator inputs in).

Checked against the DBC on import (dbc.wire): a signal that is missing, not the plant's, or in a unit that does
not convert to the field's is an error here.
"""
from __future__ import annotations

from common.wheels import WHEELS
from dbc.wire import TIME_FRAME, Link, Wire

from . import actuators
from . import layout as L


def _sensor(signal: str, slot: str) -> Link:
    return Link(signal, slot, L.SENSORS.slot_field(slot).unit)


SENSOR_LINKS = (
    *(_sensor(f"ESC_WheelSpeeds.WhlSpd_{w.upper()}", f"wheel_speed_{w}") for w in WHEELS),
    _sensor("ESC_Dynamics.YawRate", "yaw_rate"),
    _sensor("ESC_Dynamics.LatAccel", "lat_accel"),
    _sensor("ESC_Dynamics.LongAccel", "long_accel"),
    _sensor("ESC_Driver.SteeringWheelAngle", "handwheel"),
    _sensor("ESC_Driver.MasterCylPressure", "master_pressure"),
    _sensor("ESC_Driver.BrakePedalSwitch", "brake_switch"),
    _sensor("ESC_Driver.SteeringWheelSpeed", "handwheel_rate"),
    Link(f"{TIME_FRAME}.SimRunning", "running", "-"),
    Link(f"{TIME_FRAME}.SimTime", "sim_time", "s"),
)
# what the actuators take, and what each input is while its command is missing
COMMAND_LINKS = tuple(Link(signal, slot, L.INPUT.slot_field(slot).unit) for signal, slot, _ in actuators.COMMANDS)
SAFE_INPUTS = {slot: safe for _, slot, safe in actuators.COMMANDS}

WIRE = Wire("PLANT", SENSOR_LINKS + COMMAND_LINKS)
