"""The ECU's wire table, derived from the signals its declarations name (ecu.signals: inputs in; commands, fault
flags and status out), plus what is not a quantity of its own: the echoed counter, the degraded flag and the
mode. Checked against the DBC on import (dbc.wire).
"""
from __future__ import annotations

from common.layout import fields_of
from dbc.wire import ECHOED_FRAME, Link, Wire

from .signals import Commands, CycleLog, Faults, Inputs

SENSORS = ("ESC_WheelSpeeds", ECHOED_FRAME, "ESC_Driver")        # the frames an input sample is made of


def links(cls, prefix: str = "") -> tuple[Link, ...]:
    return tuple(Link(signal, prefix + slot, f.unit) for f in fields_of(cls) for signal, slot in f.links())


WIRE = Wire("ECU", links(Inputs) + links(Commands) + links(CycleLog) + links(Faults, "fault_") + (
    Link("ECU_BrakeCmd.BrakeCmd_SensorEcho", "sensor_counter", "-"),
    Link("ECU_AfsCmd.AfsCmd_SensorEcho", "sensor_counter", "-"),
    Link("ECU_Status.FaultDegraded", "degraded", "-"),
    Link("ECU_Status.EcuMode", "mode", "-"),
))
