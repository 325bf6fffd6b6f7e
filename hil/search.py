"""The highest ISO 3888-2 entry speed that passes (no cone hit), per mode.

Passing is not monotonic in speed (a faster run can thread a gate that a slower one clips), so the search scans
a 1 km/h grid over the whole range and reports the highest passing speed and every speed that passed."""
from __future__ import annotations

from .batch import run_batch
from .runner import resolve


def scan(vehicle: str, modes: list[str], lo: float = 40.0, hi: float = 90.0, tuning: str = "default",
         sets: dict | None = None, workers: int | None = None) -> dict[str, dict]:
    """Per mode: the highest passing speed and every speed that passed, all modes' runs in one batch."""
    sets = sets or {}
    speeds = [float(k) for k in range(int(lo), int(hi) + 1)]
    setups = [resolve("iso3888_2", vehicle, m, tuning, {**sets, "speed.initial_kmh": v}) for m in modes
              for v in speeds]
    results = run_batch(setups, workers=workers, what="lane changes")
    out = {}
    for k, m in enumerate(modes):
        mine = results[k * len(speeds):(k + 1) * len(speeds)]
        passed = [v for v, r in zip(speeds, mine) if passed_course(r["report"])]
        out[m] = {"max_pass_kmh": max(passed) if passed else None, "passed_kmh": passed, "range_kmh": [lo, hi]}
    return out


def passed_course(report: dict) -> bool:
    """A run that never got through the course has no metrics (None): it did not pass."""
    m = report["iso3888_2"]
    return bool(m and m["pass"])
