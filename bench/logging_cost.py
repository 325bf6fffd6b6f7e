"""Logging cost: rerun's per-value `log` against our batched path, and what logging does to the loops' timing.

Per call: one `rr.log` per value (what naive logging of a plant step costs) against `PlantLog.add` / `EcuLog.add`
(one row into shared memory) and the writer process's own cost per row, which is off the loop.

Lateness: a 1 ms plant-like loop (a plant step, a sensor reading every 10 ms) and a 10 ms ECU-like loop (a core
step) run at the same time in two processes, as the real ones do, with absolute deadlines (node/deadline_loop.py
style), each with its recorder and writer process. Both alternate one-second windows without and with logging on
a shared schedule, so that off and on see the same machine (a virtual machine's stalls hit both alike); the
figures pool the windows of each kind.

    python -m bench.logging_cost            # the section on its own (also part of `make bench`)
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PAIRS, WINDOW_S, SETTLE_S = 14, 1.0, 0.3       # off/on window pairs, window length, uncounted start of each
START_S = 6.0                                   # for both loop processes to start and open their recorders
PLANT_PERIOD_S, ECU_PERIOD_S = 0.001, 0.01
TOLERANCE = 0.10


# --- per call -------------------------------------------------------------------------------------------------
def naive_per_value(path: Path, calls: int = 3000) -> float:
    """Seconds per `set_time` + `log(Scalars)`: one value, the way a loop would log without batching."""
    import rerun as rr
    rec = rr.RecordingStream("chassis_hil_bench", recording_id="naive")
    rec.save(str(path))
    t0 = time.perf_counter()
    for i in range(calls):
        rec.set_time("sim_time", duration=i * 1e-3)
        rec.log("plant/vehicle/yaw_rate", rr.Scalars(float(i)))
    dt = (time.perf_counter() - t0) / calls
    rec.flush()
    return dt


def batched_plant(out: Path, rows: int = 5000) -> tuple[float, float, int]:
    """Seconds per PlantLog.add on the loop, the writer's seconds per row, and the scalar series of a row."""
    from plant_sim.params import load_vehicle
    from plant_sim.rrlog_entities import TRUTH_SERIES
    from plant_sim.rrlog_plant import PlantLog
    from plant_sim.scenario import load_scenario
    from plant_sim.simulate import Run
    from rrlog import Target
    from rrlog.sink import Sink
    sc, veh = load_scenario("paper_sine", {"duration_s": 6.0}), load_vehicle("sedan")
    run = Run(sc, veh)
    run.advance(1000)
    log = PlantLog(Target.new(dir=out).recorder("plant"), veh, sc)
    t0 = time.perf_counter()
    for i in range(rows):
        log.add(i * 1e-3, run.x, run.y, run.u)
    loop = (time.perf_counter() - t0) / rows
    log.close()
    sink = Sink("chassis_hil_bench", "writer", "plant", path=out / "writer.rrd")
    sink.table("truth", "plant_sim.rrlog_entities:Truth", log.truth_params)
    block = np.tile(np.concatenate([run.x[:log.truth.width - len(run.y) - len(run.u)], run.y, run.u]), (200, 1))
    t0 = time.perf_counter()
    for k in range(10):
        sink.block("truth", np.arange(200) * 1e-3 + k * 0.2, np.full(200, time.time()), block)
    writer = (time.perf_counter() - t0) / 2000
    sink.close()
    return loop, writer, len(TRUTH_SERIES)


def batched_ecu(out: Path, rows: int = 5000) -> float:
    from ecu.rows import FIELDS
    from ecu.rrlog_ecu import EcuLog
    from rrlog import Target
    log = EcuLog(Target.new(dir=out).recorder("ecu"))
    row = dict.fromkeys(FIELDS, 0.0)
    t0 = time.perf_counter()
    for i in range(rows):
        log.add(i * 1e-2, row, lateness_s=1e-4, compute_s=1e-4)
    dt = (time.perf_counter() - t0) / rows
    log.close()
    return dt


# --- the loops ------------------------------------------------------------------------------------------------
def _wait_until(deadline: float) -> None:
    delay = deadline - time.perf_counter()
    if delay > 0:
        time.sleep(delay)


class _Schedule:
    """Windows alternating off and on from a shared start; the first SETTLE_S of each is not counted, so that
    the writer's draining of an 'on' window does not count against the 'off' window after it."""

    def __init__(self, t0: float):
        self.t0, self.end = t0, t0 + 2 * PAIRS * WINDOW_S

    def window(self, now: float) -> int | None:
        """The window a wake-up counts in (odd: logging on), or None in a window's settling time."""
        k, into = divmod(now - self.t0, WINDOW_S)
        return None if into < SETTLE_S else int(k)

    def logging(self, now: float) -> bool:
        return int((now - self.t0) // WINDOW_S) % 2 == 1


def _plant_loop(sched: _Schedule, log, lates: dict) -> None:
    from plant_sim.params import load_vehicle
    from plant_sim.scenario import load_scenario
    from plant_sim.sensors import SensorCluster
    from plant_sim.simulate import Run
    sc, veh = load_scenario("paper_sine", {"duration_s": 2 * PAIRS * WINDOW_S + 10.0}), load_vehicle("sedan")
    run = Run(sc, veh)
    sensors = SensorCluster.for_run(run)
    deadline, i = sched.t0, 0
    while deadline < sched.end:
        deadline += PLANT_PERIOD_S
        _wait_until(deadline)
        now = time.perf_counter()
        late = now - deadline
        reading = sensors.read(run.x, run.u, ECU_PERIOD_S, run.t) if i % 10 == 0 else None
        run.advance(1)
        if sched.logging(deadline):
            log.add(run.t, run.x, run.y, run.u, reading, lateness_s=late, compute_s=time.perf_counter() - now)
        k = sched.window(deadline)
        if k is not None:
            lates.setdefault(k, []).append(late)
        i += 1


def _ecu_loop(sched: _Schedule, log, lates: dict) -> None:
    from ecu.calibration import load_tuning
    from ecu.core import EcuCore
    from ecu.signals import Inputs
    from hil.calibrate import vehicle_model
    from plant_sim.params import load_vehicle
    core = EcuCore("integrated", vehicle_model(load_vehicle("sedan")), load_tuning("default"))
    deadline, i = sched.t0, 0
    while deadline < sched.end:
        deadline += ECU_PERIOD_S
        _wait_until(deadline)
        now = time.perf_counter()
        late = now - deadline
        t = i * ECU_PERIOD_S
        hw = 1.5 * math.sin(2 * math.pi * 0.5 * t)
        out = core.step(Inputs(t, (27.0, 27.0, 27.0, 27.0), 0.2 * hw, 2.7 * hw, 0.0, hw, 0.0, i % 16))
        if sched.logging(deadline):
            log.add(t, out, lateness_s=late, compute_s=time.perf_counter() - now)
            log.health(t, lambda: {"total.received": i, "total.timeouts": 0})
        k = sched.window(deadline)
        if k is not None:
            lates.setdefault(k, []).append(late)
        i += 1


def loop(kind: str, t0: float, out: str) -> dict:
    """One loop process, its recorder open throughout; it logs in the 'on' windows only."""
    from rrlog import Target
    target = Target.new(dir=out)
    if kind == "plant":
        from plant_sim.params import load_vehicle
        from plant_sim.rrlog_plant import PlantLog
        from plant_sim.scenario import load_scenario
        from plant_sim.simulate import warm_up
        warm_up()
        log, body = PlantLog(target.recorder("plant"), load_vehicle("sedan"), load_scenario("paper_sine")), _plant_loop
    else:
        from ecu.rrlog_ecu import EcuLog
        log, body = EcuLog(target.recorder("ecu")), _ecu_loop
    lates: dict[int, list] = {}
    body(_Schedule(t0), log, lates)
    log.close()
    return lates


def stats(late: np.ndarray) -> dict:
    p50, p90, p99 = np.percentile(late, [50, 90, 99])
    return {"p50_s": float(p50), "p90_s": float(p90), "p99_s": float(p99), "mean_s": float(np.mean(late)),
            "wakeups": int(late.size)}


def summary(windows: dict[int, list]) -> dict:
    """Pooled figures per mode, and per pair of windows (off, then on) the ratio of their p50 and p90: the
    median of those ratios is what a stall hitting one window cannot sway."""
    pairs = [(np.asarray(windows[k]), np.asarray(windows[k + 1])) for k in range(0, 2 * PAIRS, 2)
             if windows.get(k) and windows.get(k + 1)]
    out = {"off": stats(np.concatenate([a for a, _ in pairs])), "on": stats(np.concatenate([b for _, b in pairs]))}
    for q in (50, 90):
        out[f"pair_ratio_p{q}"] = float(np.median([np.percentile(b, q) / np.percentile(a, q) for a, b in pairs]))
    return out


def lateness(out: Path) -> dict:
    t0 = time.perf_counter() + START_S                 # both loops share one schedule of windows
    procs = {kind: subprocess.Popen([sys.executable, "-m", "bench.logging_cost", "loop", kind, repr(t0),
                                     str(out / kind)], stdout=subprocess.PIPE, text=True)
             for kind in ("plant", "ecu")}
    return {kind: summary({int(k): v for k, v in json.loads(p.communicate()[0]).items()})
            for kind, p in procs.items()}


# --- the section ----------------------------------------------------------------------------------------------
def run(bench) -> None:
    with tempfile.TemporaryDirectory(prefix="chassis-hil-bench-") as tmp:
        out = Path(tmp)
        naive = naive_per_value(out / "naive.rrd")
        plant_loop, plant_writer, n_series = batched_plant(out / "plant")
        ecu_loop = batched_ecu(out / "ecu")
        print(f"naive rr.log: {naive * 1e6:.1f} us per value, {naive * n_series * 1e6:.0f} us per plant sample"
              f" ({n_series} series); batched: {plant_loop * 1e6:.2f} us per plant sample on the loop"
              f" (+{plant_writer * 1e6:.0f} us in the writer process), {ecu_loop * 1e6:.2f} us per ECU cycle")
        bench.add("rerun log, naive per value (rr.log)", naive * 1e6, "us/call")
        bench.add(f"rerun log, naive per plant sample ({n_series} values)", naive * n_series * 1e6, "us/sample")
        bench.add("rerun log, batched per plant sample (loop)", plant_loop * 1e6, "us/sample",
                  naive * n_series * 1e6, "naive per plant sample")
        bench.add("rerun log, batched per plant sample (writer process)", plant_writer * 1e6, "us/sample")
        bench.add("rerun log, batched per ECU cycle (loop)", ecu_loop * 1e6, "us/cycle")
        late = lateness(out)
    for kind, label in (("plant", "plant loop (1 ms)"), ("ecu", "ECU loop (10 ms)")):
        off, on = late[kind]["off"], late[kind]["on"]
        for q in ("p50", "p90", "p99", "mean"):
            bench.add(f"{label} lateness {q}, logging on", on[f"{q}_s"] * 1e6, "us", off[f"{q}_s"] * 1e6,
                      "logging off, same run")
        for q in ("p50", "p90"):
            r = late[kind][f"pair_ratio_{q}"]
            bench.add(f"{label} lateness {q} on/off, median of {PAIRS} window pairs", r, "ratio",
                      note="within 10 %" if r <= 1 + TOLERANCE else "beyond 10 %")
        print(f"{label}: lateness off/on p50 {off['p50_s'] * 1e6:.0f}/{on['p50_s'] * 1e6:.0f} us,"
              f" p90 {off['p90_s'] * 1e6:.0f}/{on['p90_s'] * 1e6:.0f} us,"
              f" p99 {off['p99_s'] * 1e6:.0f}/{on['p99_s'] * 1e6:.0f} us ({off['wakeups']} wake-ups each);"
              f" on/off per window pair (median): p50 {late[kind]['pair_ratio_p50']:.3f},"
              f" p90 {late[kind]['pair_ratio_p90']:.3f}")


def main(argv: list[str]) -> int:
    if argv[:1] == ["loop"]:
        print(json.dumps(loop(argv[1], float(argv[2]), argv[3])))
        return 0
    from .record import BenchFile
    bench = BenchFile()                     # printed only; `make bench` writes bench.json
    run(bench)
    print(bench.table())
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
