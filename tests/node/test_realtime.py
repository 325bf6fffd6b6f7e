"""The node runtime under the two processes: rate keeping and its overrun policies, the real-time setup, kernel
receive stamps, and a node's bus with its receive filters and reader queue."""
from __future__ import annotations

import gc
import os
import threading
import time

import can
import numpy as np
import pytest

from dbc.codec import Packer
from dbc.filters import rx_filters
from node.realtime import RateKeeper, arrival_time, realtime_release, realtime_setup, stats
from node.rx_queue import DirectRx, RxQueue
from node.transport import open_bus


class FakeClock:
    """A clock the test moves: sleeping advances it exactly; moving `t` by hand makes the process late."""

    def __init__(self, t: float = 100.0):
        self.t = t
        self.slept = []

    def __call__(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        self.slept.append(dt)
        self.t += dt


def keeper(policy: str, period=0.01, **kw) -> tuple[RateKeeper, FakeClock]:
    clock = FakeClock()
    return RateKeeper(period, clock.t, policy, clock=clock, sleep=clock.sleep, **kw), clock


def test_on_time_cycles_sleep_to_the_absolute_grid_without_drift():
    rk, clock = keeper("skip")
    for k in range(1000):
        assert rk.wait() == k
        clock.t += 0.003                   # work
        rk.done()
    assert clock.t == pytest.approx(100.0 + 999 * 0.01 + 0.003)
    assert max(rk.lateness) == pytest.approx(0.0, abs=1e-9) and rk.overruns == rk.skipped == 0
    assert np.allclose(rk.compute, 0.003)


def test_skip_policy_drops_missed_deadlines_and_counts_the_overrun():
    rk, clock = keeper("skip")
    rk.wait()
    clock.t += 0.035                       # a cycle that ran 3.5 periods
    rk.done()
    assert rk.overruns == 1
    assert rk.wait() == 3                  # deadlines 1 and 2 are gone, 3 runs 5 ms late
    assert rk.skipped == 2 and rk.lateness[-1] == pytest.approx(0.005)
    rk.done()
    assert rk.wait() == 4 and rk.lateness[-1] == pytest.approx(0.0, abs=1e-9)


def test_catch_up_policy_runs_missed_steps_back_to_back():
    rk, clock = keeper("catch_up", period=0.001, max_burst=10)
    rk.wait()
    clock.t += 0.0045                      # 4.5 steps late
    rk.done()
    lateness = []
    for k in range(1, 7):
        assert rk.wait() == k
        lateness.append(rk.lateness[-1])
        rk.done()
    assert lateness[:4] == pytest.approx([0.0035, 0.0025, 0.0015, 0.0005])
    assert lateness[4:] == pytest.approx([0.0, 0.0], abs=1e-9)
    assert rk.slips == 0 and rk.skipped == 0


def test_catch_up_slips_by_whole_quanta_past_the_burst_limit():
    rk, clock = keeper("catch_up", period=0.001, max_burst=10, slip_quantum_s=0.01)
    rk.wait()
    rk.done()
    clock.t += 0.0237                      # a 23.7 ms stall
    rk.wait()
    assert rk.slips == 1 and rk.slipped_s == pytest.approx(0.03)
    assert rk.lateness[-1] > 0.02          # the stall is in the lateness record
    # the grid moved by 30 ms: the phase against a 10 ms receiver is kept
    assert (rk.deadline(rk.k) - 100.0) % 0.01 == pytest.approx(0.001, abs=1e-9)


def test_align_joins_a_running_schedule():
    clock = FakeClock(100.0)
    rk = RateKeeper(0.01, 95.0, "skip", clock=clock, sleep=clock.sleep)
    rk.align()
    assert rk.wait() == 500 and rk.skipped == 0


def test_unknown_policy_is_refused():
    with pytest.raises(ValueError, match="overrun policy"):
        RateKeeper(0.01, 0.0, "hurry")


def test_stats_of_empty_and_of_a_series():
    assert stats([])["count"] == 0 and stats([])["p50_s"] is None
    s = stats(np.arange(101) * 1e-3)
    assert s["count"] == 101 and s["p50_s"] == pytest.approx(0.05) and s["max_s"] == pytest.approx(0.1)


def test_realtime_setup_falls_back_cleanly_without_permission(monkeypatch):
    def refuse(*_):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    monkeypatch.setattr(os, "sched_setaffinity", refuse)
    try:
        done = realtime_setup(cpu=0)
        assert done["sched_fifo"].startswith("not applied") and done["affinity"].startswith("not applied")
        assert not gc.isenabled()
    finally:
        realtime_release()
    assert gc.isenabled()


def test_arrival_time_uses_kernel_stamps_when_they_are_on_the_epoch_clock():
    offset = 1.7e9
    assert arrival_time(offset + 10.0, 10.5, offset) == pytest.approx(10.0)
    assert arrival_time(offset + 11.0, 10.5, offset) == 10.5        # from the future: not this clock
    assert arrival_time(3.0, 10.5, offset) == 10.5                  # a device clock
    assert arrival_time(None, 10.5, offset) == 10.5


@pytest.mark.parametrize("reader, together", [(RxQueue, False), (RxQueue, True), (DirectRx, True)])
def test_a_node_bus_drops_its_own_and_foreign_frames(udp_spec, reader, together):
    """Frame by frame or sent together in one datagram (send_frames), with a thread or read by the loop."""
    ecu_bus, _ = open_bus(udp_spec, node="ecu", can_filters=rx_filters("ECU"))
    tx, _ = open_bus(udp_spec, node="plant")
    rx = reader(ecu_bus)
    try:
        plant, ecu = Packer("PLANT"), Packer("ECU")
        frames = [plant.encode("ESC_Dynamics", {}), ecu.encode("ECU_BrakeCmd", {}), (0x7FF, bytes(8)),
                  plant.encode("PLANT_SimTime", {"SimTime": 1.0})]
        if together:
            tx.send_frames(frames)
            got = [rx.get(2.0)]
            time.sleep(0.2)                 # the thread has read the datagram: all of it is there to drain
            got += rx.drain()               # not cut short at the filtered frames between
        else:
            for fid, data in frames:
                tx.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))
            got = [rx.get(2.0) for _ in range(2)]
        ecu_bus.send(can.Message(arbitration_id=0x0A2, data=bytes(8), is_extended_id=False))   # its own
        assert [m.arbitration_id for _, m in got] == [0x0A1, 0x0A3]
        assert rx.get(0.3) is None
        assert 0 <= time.monotonic() - got[0][0] < 2.0          # stamped on the monotonic clock
    finally:
        rx.close()
        ecu_bus.shutdown()
        tx.shutdown()


@pytest.mark.parametrize("reader", [RxQueue, DirectRx])
def test_a_read_that_polls_first_still_waits_its_whole_timeout_and_returns_each_frame(udp_spec, reader):
    """`spin_s` changes how the reader waits (polling first, then sleeping), not what it returns or for how long."""
    rx_bus, _ = open_bus(udp_spec, node="ecu", can_filters=rx_filters("ECU"))
    tx, _ = open_bus(udp_spec, node="plant")
    rx = reader(rx_bus)
    try:
        start = time.monotonic()
        assert rx.get(0.3, spin_s=0.05) is None
        assert time.monotonic() - start >= 0.3                   # not given up when the poll ended
        plant = Packer("PLANT")
        fid, data = plant.encode("PLANT_SimTime", {"SimTime": 1.0})
        threading.Timer(0.02, lambda: tx.send(can.Message(arbitration_id=fid, data=data,
                                                          is_extended_id=False))).start()
        got = rx.get(5.0, spin_s=0.01)                           # arrives after the poll: the sleep takes it
        assert got is not None and got[1].arbitration_id == fid
        tx.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))
        got = rx.get(5.0, spin_s=1.0)                            # arrives during the poll
        assert got is not None and got[1].arbitration_id == fid
        assert time.monotonic() - got[0] < 1.0
    finally:
        rx.close()
        rx_bus.shutdown()
        tx.shutdown()


def test_a_budget_sums_each_part_over_a_cycle():
    from node.realtime import Budget
    b = Budget(("feed", "step"))
    b.add("feed", 1e-6)
    b.add("feed", 2e-6)
    b.add("step", 5e-6)
    b.close_cycle()
    b.add("step", 7e-6)
    b.close_cycle()
    s = b.summary()
    assert list(b.series["feed"]) == pytest.approx([3e-6, 0.0])
    assert list(b.series["step"]) == pytest.approx([5e-6, 7e-6])
    assert s["step"]["count"] == 2 and s["step"]["max_s"] == pytest.approx(7e-6)
