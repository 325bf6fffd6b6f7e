"""ECU compute per cycle by mode: the core's step (estimation, the mode, the lower layers, ABS) timed alone, on the
same recorded closed loop for every mode (in-process, so the bus and the plant do not enter), and in real-time
HIL runs of two processes on the default bus, `allocation` against `integrated` in the same session, alternated.
And the same steps replayed on the recorded inputs back to back and each after an idle ECU period, as a real-time
ECU steps: the ratio is what a step costs once the machine has run other work since the last one (its caches)."""
from __future__ import annotations

import time

import numpy as np

from hil import inproc
from hil.runner import resolve
from hil.calibrate import vehicle_model

from .hil_timing import OUT, add_figure, hil

MODES = ("none", "parallel", "integrated", "allocation")
SCENARIO, SETS = "fmvss126_swd", {"steering.amplitude_deg": 220.0}
REPEATS = 5
US = 1e6


class TimedCore(inproc.EcuCore):
    """The core, each step timed with perf_counter, its inputs kept."""
    times: list[float] = []
    inputs: list = []

    def step(self, inp):
        TimedCore.inputs.append(inp)
        t0 = time.perf_counter()
        out = super().step(inp)
        TimedCore.times.append(time.perf_counter() - t0)
        return out


def step_times(mode: str) -> np.ndarray:
    setup = resolve(SCENARIO, "sedan", mode, sets=SETS)
    vm = vehicle_model(setup.vehicle)
    real, inproc.EcuCore = inproc.EcuCore, TimedCore
    try:
        TimedCore.times, TimedCore.inputs = [], []
        inproc.run_inproc(setup.scenario, setup.vehicle, mode, vm, setup.tuning)
        return np.array(TimedCore.times)
    finally:
        inproc.EcuCore = real


def replayed(setup, inputs: list, idle_s: float) -> np.ndarray:
    """Steps on recorded inputs, on a new core, each after `idle_s` of sleep."""
    core = inproc.EcuCore(setup.mode, vehicle_model(setup.vehicle), setup.tuning)
    out = []
    for inp in inputs:
        if idle_s:
            time.sleep(idle_s)
        t0 = time.perf_counter()
        core.step(inp)
        out.append(time.perf_counter() - t0)
    return np.array(out)


def idle_cost(bench) -> None:
    setup = resolve(SCENARIO, "sedan", "allocation", sets=SETS)
    step_times("allocation")                        # records the closed loop's inputs once
    inputs, period = list(TimedCore.inputs), setup.tuning.period_s
    hot, idle = replayed(setup, inputs, 0.0), replayed(setup, inputs, period)
    for q in (50, 99):
        bench.add(f"ECU step, allocation, each after {period * 1e3:g} ms idle, p{q}",
                  float(np.percentile(idle, q)) * US, "us", float(np.percentile(hot, q)) * US,
                  f"back to back, same inputs, p{q}")


def run(bench) -> None:
    samples = {m: [] for m in MODES}
    for _ in range(REPEATS):                        # interleaved, so a noisy spell hits every mode alike
        for m in MODES:
            samples[m].append(step_times(m))
    # each repeat's percentile, then the median over the repeats: one noisy spell does not make a mode's p99
    stats = {m: {q: float(np.median([np.percentile(x, p) for x in s])) for q, p in (("p50", 50), ("p99", 99))}
             for m, s in samples.items()}
    for m in MODES:
        for q in ("p50", "p99"):
            base = stats["integrated"][q] if m != "integrated" else None
            bench.add(f"ECU step, {m}, {q}", stats[m][q] * US, "us", base and base * US,
                      f"integrated {q}" if base else None)
    idle_cost(bench)
    rt = {}
    for k in range(2):
        for m in ("integrated", "allocation"):
            t = hil("realtime", OUT / f"compute_{m}_{k}", "--rt", "--no-baselines", "--mode", m)
            rt.setdefault(m, []).append(t["figures"]["ecu_compute"])
    for q in ("p50", "p99"):
        a = float(np.median([f[f"{q}_s"] for f in rt["allocation"]]))
        i = float(np.median([f[f"{q}_s"] for f in rt["integrated"]]))
        bench.add(f"HIL ECU compute, allocation, {q}", a * 1e3, "ms", i * 1e3, f"integrated {q}, same session")
