"""`make demo`: the closed loop on the auto bus in real time (integrated mode, sine with dwell at 200 deg), then the
in-process comparison of all modes; prints the KPI table, the timing table and where the files are."""
from __future__ import annotations

from pathlib import Path

from ecu.modes import MODES

from .bus_run import run_bus
from .compare import compare
from .config import RunConfig
from .recording import FILES
from .runner import resolve

SCENARIO, VEHICLE, SETS = "fmvss126_swd", "sedan", {"steering.amplitude_deg": 200.0}


def demo(out: Path) -> int:
    rt = out / "realtime"
    print(f"== 1/2: plant and ECU as two real-time processes on the auto bus -> {rt}")
    code = run_bus(RunConfig(scenario=SCENARIO, vehicle=VEHICLE, mode="integrated", sets=SETS, bus="auto",
                             clock="realtime", out=rt, log=FILES))
    cmp = out / "compare"
    print(f"\n== 2/2: every mode in one process, through the same codec -> {cmp}")
    setups = [resolve(SCENARIO, VEHICLE, m, sets=SETS) for m in MODES]
    compare(setups, cmp, log=FILES)
    print((cmp / "compare.md").read_text())
    print(f"files: {rt} (report.json, timing.json, bus.log, truth.csv, ecu.csv, *.rrd)\n"
          f"       {cmp} (compare.md with figures, compare.json, one directory per mode)\n"
          f"view:  python -m hil view {rt}    or    python -m hil view {cmp}")
    return code
