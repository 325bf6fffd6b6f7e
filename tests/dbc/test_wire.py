"""Wire tables are checked against the DBC when built: signal, node and unit."""
import math

import pytest

from dbc.wire import Link, Wire, WireError
from ecu.wire import WIRE as ECU_WIRE
from plant_sim.wire import WIRE as PLANT_WIRE


def test_units_convert_as_the_dbc_says():
    w = Wire("ECU", [Link("ESC_WheelSpeeds.WhlSpd_FL", "v", "m/s"), Link("ESC_Dynamics.YawRate", "r", "rad/s")])
    assert w.decode("ESC_WheelSpeeds", {"WhlSpd_FL": 36.0}) == {"v": 10.0}
    assert w.decode("ESC_Dynamics", {"YawRate": 180.0}) == {"r": pytest.approx(math.pi)}


def test_a_unit_that_does_not_convert_is_refused():
    with pytest.raises(WireError, match="ESC_Dynamics.YawRate is in 'deg/s' in the DBC, which does not convert"):
        Wire("ECU", [Link("ESC_Dynamics.YawRate", "yaw_rate", "m/s")])


def test_a_missing_signal_or_a_foreign_message_is_refused():
    with pytest.raises(WireError, match="no signal ESC_Dynamics.Yaw"):
        Wire("ECU", [Link("ESC_Dynamics.Yaw", "yaw_rate", "rad/s")])
    with pytest.raises(WireError, match="neither sent nor received by NOBODY"):
        Wire("NOBODY", [Link("ESC_Dynamics.YawRate", "yaw_rate", "rad/s")])


def test_quality_signals_are_sent_all_valid_and_checked():
    values = PLANT_WIRE.encode("ESC_Dynamics", {"yaw_rate": 0.0, "lat_accel": 0.0, "long_accel": 0.0})
    assert values["Dyn_Qf"] == 7                  # the DBC's AllValid value
    assert ECU_WIRE.all_valid("ESC_Dynamics", values)
    assert not ECU_WIRE.all_valid("ESC_Dynamics", {**values, "Dyn_Qf": 5})


def test_every_signal_a_node_sends_is_in_its_table():
    """Nothing a node sends is left at the codec's default by a forgotten link (E2E signals aside)."""
    from dbc.codec import load_database
    from dbc.secoc import COVERS_ATTRIBUTE
    from dbc.wire import quality_signals
    for node, wire in (("PLANT", PLANT_WIRE), ("ECU", ECU_WIRE)):
        for m in load_database().messages:
            if node not in m.senders or COVERS_ATTRIBUTE in m.dbc.attributes:
                continue                # an authenticator's payload is dbc.secoc's
            linked = set(wire.signals(m.name))
            skip = {f"{m.name}_CRC", f"{m.name}_Counter", *quality_signals(m)}
            missing = {s.name for s in m.signals} - linked - skip
            assert not missing, f"{node} sends {m.name} without {sorted(missing)}"
