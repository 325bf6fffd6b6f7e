"""The harness's command-line pieces: fault-injection specs, the bus log's channel name, --set split between
the plant and the ECU."""
import pytest


def test_fault_injection_specs():
    from hil.faults import parse_injection
    inj = parse_injection("kill:ecu@1.5")
    assert (inj.action, inj.target, inj.at_s) == ("kill", "ecu", 1.5) and str(inj) == "kill:ecu@1.5"
    for bad in ("kill:ecu", "boom:ecu@1", "kill:hil@1", "restart:plant@1", "kill:ecu@-1", "kill:ecu@x"):
        with pytest.raises(ValueError):
            parse_injection(bad)


def test_bus_log_channel_names():
    from hil.bus_logger import log_channel
    assert log_channel("hil: socketcan vcan0 (auto: vcan0 is up)") == "vcan0"
    assert log_channel("hil: udp_loopback 239.1.2.3:4000 (spec 'udp:239.1.2.3:4000')") == "udploopback0"


def test_sets_split_between_plant_and_ecu():
    from hil.bus_run import process_sets
    from typedtoml import parse_sets
    assert process_sets(parse_sets(["duration_s=2", "ecu.esp.k_yaw_nmps=1", "vehicle.body.mass_kg=1600"])) == (
        ["duration_s=2", "vehicle.body.mass_kg=1600"], ["esp.k_yaw_nmps=1"])
