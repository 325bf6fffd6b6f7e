"""HIL timing: the plant and the ECU as two processes on the default bus (`--bus auto`), one real-time run of the
sine with dwell and one lock-step run, each figure with its ratio to the baseline measured in the same run on the
same machine (a bare deadline loop at the same period, a bare python-can ping-pong on the same transport)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

OUT = Path("runs") / "bench_hil"
DURATION_S = 4.0
MS = 1e3


def hil(clock: str, out: Path, *extra: str) -> dict:
    argv = [sys.executable, "-m", "hil", "run", "--bus", "auto", "--clock", clock, "--scenario", "fmvss126_swd",
            "--set", f"duration_s={DURATION_S}", "--out", str(out), *extra]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"hil run ({clock}) failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    print(done.stdout[done.stdout.find("figure (ms)"):] if "figure (ms)" in done.stdout else done.stdout[-2000:])
    return json.loads((out / "timing.json").read_text())


def add_figure(bench, label: str, fig: dict, baselines: dict, base_name: str | None) -> None:
    base = baselines.get(base_name) if base_name else None
    for q in ("p50", "p99"):
        value = fig[f"{q}_s"]
        if value is None:
            continue
        b = base and base.get(f"{q}_s")
        bench.add(f"{label} {q}", value * MS, "ms", b * MS if b else None, f"{base_name} {q}" if b else None)


def budget(bench, out: Path, label: str) -> None:
    """Where the time goes, us per part (p50): the ECU's cycle and the plant's sensor step (node status files)."""
    for node, name in (("ecu", "ECU cycle"), ("plant", "plant sensor step")):
        parts = json.loads((out / f"{node}.json").read_text())["timing"].get("budget", {})
        for part, st in parts.items():
            if st["p50_s"] is not None:
                bench.add(f"{label} budget: {name}, {part} p50", st["p50_s"] * 1e6, "us")


def run(bench) -> None:
    for loop in ("event", "phase"):                 # the ECU's two real-time loops, side by side
        rt = hil("realtime", OUT / f"realtime-{loop}", "--rt", "--ecu-loop", loop)
        b = rt["baselines"]
        f = rt["figures"]
        tag = f"HIL ({loop})"
        add_figure(bench, f"{tag} ECU cycle lateness", f["ecu_lateness"], b,
                   "deadline_loop_10ms" if loop == "phase" else None)
        add_figure(bench, f"{tag} ECU compute per cycle", f["ecu_compute"], b, None)
        add_figure(bench, f"{tag} plant step lateness (1 ms)", f["plant_step_lateness"], b, "deadline_loop_1ms")
        add_figure(bench, f"{tag} plant sensor step", f["plant_sensor_step"], b, None)
        add_figure(bench, f"{tag} end-to-end, real time", f["end_to_end"], b, "pingpong")
        c = rt["counters"]
        bench.add(f"{tag} ECU overruns", c["ecu"]["overruns"], f"of {c['ecu']['cycles']} cycles")
        bench.add(f"{tag} plant slips", c["plant"]["slips"], f"({c['plant']['slipped_s'] * MS:.0f} ms)")
        budget(bench, OUT / f"realtime-{loop}", tag)
    for name in ("ESC_Dynamics", "ECU_BrakeCmd"):
        m = rt["messages"][name]
        bench.add(f"HIL {name} period, mean", m["mean_period_s"] * MS, "ms", m["cycle_time_s"] * MS,
                  "DBC cycle time")
    load = rt["bus_load"]
    bench.add("HIL bus load, observed", load["observed"] * 100, "%", load["dbc_worst_case"] * 100,
              "DBC, worst-case stuffing")
    ls = hil("lockstep", OUT / "lockstep", "--no-baselines")
    add_figure(bench, "HIL end-to-end, lock-step", ls["figures"]["end_to_end"], b, "pingpong")
