"""One run of a campaign, as a worker runs it: a case in one mode, in-process, its report flattened into a row.

Whatever happens is a row: a run that raises or passes its time limit gets its error, never a lost campaign. The
row holds only what the physics and the control decide (so it is the same whatever ran it); wall-clock figures go
to the timing record beside it.
"""
from __future__ import annotations

import gc
import json
import math
import os
import socket
import time
from pathlib import Path

from hil import standards
from hil.runner import resolve, run_one
from plant_sim.derived import derive
from plant_sim.scenario import handwheel_amplitude
from plant_sim.simulate import warm_up

from .spec import Case


def run_id(case: Case, mode: str) -> str:
    return f"{case.id}-{mode}"


def settings_row(case: Case, mode: str) -> dict:
    return {"id": run_id(case, mode), "case_id": case.id, "family": case.family, "scenario": case.scenario,
            "vehicle": case.vehicle, "variant": case.variant, "mode": mode,
            "sets": json.dumps(dict(case.sets), sort_keys=True), "fmvss_a_deg": case.a_deg}


def flatten(rep: dict) -> dict:
    """A report as columns: the general KPIs by name, each standard's metrics as `standard.metric`."""
    out = dict(rep["kpi"] or {})
    for s in standards.STANDARDS.values():
        if s.key in rep:
            m = rep[s.key]
            if m is None:
                out[f"{s.key}.error"] = rep.get(f"{s.key}_error")
                continue
            for k, v in m.items():
                out[f"{s.key}.{k}"] = json.dumps(v) if isinstance(v, (list, dict)) else v
    v = standards.verdict(rep)
    out["verdict"] = {True: "pass", False: "FAIL", None: "n/e"}[v] if any(
        s.key in rep for s in standards.STANDARDS.values() if s.cells) else ""
    out["rolled_over_s"] = rep["rollover"]["time_s"]
    flags = rep.get("sensor_flags") or {}
    out["sensor_flag_s"] = flags.get("flagged_s")
    out["sensors_flagged"] = " ".join(flags.get("sensors", []))
    out["false_alarm"] = flags.get("false_alarm")
    return out


def run_task(task: dict) -> dict:
    """{'case', 'mode', 'time_limit_s'[, 'keep']} -> {'row', 'timing'}; never raises. With 'keep' (a directory) the
    run's files go to keep/CASE/MODE."""
    case, mode = task["case"], task["mode"]
    row = settings_row(case, mode)
    start = time.monotonic()
    run_s = math.nan
    try:
        setup = resolve(case.scenario_path, case.vehicle, mode, case.tuning, dict(case.sets))
        sc = setup.scenario
        row.update({"friction": sc.road.mu, "friction_low": min([sc.road.mu, *(p.mu for p in sc.road.patches)]),
                    "entry_speed_kmh": sc.speed.initial_kmh,
                    "amplitude_deg": abs(math.degrees(handwheel_amplitude(sc, setup.vehicle, derive(setup.vehicle))))})
        t0 = time.monotonic()
        out = Path(task["keep"]) / case.id / mode if task.get("keep") else None
        rep = run_one(setup, out, a_deg=case.a_deg, deadline=start + task["time_limit_s"]).report
        run_s = time.monotonic() - t0
        row.update(flatten(rep))
        row["error"] = ""
    except Exception as error:          # a crash or the time limit: a row with its error
        row["error"] = f"{type(error).__name__}: {error}"
    return {"row": row, "timing": timing(row["id"], start, run_s)}


def crashed(task: dict, message: str) -> dict:
    """The row of a run whose worker died under it."""
    row = {**settings_row(task["case"], task["mode"]), "error": f"worker died: {message}"}
    return {"row": row, "timing": timing(row["id"], time.monotonic(), math.nan)}


def timing(rid: str, start: float, run_s: float) -> dict:
    return {"id": rid, "wall_s": time.monotonic() - start, "run_s": run_s,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def warm() -> None:
    """A worker's start: the compiled kernels loaded before its first run, and everything loaded so far (modules,
    an engine's own machinery) moved out of the garbage collector's way, so that the collections a run triggers
    scan only what the runs allocate."""
    warm_up()
    gc.collect()
    gc.freeze()
