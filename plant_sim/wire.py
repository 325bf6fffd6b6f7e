"""The plant's wire table, derived from the signals its layout names for each field (sensor slots out, actuator
inputs in), plus its clock. Checked against the DBC on import (dbc.wire): a signal that is missing, not the
plant's, or in a unit that does not convert to the field's is an error here.
"""
from __future__ import annotations

from dbc.wire import TIME_FRAME, Link, Wire

from . import actuators
from . import layout as L


def links(layout) -> tuple[Link, ...]:
    return tuple(Link(signal, slot, f.unit) for f in layout.fields for signal, slot in f.links())


SENSOR_LINKS = links(L.SENSORS) + (Link(f"{TIME_FRAME}.SimRunning", "running", "-"),
                                   Link(f"{TIME_FRAME}.SimTime", "sim_time", "s"))
COMMAND_LINKS = links(L.INPUT)
SAFE_INPUTS = actuators.SAFE_INPUTS          # each commanded input while its command is missing

WIRE = Wire("PLANT", SENSOR_LINKS + COMMAND_LINKS)
unmatched = {link.field for link in COMMAND_LINKS} ^ set(SAFE_INPUTS)
if unmatched:
    raise ImportError(f"plant wire: commanded inputs and the actuators' safe inputs differ: {sorted(unmatched)}")
