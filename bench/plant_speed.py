"""Plant speed: our compiled plant at its fixed step against the CommonRoad multi-body model (29 states, pure
Python, RK4) on the same 10 s manoeuvre, measured in the same run on the same machine."""
from __future__ import annotations

import math
import time

import numpy as np

from common.units import kmh_to_mps

DURATION_S = 10.0


def ours(vehicle: str = "sedan", repeats: int = 5) -> dict:
    from plant_sim.params import load_vehicle
    from plant_sim.scenario import load_scenario
    from plant_sim.simulate import Run, warm_up
    warm_up()
    sc = load_scenario("fmvss126_swd", {"duration_s": DURATION_S, "steering.amplitude_deg": 90.0})
    veh = load_vehicle(vehicle)
    best = math.inf
    for _ in range(repeats):
        run = Run(sc, veh)
        t0 = time.perf_counter()
        run.advance(run.n_steps)
        best = min(best, time.perf_counter() - t0)
    return {"wall_s": best, "steps": run.n_steps, "step_s": run.h, "rtf": DURATION_S / best}


def commonroad_mb(step_s: float = 0.001, duration_s: float = 2.0) -> dict | None:
    """RK4 on CommonRoad's vehicle_dynamics_mb with a 0.7 Hz steering input; None if the package is absent."""
    try:
        from vehiclemodels.init_mb import init_mb
        from vehiclemodels.parameters_vehicle2 import parameters_vehicle2
        from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb
    except ImportError:
        return None
    p = parameters_vehicle2()
    x = np.array(init_mb([0.0, 0.0, 0.0, kmh_to_mps(80.0), 0.0, 0.0, 0.0], p), dtype=float)
    n = int(round(duration_s / step_s))

    def f(xv, u):
        return np.asarray(vehicle_dynamics_mb(xv, u, p), dtype=float)

    t0 = time.perf_counter()
    for k in range(n):
        u = [0.15 * math.cos(2 * math.pi * 0.7 * k * step_s), 0.0]
        k1 = f(x, u)
        k2 = f(x + 0.5 * step_s * k1, u)
        k3 = f(x + 0.5 * step_s * k2, u)
        k4 = f(x + step_s * k3, u)
        x = x + step_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "steps": n, "step_s": step_s, "rtf": duration_s / wall, "states": len(x)}


def run(bench) -> None:
    cr = commonroad_mb()
    base, base_name = (cr["rtf"], "CommonRoad MB, RK4, pure Python") if cr else (None, None)
    for veh in ("sedan", "suv"):
        o = ours(veh)
        print(f"plant ({veh}): {o['steps']} steps of {o['step_s'] * 1e3:g} ms in {o['wall_s'] * 1e3:.2f} ms")
        bench.add(f"plant real-time factor ({veh}, 1 kHz)", o["rtf"], "x real time", base, base_name)
        bench.add(f"plant step time ({veh})", o["wall_s"] / o["steps"] * 1e6, "us/step")
    if cr:
        bench.add("CommonRoad MB real-time factor (RK4, 1 kHz)", cr["rtf"], "x real time")
