"""Shared by the HIL-over-a-bus tests: run the harness's command line, compute the in-process reference, and check
the health counters after every run."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from plant_sim.signals import read_csv

ROOT = Path(__file__).resolve().parents[1]
# Tests that run processes against the wall clock (or the emulated VM, which takes a whole core) share one xdist
# worker (`make test` runs `--dist loadgroup`), so they never compete with each other for this host's two cores.
WALL_CLOCK = pytest.mark.xdist_group("wall_clock")
SCENARIO = "fmvss126_swd"
# the report's sections that must not depend on the wire: everything but what the bus run adds
BUS_ONLY = ("health", "bus", "clock", "outcome", "processes")


def hil_run(out: Path, bus: str, clock: str, duration_s: float, *extra: str, scenario: str = SCENARIO,
            timeout_s: float = 240.0, env: dict | None = None) -> tuple[int, str]:
    """`python -m hil run` over a bus; (exit code, output)."""
    argv = [sys.executable, "-m", "hil", "run", "--bus", bus, "--clock", clock, "--mode", "integrated",
            "--scenario", scenario, "--vehicle", "sedan", "--set", f"duration_s={duration_s}", "--out", str(out),
            *extra]
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=timeout_s,
                          env={**os.environ, **(env or {})})
    return done.returncode, done.stdout + done.stderr


def inproc(out: Path, duration_s: float, scenario: str = SCENARIO, sets: dict | None = None) -> dict:
    """The in-process run of the same setup (in this process), its report."""
    from hil.runner import resolve, run_one
    setup = resolve(scenario, "sedan", "integrated", sets={"duration_s": duration_s, **(sets or {})})
    return run_one(setup, out).report


def load(out: Path) -> tuple[dict, dict]:
    return (json.loads((out / "report.json").read_text()), json.loads((out / "timing.json").read_text()))


def wire_free(report: dict) -> dict:
    return {k: v for k, v in report.items() if k not in BUS_ONLY}


def assert_health(report: dict, absent: tuple[str, ...] = (), **expected: dict) -> None:
    """Every counter of each summary (plant, ecu, observer) equals the expectation; a counter given as a (low, high)
    pair must lie in that range, one not named must be zero, except the timing counters (overruns, skipped,
    slips), which a noisy host decides and the caller checks as statistics. A process in `absent` left no status
    (it was killed)."""
    summary = report["health"]["summary"]
    assert report["security"]["events"] == 0, report["security"]          # no frame refused in bursts
    timing_counters = ("overruns", "skipped", "slips")
    for node in ("plant", "ecu", "observer"):
        got = summary[node]
        if node in absent:
            assert got is None, f"{node}: counters from a process that was killed: {got}"
            continue
        assert got is not None, f"{node}: no health counters (its status file is missing)"
        want = expected.get(node, {})
        for key, value in got.items():
            if key in timing_counters and key not in want:
                continue
            rule = want.get(key, 0)
            ok = rule[0] <= value <= rule[1] if isinstance(rule, tuple) else value == rule
            assert ok, f"{node}.{key} = {value}, expected {rule}; all: {summary}"


def stalls(out: Path, frame_id: int, longer_than_s: float = 0.09) -> int:
    """Gaps between one process's frames on the bus long enough to time out at the receivers: the host stalled
    it (seen on this machine under load; each costs each of its messages one timeout)."""
    import numpy as np
    t = [float(line.split(")")[0][1:]) for line in (out / "bus.log").read_text().splitlines()
         if f" {frame_id:03X}#" in line]
    return int((np.diff(t) > longer_than_s).sum()) if len(t) > 1 else 0


def truth(out: Path) -> dict:
    return read_csv(out / "truth.csv")


def ecu_rows(out: Path) -> dict:
    return read_csv_bools(out / "ecu.csv")


def read_csv_bools(path: Path) -> dict:
    """ecu.csv with its True/False columns as 1/0."""
    import csv

    import numpy as np
    with open(path) as f:
        rows = list(csv.DictReader(f))
    conv = {"True": 1.0, "False": 0.0}
    return {k: np.array([conv.get(r[k], None) if r[k] in conv else float(r[k]) for r in rows]) for k in rows[0]}


# --- numba in the vcan VM -------------------------------------------------------------------------------------
# The VM sees this host's files read-only and compiles about 20x slower. tests/test_vcan_vm.py compiles the plant's
# kernels here for a generic CPU into NUMBA_SEED and names it in HIL_NUMBA_SEED; inside, vm_env() copies it to a
# writable cache that every process started by the tests shares, so the kernels load instead of compiling.
NUMBA_SEED = Path.home() / ".cache" / "chassis-hil" / "vcan-vm-generic"
GENERIC_CPU = {"NUMBA_CPU_NAME": "generic"}
WARM_UP = ("from hil.runner import resolve, run_one; "
           "run_one(resolve('fmvss126_swd', 'sedan', 'integrated', sets={'duration_s': 2.0})); "
           "from common.jit import cache_dir; print(cache_dir())")


def seed_numba_cache() -> Path:
    """Compile (or load) the plant's kernels for a generic CPU into NUMBA_SEED, on this host, and drop the caches
    of other sources from it: vm_env() copies the whole seed through the VM's slow file system (the caches of a
    few dozen earlier commits took it 100 s)."""
    import shutil
    env = {**os.environ, **GENERIC_CPU, "PLANT_SIM_CACHE_DIR": str(NUMBA_SEED)}
    env.pop("NUMBA_CACHE_DIR", None)
    done = subprocess.run([sys.executable, "-c", WARM_UP], cwd=ROOT, env=env, check=True, timeout=600,
                          capture_output=True, text=True)
    current = Path(done.stdout.splitlines()[-1])
    for old in NUMBA_SEED.glob("numba-*"):
        if old.name != current.name:
            shutil.rmtree(old, ignore_errors=True)
    return NUMBA_SEED


def vm_env(tmp_root: Path) -> dict:
    """Environment for the processes a vcan test starts: one writable kernel cache, seeded if the host left one."""
    import shutil
    cache = tmp_root / "chassis-hil-numba"
    env = {"PLANT_SIM_CACHE_DIR": str(cache)}
    seed = os.environ.get("HIL_NUMBA_SEED")
    if seed and Path(seed).is_dir():
        if not cache.exists():
            shutil.copytree(seed, cache)
        env.update(GENERIC_CPU)
    return env


def inproc_subprocess(out: Path, duration_s: float, env: dict, timeout_s: float = 600) -> dict:
    """The in-process reference in a process of its own, with the same numba settings as the bus run's."""
    code = (f"from pathlib import Path; from hil.runner import resolve, run_one; "
            f"run_one(resolve({SCENARIO!r}, 'sedan', 'integrated', sets={{'duration_s': {duration_s}}}),"
            f" Path({str(out)!r}))")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, env={**os.environ, **env}, check=True,
                   timeout=timeout_s)
    return json.loads((out / "report.json").read_text())


def views(part):
    """The views of a blueprint container (rerun.blueprint), depth first."""
    kids = getattr(part, "contents", None)
    if isinstance(kids, (list, tuple)) and kids and not isinstance(kids[0], str):
        for k in kids:
            yield from views(k)
    else:
        yield part
