"""Campaign throughput: campaigns/standard.toml serially (one process), on the local pool and on a local Dask
cluster of the same number of workers, in the same run; and the per-run overhead (start-up, loading, writing:
the workers' time that is not spent inside the runs themselves)."""
from __future__ import annotations

import csv
import math
import time
from pathlib import Path

from hil.campaign.engine import default_workers
from hil.campaign.run import CampaignConfig, run_campaign

SPEC = Path("campaigns") / "standard.toml"
OUT = Path("runs") / "bench_campaign"


def one(name: str, workers: int, engine: str = "local") -> dict:
    out = OUT / name
    start = time.monotonic()
    code = run_campaign(CampaignConfig(SPEC, out, workers, engine), log=lambda *a: None)
    wall = time.monotonic() - start
    if code != 0:
        raise RuntimeError(f"campaign ({name}) ended with {code}")
    with open(out / "timing.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    run_s = sum(float(r["run_s"]) for r in rows if not math.isnan(float(r["run_s"])))
    task_s = sum(float(r["wall_s"]) for r in rows)
    return {"runs": len(rows), "wall_s": wall, "rate": len(rows) / wall, "run_s": run_s,
            "per_run": (task_s - run_s) / run_s, "overhead": (workers * wall - run_s) / run_s, "workers": workers}


def _busy(n: int) -> int:
    s = 0
    for i in range(n):
        s += i * i
    return s


def parallel_baseline(workers: int, units: int = 8, n: int = 4_000_000) -> float:
    """How much faster `workers` independent CPU-bound processes get through the same work than one: the
    machine's own ceiling for any pool (on a shared VM often well below the number of cores)."""
    import multiprocessing
    ctx = multiprocessing.get_context("fork")
    times = []
    for k in (1, workers):
        start = time.monotonic()
        with ctx.Pool(k) as pool:
            pool.map(_busy, [n] * units, chunksize=1)
        times.append(time.monotonic() - start)
    return times[0] / times[1]


def run(bench) -> None:
    n = default_workers()
    ceiling = parallel_baseline(n)
    serial = one("serial", 1)
    pool = one("pool", n)
    dask = one("dask", n, "dask")
    print(f"standard campaign, {serial['runs']} runs: serial {serial['wall_s']:.1f} s, pool of {n}"
          f" {pool['wall_s']:.1f} s, Dask {dask['wall_s']:.1f} s")
    bench.add("campaign standard.toml, serial", serial["rate"], "runs/s")
    bench.add(f"campaign standard.toml, local pool of {n}", pool["rate"], "runs/s", serial["rate"], "serial")
    bench.add(f"{n} CPU-bound processes against one (the machine's ceiling)", ceiling, "x",
              note="pure-Python loops in a fork pool, measured in the same run")
    bench.add(f"campaign standard.toml, Dask local cluster of {n}", dask["rate"], "runs/s", pool["rate"],
              "local pool")
    bench.add("campaign standard.toml, whole campaign on the pool", pool["wall_s"], "s")
    for name, r in (("serial", serial), ("pool", pool), ("Dask", dask)):
        bench.add(f"campaign per-run overhead, {name}", 100 * r["per_run"], "% of a run's time",
                  note="in the worker, around each run: loading the case, flattening the report")
        bench.add(f"campaign whole overhead, {name}", 100 * r["overhead"], "% of the runs' time",
                  note="(workers x wall - time inside the runs) / time inside the runs: start-up, the runs that"
                       " find A, journaling, the summary and figures")
