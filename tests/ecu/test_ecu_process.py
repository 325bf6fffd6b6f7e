"""`python -m ecu` in real time against a scripted plant on udp_loopback: the faults the bus brings (sensor frames
missing past their timeout, a CRC error, a counter jump) are counted, control stops and resumes, and the ECU ends
on the plant's last frame."""
from __future__ import annotations

import json
import signal
import math
import subprocess
import sys
import time

import can
import numpy as np

from node.realtime import RateKeeper
from node.transport import open_bus
from hil.calibrate import write_for
from hil_support import ROOT, WALL_CLOCK, read_csv_bools
from plant_sim.frames import PlantFrames
from plant_sim.params import load_vehicle
from plant_sim import layout as L

SPEED = 22.0               # m/s
YAW_RATE = 0.3             # rad/s with the handwheel straight: oversteer, so the ECU acts
GAP = (0.8, 1.3)           # s: the plant sends nothing
CRC_AT, JUMP_AT, END_AT = 1.5, 1.7, 2.0
DYNAMICS = 0x0A1


def reading() -> np.ndarray:
    r = np.zeros(L.N_SENSORS)
    r[L.S_WHEEL_SPEED:L.S_WHEEL_SPEED + 4] = SPEED
    r[L.S_YAW_RATE], r[L.S_LAT_ACCEL] = YAW_RATE, SPEED * YAW_RATE
    return r


def start_ecu(spec: str, out) -> subprocess.Popen:
    write_for(load_vehicle("sedan"), out / "ecu_vehicle.toml")
    argv = [sys.executable, "-m", "ecu", "--bus", spec, "--mode", "integrated", "--vehicle-model",
            str(out / "ecu_vehicle.toml"), "--clock", "realtime", "--phase", "0.001", "--out", str(out),
            "--wait-start", "--no-auth"]          # the scripted plant below has no key
    proc = subprocess.Popen(argv, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    for line in proc.stdout:
        if line.strip() == "READY":
            return proc
    raise AssertionError(f"the ECU ended before it was ready: {proc.wait(10)}")


def play_plant(bus: can.BusABC, t0: float, frames: PlantFrames) -> list[float]:
    """Sensor cycles every 10 ms with the scripted faults; the send times of the dynamics frames. `frames` is
    built before the start, as a plant's are before it is ready (its compiled packer loaded)."""
    sent = []
    rk = RateKeeper(0.01, t0, "catch_up")
    while True:
        k = rk.wait()
        t = round(k * 0.01, 3)
        if t >= END_AT:
            for frame in frames.end_frames(t):
                bus.send(msg(*frame))
            return sent
        if GAP[0] <= t < GAP[1]:
            continue                 # silent: no frame encoded, so the counters go on where they stopped
        for fid, data in frames.sensor_frames(reading(), t):
            if fid == DYNAMICS and t == CRC_AT:
                data = bytes([data[0] ^ 0x5A]) + data[1:]
            if fid == DYNAMICS and t == JUMP_AT:
                values = frames.values("ESC_Dynamics", reading(), t)
                fid, data = frames.packer.encode("ESC_Dynamics", values, counter=(data[1] & 0x0F) + 4)
            if fid == DYNAMICS:
                sent.append(time.monotonic() - t0)
            bus.send(msg(fid, data))


def msg(fid: int, data: bytes) -> can.Message:
    return can.Message(arbitration_id=fid, data=data, is_extended_id=False)


def against_plant(spec: str, out, play):
    """The ECU process started on `spec` with `play(bus, t0, frames, proc)` as its plant from t0 (the plant's frames
    built before the start, as a plant's are before it is ready), then its clean exit; what `play` returned."""
    proc = start_ecu(spec, out)
    bus, _ = open_bus(spec, node="plant")
    frames = PlantFrames()
    try:
        t0 = time.monotonic() + 0.2
        proc.stdin.write(f"START {t0!r}\n")
        proc.stdin.close()
        result = play(bus, t0, frames, proc)
        assert proc.wait(20) == 0
    finally:
        bus.shutdown()
        proc.kill()
    return result


@WALL_CLOCK
def test_ecu_process_counts_bus_faults_stops_control_and_resumes(udp_spec, tmp_path):
    sent = against_plant(udp_spec, tmp_path, lambda bus, t0, frames, _: play_plant(bus, t0, frames))
    status = json.loads((tmp_path / "ecu.json").read_text())
    assert status["exit"] == "plant finished"
    h = status["health"]
    stalls = int((np.diff(sent) > 0.09).sum()) - 1      # the scripted gap is one; others are the host's
    for name in ("ESC_WheelSpeeds", "ESC_Dynamics", "ESC_Driver", "PLANT_SimTime"):
        assert 1 <= h[f"{name}.timeouts"] <= 1 + stalls, (name, h)
    assert h["ESC_Dynamics.crc_errors"] == 1 and h["total.crc_errors"] == 1
    assert h["ESC_Dynamics.wrong_sequence"] == 1                  # the jump: ignored, then resynchronised on
    assert h["ESC_Dynamics.counter_jumps"] == 2                   # after the CRC error, and the jump
    assert h["total.counter_jumps"] == 2

    r = read_csv_bools(tmp_path / "ecu.csv")
    t = r["time_s"]
    command = np.abs(r["afs_cmd_rad"]) + sum(r[f"pressure_cmd_{w}_pa"] for w in ("fl", "fr", "rl", "rr")) / 1e7
    before = (t > 0.3) & (t < GAP[0])
    assert np.all(r["fault_timeout"][before] == 0) and np.any(command[before] > 0)      # controlling
    faulted = (t > GAP[0] + 0.15) & (t < GAP[1])
    assert faulted.sum() > 20 and np.all(r["fault_timeout"][faulted] == 1)
    assert np.all(np.diff(np.abs(r["afs_cmd_rad"][faulted])) <= 1e-12)                  # ramps down ...
    faded = faulted & (t > GAP[0] + 0.1 + 0.35)
    # ... to nothing (the window is 50 ms: a host stall there can leave one row of its five)
    assert faded.sum() >= 1 and np.all(command[faded] == 0)
    after = (t > GAP[1] + 0.1) & (t < END_AT)
    assert np.all(r["fault_timeout"][after] == 0) and np.any(command[after] > 0)        # resumed
    assert np.any(r["fault_e2e"][(t > CRC_AT - 0.001) & (t < CRC_AT + 0.03)] == 1)
    assert math.isclose(t[-1], END_AT, abs_tol=0.05)


def test_sample_is_complete_when_every_sensor_and_the_time_frame_are_new():
    from ecu.process import Sample
    s = Sample()
    assert not s.complete("ESC_WheelSpeeds", False) and not s.complete("ESC_Dynamics", False)
    assert s.complete("ESC_Driver", False)                        # no time frame seen yet: a real vehicle
    assert not s.complete("PLANT_SimTime", True)
    for name in ("ESC_WheelSpeeds", "ESC_Dynamics", "ESC_Driver"):
        assert not s.complete(name, True)
    assert s.complete("PLANT_SimTime", True)                      # the time frame closes the plant's cycle
    assert not s.complete(None, True)


def test_a_standby_ecu_without_a_harness_to_start_it_is_refused_in_one_line(udp_spec, tmp_path, capsys):
    from ecu.cli import main
    code = main(["--bus", udp_spec, "--vehicle-model", str(tmp_path / "v.toml"), "--standby"])
    assert code == 2
    assert capsys.readouterr().err.strip() == "error: --standby waits for a harness's start: it needs --wait-start"


STALL = (0.505, 0.72)      # s: the ECU is stopped (SIGSTOP) just after a sample, past the frames' timeout ...
QUIET = (0.51, 0.70)       # ... and the plant silent for most of it, then a sample before the ECU runs again


@WALL_CLOCK
def test_an_ecu_that_wakes_late_steps_in_time_order(udp_spec, tmp_path):
    """The event loop wakes past its deadline, and past the sensor frames' timeout, with a sample in its socket:
    what it owed at the deadline (a hold: the frames were still valid then) comes first, then the sample at its
    arrival, so ecu.csv stays in time order. Judged at its waking, the frames had timed out: the fault path's row
    would come after the sample it had not read yet."""
    def play(bus, t0, frames, proc):
        rk = RateKeeper(0.01, t0, "catch_up")
        while (t := round(rk.wait() * 0.01, 3)) < 1.0:
            if not QUIET[0] <= t < QUIET[1]:
                for fid, data in frames.sensor_frames(reading(), t):
                    bus.send(msg(fid, data))
            # stopped once the sample before the quiet is in, woken once the one after it is
            for at, sig, after in ((STALL[0], signal.SIGSTOP, QUIET[0] - 0.01), (STALL[1], signal.SIGCONT, QUIET[1])):
                if t == round(after, 3):
                    time.sleep(max(t0 + at - time.monotonic(), 0.0))
                    proc.send_signal(sig)
        for frame in frames.end_frames(1.0):
            bus.send(msg(*frame))

    against_plant(udp_spec, tmp_path, play)
    r = read_csv_bools(tmp_path / "ecu.csv")
    t = r["time_s"]
    assert np.all(np.diff(t) > 0), t[np.flatnonzero(np.diff(t) <= 0)[0] - 2:][:8]
    assert not np.any((t > STALL[0]) & (t < QUIET[1]))      # stopped: no step
    woke = (t >= QUIET[1]) & (t < QUIET[1] + 0.05)
    assert woke.any() and not r["fault_timeout"][woke][0]    # the sample found on waking
