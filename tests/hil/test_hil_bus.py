"""The plant and the ECU as two processes on udp_loopback, run by `python -m hil run`: lock-step equals the
in-process loop exactly, real time stays within 10 % of it, the timing figures are sane, and process faults (a
killed, restarted or hung ECU, a killed plant, a stopped harness) end with complete files and the health counters
the fault explains."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from hil_support import ROOT, WALL_CLOCK, assert_health, ecu_rows, hil_run, inproc, load, stalls, truth, wire_free
from rrlog.readback import rows as rrd_rows
from rrlog.readback import stores

pytestmark = WALL_CLOCK
KPI_TOLERANCE = 0.10
TIMEOUT_S = 0.1          # 10 cycles of 10 ms (DBC E2ETimeoutCycles)
PLANT_ID, ECU_ID = 0x0A1, 0x120      # ESC_Dynamics and ECU_BrakeCmd: one frame per cycle of each process


def test_lockstep_over_udp_equals_inproc(udp_spec, tmp_path):
    ref = inproc(tmp_path / "inproc", 4.0)
    code, log = hil_run(tmp_path / "bus", udp_spec, "lockstep", 4.0, "--no-baselines")
    assert code == 0, log
    rep, tim = load(tmp_path / "bus")
    assert rep["outcome"] == "completed"
    assert wire_free(rep) == wire_free(ref)
    for name in ("truth.csv", "ecu.csv"):
        assert (tmp_path / "bus" / name).read_bytes() == (tmp_path / "inproc" / name).read_bytes(), name
    assert rep["health"]["plant"] == ref["health"]["plant"] and rep["health"]["ecu"] == ref["health"]["ecu"]
    assert_health(rep, plant={"overruns": 0, "slips": 0}, ecu={"overruns": 0, "skipped": 0})
    assert tim["counters"]["plant"]["missed_periods"] == 0
    assert tim["figures"]["end_to_end"]["count"] == 400
    # both processes and the harness log into one recording, one sample per plant row and per ECU cycle
    out = tmp_path / "bus"
    recordings = {s for p in ("plant", "ecu", "hil") for s in stores(out / f"{p}.rrd") if s[0] == "recording"}
    assert len(recordings) == 1
    plant, ecu = rrd_rows(out / "plant.rrd"), rrd_rows(out / "ecu.rrd")
    assert plant["/plant/vehicle/yaw_rate"] == truth(out)["time_s"].size == 400
    assert ecu["/ecu/commands/afs"] == ecu_rows(out)["time_s"].size == 400
    assert plant["/plant/timing/lateness"] == 0 and ecu["/ecu/timing/compute"] == 400    # lock-step: no deadlines


def test_bus_log_is_candump_for_cantools_and_can_player(udp_spec, tmp_path):
    code, log = hil_run(tmp_path, udp_spec, "lockstep", 0.3, "--no-baselines")
    assert code == 0, log
    assert_health(load(tmp_path)[0], plant={"overruns": 0}, ecu={"overruns": 0})
    text = (tmp_path / "bus.log").read_text()
    lines = text.splitlines()
    # sensor sets with their authenticator, the last time frame with its own, commands with theirs, status
    assert len(lines) == 30 * 5 + 2 + 30 * 3 + 15
    decoded = subprocess.run([sys.executable, "-m", "cantools", "decode", "dbc/chassis.dbc"], input=text,
                             cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert decoded.returncode == 0, decoded.stderr
    for name in ("ESC_WheelSpeeds(", "ESC_Dynamics(", "PLANT_SimTime(", "ECU_BrakeCmd(", "ECU_Status("):
        assert decoded.stdout.count(name) >= 15, name
    assert "Unknown frame" not in decoded.stdout
    played = subprocess.run([sys.executable, "-m", "can.player", "-i", "virtual", "-c", "replay",
                             "--ignore-timestamps", "-v", str(tmp_path / "bus.log")],
                            cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert played.returncode == 0, played.stderr
    assert sum(" 0a1 " in line for line in played.stdout.splitlines()) == 30


@pytest.mark.parametrize("loop", ["event", "phase"])
def test_realtime_over_udp_within_10_percent_of_inproc(udp_spec, tmp_path, loop):
    ref = inproc(tmp_path / "inproc", 4.0)
    code, log = hil_run(tmp_path / "bus", udp_spec, "realtime", 4.0, "--rt", "--ecu-loop", loop)
    assert code == 0, log
    rep, tim = load(tmp_path / "bus")
    assert rep["outcome"] == "completed"
    for key, want in ref["kpi"].items():
        got = rep["kpi"][key]
        if isinstance(want, bool):
            assert got == want, key
        else:
            assert abs(got - want) <= KPI_TOLERANCE * abs(want) + 1e-6, (key, got, want, log)
    # a process the host stalls past the timeout is a real timeout to its receivers: allowed per gap on the bus
    p, e = stalls(tmp_path / "bus", PLANT_ID), stalls(tmp_path / "bus", ECU_ID)
    assert_health(rep, plant={"rx_timeouts": (0, 4 * e)}, ecu={"rx_timeouts": (0, 5 * p)},
                  observer={"rx_timeouts": (0, 5 * p + 4 * e)})
    check_timing(tim)
    assert "figure (ms)" in log and "bus load at 500 kbit/s" in log
    ecu_status = json.loads((tmp_path / "bus" / "ecu.json").read_text())
    assert ecu_status["timing"]["policy"] == ("event" if loop == "event" else "skip")
    # the recording holds every plant step's and every ECU cycle's timing next to the 100 Hz samples
    out = tmp_path / "bus"
    plant, ecu = rrd_rows(out / "plant.rrd"), rrd_rows(out / "ecu.rrd")
    assert plant["/plant/vehicle/yaw_rate"] == truth(out)["time_s"].size == 400
    assert plant["/plant/timing/lateness"] == tim["counters"]["plant"]["cycles"]
    assert tim["counters"]["ecu"]["cycles"] - 1 <= ecu["/ecu/timing/lateness"] <= tim["counters"]["ecu"]["cycles"]
    # (the cycle that learns the plant has finished ends without its compute time)
    assert ecu["/ecu/commands/afs"] == ecu_rows(out)["time_s"].size


def check_timing(tim: dict) -> None:
    """Statistics with generous bounds: medians, means, drift, losses; never maxima."""
    f = tim["figures"]
    assert f["ecu_lateness"]["p50_s"] < 0.002
    assert f["ecu_compute"]["p50_s"] < 0.005
    assert f["plant_step_lateness"]["p50_s"] < 0.001
    assert f["plant_sensor_step"]["p50_s"] < 0.005 and f["plant_sensor_step"]["count"] >= 399
    assert f["end_to_end"]["p50_s"] < 0.004                  # the ECU's 1 ms phase, its compute, the wire
    assert f["end_to_end"]["count"] > 300
    c = tim["counters"]
    assert c["ecu"]["overruns"] < 0.05 * c["ecu"]["cycles"]
    # no drift: the plant ends behind the wall clock by its counted slips, and its frames come at the DBC cycle
    # time but for those slips
    assert abs(c["plant_lag_s"] - c["plant"]["slipped_s"]) < 0.05
    for name in ("ESC_WheelSpeeds", "ESC_Dynamics", "ESC_Driver"):
        m = tim["messages"][name]
        assert m["frames"] == 400 and m["frames_lost"] == 0
        assert abs(m["mean_period_s"] * 399 - c["plant"]["slipped_s"] - 3.99) < 0.05, (name, m, c)
    for name in ("ECU_BrakeCmd", "ECU_AfsCmd"):
        m = tim["messages"][name]
        assert m["frames_lost"] == 0 and abs(m["mean_period_s"] - 0.01) < 0.002, (name, m)
    bus = tim["bus_load"]
    assert 0.2 < bus["dbc_worst_case"] < 0.25                 # 22.95 %, the authenticators included
    assert 0.5 * bus["dbc_worst_case"] < bus["observed"] < bus["dbc_worst_case"]
    for name in ("deadline_loop_10ms", "deadline_loop_1ms", "pingpong"):
        assert tim["baselines"][name]["p50_s"] > 0, name
    for name in ("ecu_lateness", "plant_step_lateness", "end_to_end"):
        assert np.isfinite(f[name]["ratio"]["p50_s"]), name


# steering that keeps the controller busy from 1 s to 7 s: the ECU is missed between the kill and the restart
RESTART_SCENARIO = "paper_sine"
KILL_S, RESTART_S = 1.3, 2.0
TAKE_OVER_S = 1.0           # the standby's first commands after the restart: a sample, the harness's poll, stalls


def test_killed_ecu_plant_goes_on_under_the_driver_then_a_restart_resumes_control(udp_spec, tmp_path):
    inproc(tmp_path / "inproc", 8.0, RESTART_SCENARIO)
    code, log = hil_run(tmp_path / "bus", udp_spec, "realtime", 8.0, "--no-baselines", "--inject",
                        f"kill:ecu@{KILL_S}", "--inject", f"restart:ecu@{RESTART_S}", scenario=RESTART_SCENARIO)
    assert code == 0, log
    out = tmp_path / "bus"
    rep, _ = load(out)
    assert rep["outcome"] == "completed"
    first, second = rep["processes"]["ecu"]
    assert first["exit_code"] == -signal.SIGKILL and "kill injected" in first["how"]
    assert second["exit_code"] == 0
    c, ref, rows = truth(out), truth(tmp_path / "inproc"), ecu_rows(out)
    assert c["time_s"].size == 800                          # the plant's files are complete
    t = c["time_s"]
    requests = [c["afs_request_rad"]] + [c[f"brake_request_{w}_pa"] for w in ("fl", "fr", "rl", "rr")]
    active = np.any([r != 0.0 for r in requests], axis=0)
    fallback = KILL_S + TIMEOUT_S + 0.05
    back = t[(t > fallback) & active][0]                    # plant time at which commands came back
    dead = (t > fallback) & (t < back)
    # requests released while the ECU was gone; the standby ECU takes over at the restart, not seconds later
    assert RESTART_S < back < RESTART_S + TAKE_OVER_S and dead.sum() >= 40, (back, log)
    assert np.any(ref["afs_request_rad"][dead] != 0.0)      # ... where the ECU would have been steering
    assert np.any(np.diff(c["handwheel_rad"][dead]) != 0)   # the driver steers on
    assert np.any(c["afs_request_rad"][t > back] != 0.0)    # control resumed
    assert rows["time_s"][-1] > 7.5 and not rows["fault_timeout"][-1]
    assert np.all(np.diff(rows["time_s"]) > 0)              # in time order: the restarted ECU's after the killed one's
    # the killed ECU's recording still reads, up to the kill; the restarted one has its own file
    killed, restarted = rrd_rows(out / "ecu.rrd"), rrd_rows(out / "ecu_2.rrd")
    assert 100 <= killed["/ecu/commands/afs"] <= 140 and restarted["/ecu/commands/afs"] > 50
    # exactly ecu.csv's rows: its writer writes both from the same rows, the killed one's to the end
    assert rows["time_s"].size == killed["/ecu/commands/afs"] + restarted["/ecu/commands/afs"]
    assert len({s for p in ("plant", "ecu", "ecu_2", "hil") for s in stores(out / f"{p}.rrd")
                if s[0] == "recording"}) == 1
    plant = rep["health"]["plant"]
    assert all(plant[f"{m}.timeouts"] == 1 for m in ("ECU_BrakeCmd", "ECU_AfsCmd", "ECU_Auth", "ECU_Status"))
    # the new ECU's counters start again: at most one jump per message, resynchronised on
    p, e = stalls(out, PLANT_ID), stalls(out, ECU_ID)      # e counts the kill's gap too
    jumps = {"counter_jumps": (0, 4), "frames_lost": (0, 4 * 15), "wrong_sequence": (0, 4)}   # 4 messages
    assert_health(rep, plant={"rx_timeouts": (4, 4 * e), **jumps}, ecu={"rx_timeouts": (0, 5 * p)},
                  observer={"rx_timeouts": (4, 5 * p + 4 * e), **jumps})


def test_killed_plant_ecu_reports_the_timeout_and_exits_cleanly(udp_spec, tmp_path):
    # the restart asked for is never reached (plant time stops at the kill): its standby ECU is stopped too
    code, log = hil_run(tmp_path, udp_spec, "realtime", 3.0, "--no-baselines", "--inject", "kill:plant@1.0",
                        "--inject", "restart:ecu@2.0")
    assert code == 0, log
    rep, _ = load(tmp_path)
    assert rep["outcome"].startswith("plant ended early") and "kill injected" in rep["processes"]["plant"]["how"]
    assert "ecu#2 stood by and was never started: the run ended before its restart" in rep["processes"]["events"]
    assert rep["processes"]["injected"] == ["kill:plant@1"] and len(rep["processes"]["ecu"]) == 1
    assert json.loads((tmp_path / "ecu_2.json").read_text())["exit"].startswith("stopped before start")
    ecu = rep["processes"]["ecu"][0]
    assert ecu["exit_code"] == 0
    status = json.loads((tmp_path / "ecu.json").read_text())
    assert status["exit"] == "stopped (SIGTERM)" and status["faults_at_exit"]["timeout"]
    p, e = stalls(tmp_path, PLANT_ID), stalls(tmp_path, ECU_ID)
    for m in ("ESC_WheelSpeeds", "ESC_Dynamics", "ESC_Driver", "PLANT_SimTime", "PLANT_Auth"):   # once + stalls
        assert 1 <= status["health"][f"{m}.timeouts"] <= 1 + p, (m, status["health"])
    rows = ecu_rows(tmp_path)
    assert rows["fault_timeout"][-1] and rows["afs_cmd_rad"][-1] == 0.0
    c = truth(tmp_path)                                       # rebuilt from the plant's journal
    assert 90 <= c["time_s"].size <= 130 and np.all(np.isfinite(c["speed_mps"]))
    assert rep["kpi"] is not None
    assert rep["fmvss126"] is None and "before COS" in rep["fmvss126_error"]     # cut short at 1 s
    assert not (tmp_path / "plant.json").exists()
    assert_health(rep, absent=("plant",), ecu={"rx_timeouts": (5, 5 + 5 * p)},
                  observer={"rx_timeouts": (0, 5 + 5 * p + 4 * e)})


def test_hung_ecu_is_killed_and_the_driver_brakes_alone(udp_spec, tmp_path):
    code, log = hil_run(tmp_path, udp_spec, "realtime", 3.0, "--no-baselines", "--inject", "stop:ecu@0.8",
                        "--hang-timeout", "0.5", "--set", "brake.start_s=1.5", "--set", "speed.release_s=1.5",
                        scenario="brake_in_turn")
    assert code == 0, log
    rep, _ = load(tmp_path)
    assert rep["outcome"] == "completed"
    assert rep["processes"]["ecu"][0]["how"].startswith("hung")
    c = truth(tmp_path)
    t = c["time_s"]
    late = t > 0.8 + TIMEOUT_S + 0.05
    assert np.all(c["afs_request_rad"][late] == 0.0)
    braking = t > 2.2
    assert np.all(c["pedal_pressure_pa"][braking] > 20e5)
    for w in ("fl", "fr", "rl", "rr"):                       # the driver's pedal brakes without the ESP
        assert np.all(c[f"brake_request_{w}_pa"][late] == 0.0)
        assert np.all(c[f"brake_pressure_{w}_pa"][braking] > 0.8 * c["pedal_pressure_pa"][braking])
    p, e = stalls(tmp_path, PLANT_ID), stalls(tmp_path, ECU_ID)
    assert_health(rep, absent=("ecu",), plant={"rx_timeouts": (4, 4 + 4 * e)},
                  observer={"rx_timeouts": (4, 4 + 5 * p + 4 * e)})


def test_sigterm_on_the_harness_stops_both_and_leaves_complete_files(udp_spec, tmp_path):
    argv = [sys.executable, "-m", "hil", "run", "--bus", udp_spec, "--clock", "realtime", "--scenario",
            "fmvss126_swd", "--set", "duration_s=4", "--out", str(tmp_path), "--no-baselines"]
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in proc.stdout:
            if line.startswith("[hil] started"):
                break
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 143, out
    rep, tim = load(tmp_path)
    assert rep["outcome"] == "interrupted (SIGTERM)"
    for p in [rep["processes"]["plant"], *rep["processes"]["ecu"]]:
        assert p["exit_code"] == 0, p
        with pytest.raises(ProcessLookupError):
            os.kill(p["pid"], 0)
    plant = json.loads((tmp_path / "plant.json").read_text())
    assert plant["exit"] == "stopped (SIGTERM)"
    c = truth(tmp_path)
    assert 50 < c["time_s"].size < 400 and c["time_s"].size == plant["rows"]
    assert ecu_rows(tmp_path)["time_s"].size > 50
    assert (tmp_path / "bus.log").stat().st_size > 0 and tim["messages"]["ESC_Dynamics"]["frames"] > 50
    p, e = stalls(tmp_path, PLANT_ID), stalls(tmp_path, ECU_ID)
    assert_health(rep, plant={"rx_timeouts": (0, 4 * e)}, ecu={"rx_timeouts": (0, 5 * p)},
                  observer={"rx_timeouts": (0, 5 * p + 4 * e)})
