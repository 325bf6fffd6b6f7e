"""The SocketCAN path for real, on vcan0 (in the vcan VM when this host has none): a lock-step run equals the
in-process loop, the codec works on a real CAN socket with kernel-side ID filters, and a killed ECU leaves the
plant under the driver with complete files. Timing figures come from the host, never from here."""
from __future__ import annotations

import signal
import tempfile
from pathlib import Path

import can
import numpy as np
import pytest

from dbc.codec import Packer, Parser
from dbc.filters import rx_filters
from node.transport import open_bus
from hil_support import assert_health, hil_run, inproc_subprocess, load, truth, vm_env, wire_free

pytestmark = pytest.mark.vcan
BUS = "socketcan:vcan0"
# Python is ~10x slower in the VM; the recording (its writers' start-up: 80 s of a 250 s run there) is no SocketCAN
# matter and is tested on udp_loopback
SLOW = ("--no-baselines", "--hang-timeout", "60", "--start-timeout", "900", "--no-log")


@pytest.fixture(scope="module")
def env() -> dict:
    return vm_env(Path(tempfile.gettempdir()))


def test_lockstep_over_vcan0_equals_inproc(tmp_path, env):
    ref = inproc_subprocess(tmp_path / "inproc", 2.5, env)
    code, log = hil_run(tmp_path / "bus", BUS, "lockstep", 2.5, *SLOW, env=env, timeout_s=900)
    assert code == 0, log
    rep, _ = load(tmp_path / "bus")
    assert rep["bus"].startswith("hil: socketcan vcan0"), rep["bus"]
    assert rep["outcome"] == "completed"
    assert wire_free(rep) == wire_free(ref)
    for name in ("truth.csv", "ecu.csv"):
        assert (tmp_path / "bus" / name).read_bytes() == (tmp_path / "inproc" / name).read_bytes(), name
    assert_health(rep, plant={"overruns": 0, "slips": 0}, ecu={"overruns": 0, "skipped": 0})


def test_codec_on_a_socketcan_socket_with_kernel_filters():
    ecu_bus, _ = open_bus(BUS, node="ecu", can_filters=rx_filters("ECU"))
    plant_bus, _ = open_bus(BUS, node="plant", can_filters=rx_filters("PLANT"))
    tx, _ = open_bus(BUS, node="hil")                               # sends everything, filters nothing

    def send(bus, fid, data):
        bus.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))

    try:
        assert ecu_bus._is_filtered and plant_bus._is_filtered     # set in the kernel: python-can filters nothing
        plant, ecu = Packer("PLANT"), Packer("ECU")
        sent = []
        for k in range(20):
            for name in ("ESC_WheelSpeeds", "ESC_Dynamics", "ESC_Driver", "PLANT_SimTime"):
                sent.append(plant.encode(name, {"SimTime": k * 0.01} if name == "PLANT_SimTime" else {}))
                send(tx, *sent[-1])
            for name in ("ECU_BrakeCmd", "ECU_AfsCmd", "ECU_Status"):
                send(tx, *ecu.encode(name, {}))
            send(tx, 0x7FF, bytes(8))                               # in no DBC
        send(ecu_bus, *ecu.encode("ECU_BrakeCmd", {}))              # the ECU's own frame: never back to it
        parser = Parser("ECU")
        got = []
        while (m := ecu_bus.recv(0.5)) is not None:
            got.append((m.arbitration_id, bytes(m.data)))
            assert parser.feed(m.arbitration_id, m.data, len(got) * 0.0025) is not None
        assert got == sent                   # only what the DBC says the ECU receives, in order
        h = parser.health()
        assert h["total.accepted"] == 80 and h["total.crc_errors"] == h["total.counter_jumps"] == 0
        assert h["not_for_node"] == h["unknown_id"] == 0
        plant_got = []
        while (m := plant_bus.recv(0.5)) is not None:
            plant_got.append(m.arbitration_id)
        assert sorted(set(plant_got)) == [0x120, 0x121, 0x130] and len(plant_got) == 61
    finally:
        for bus in (ecu_bus, plant_bus, tx):
            bus.shutdown()


def test_killed_ecu_over_vcan0_plant_goes_on_under_the_driver(tmp_path, env):
    code, log = hil_run(tmp_path, BUS, "lockstep", 2.0, *SLOW, "--inject", "kill:ecu@1.0", env=env,
                        timeout_s=900)
    assert code == 0, log
    rep, tim = load(tmp_path)
    assert rep["outcome"] == "completed"
    ecu = rep["processes"]["ecu"][0]
    assert ecu["exit_code"] == -signal.SIGKILL and "kill injected" in ecu["how"]
    c = truth(tmp_path)
    assert c["time_s"].size == 200                                   # complete despite the kill
    late = c["time_s"] > 1.0 + 0.1 + 0.05                           # past the commands' timeout
    assert np.all(c["afs_request_rad"][late] == 0.0)
    assert all(np.all(c[f"brake_request_{w}_pa"][late] == 0.0) for w in ("fl", "fr", "rl", "rr"))
    assert np.any(np.diff(c["handwheel_rad"][late]) != 0)           # the driver steers on
    assert tim["counters"]["plant"]["missed_periods"] > 50
    assert_health(rep, absent=("ecu",), plant={"rx_timeouts": 4}, observer={"rx_timeouts": 4})
