"""Where a batch of runs runs: in this process, on a local pool of processes (every core by default), or on a Dask
cluster (a local one on 127.0.0.1, or an existing scheduler whose workers have the project installed).

Each engine maps a top-level function over picklable tasks and yields (index, result) as they complete. The
function must not raise for a run that fails (it returns the failure as its result); a worker process that dies
under a task is retried once on a fresh worker, then `crashed(task, why)` stands in for its result.
"""
from __future__ import annotations

import logging
import multiprocessing
import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

ENGINES = ("local", "dask")
# A Dask worker runs a pure-Python, allocation-heavy run about a fifth slower than a plain process: its nanny
# starts it with MALLOC_TRIM_THRESHOLD_=65536 (memory handed back to the system at once, so every allocation
# burst faults pages in again), and its statistical profiler (10 ms), loop health tick (20 ms) and memory monitor
# (100 ms) take the GIL from the run. The local cluster's workers are started without them; a cluster's own
# workers take the same settings as environment variables where they are started (see the README).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                 "distributed.worker.memory.monitor-interval": "1s",
                 "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": 134217728,   # glibc's own dynamic
                 "distributed.worker.multiprocessing-method": "forkserver"}    # starts sooner than spawn
LOOPBACK = "127.0.0.1"


def _context():
    """fork where there is one (a worker starts in milliseconds with the modules already loaded; the pool is made
    before any thread of ours), else spawn."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


class Serial:
    """In this process, one after another (`--workers 1`)."""
    workers = 1
    description = "this process"

    def __init__(self, initializer: Callable | None = None):
        if initializer:
            initializer()

    def run(self, fn, tasks: list, crashed) -> Iterator[tuple[int, object]]:
        for i, t in enumerate(tasks):
            yield i, fn(t)

    def close(self) -> None:
        pass


class Pool:
    """A local pool of worker processes, each started once (the compiled kernels loaded by `initializer`)."""

    def __init__(self, workers: int, initializer: Callable | None = None):
        self.workers, self.initializer = workers, initializer
        self.description = f"a local pool of {workers} processes"
        self._ex = self._new()

    def _new(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self.workers, mp_context=_context(), initializer=self.initializer)

    def run(self, fn, tasks: list, crashed) -> Iterator[tuple[int, object]]:
        futures = {self._ex.submit(fn, t): i for i, t in enumerate(tasks)}
        broken = []
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                try:
                    yield futures[fut], fut.result()
                except BrokenProcessPool:
                    broken.append(futures[fut])
        if not broken:
            return
        # a worker died and took the pool with it: every task it had not finished runs again, each on a worker of
        # its own, so that the one that kills its worker is told apart from those that were only queued
        self._ex.shutdown(wait=True, cancel_futures=True)
        for i in sorted(broken):
            with ProcessPoolExecutor(1, mp_context=_context(), initializer=self.initializer) as alone:
                try:
                    yield i, alone.submit(fn, tasks[i]).result()
                except BrokenProcessPool as error:
                    yield i, crashed(tasks[i], str(error) or "the worker process ended abruptly")
        self._ex = self._new()

    def close(self) -> None:
        self._ex.shutdown(wait=True, cancel_futures=True)


class Dask:
    """Dask's distributed scheduler: a local cluster of `workers` single-threaded processes bound to 127.0.0.1,
    or the cluster at `scheduler` (tcp://HOST:PORT)."""

    def __init__(self, workers: int, scheduler: str | None = None, initializer: Callable | None = None):
        try:
            import dask
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise RuntimeError("--engine dask needs Dask: pip install '.[cluster]'") from None
        dask.config.set(WORKER_CONFIG)
        self.cluster = None
        if scheduler:
            self.client = Client(scheduler, timeout="30s")
            self.description = f"the Dask cluster at {scheduler}"
        else:
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host=LOOPBACK,
                                        memory_limit=0,          # no memory manager polling the runs
                                        protocol="tcp", dashboard_address=None, worker_dashboard_address=None,
                                        silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            self.description = f"a local Dask cluster of {workers} processes on {LOOPBACK}"
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})) or workers)
        if initializer:
            self.client.run(initializer)

    def run(self, fn, tasks: list, crashed) -> Iterator[tuple[int, object]]:
        from dask.distributed import as_completed
        futures = [self.client.submit(fn, t, pure=False, retries=1) for t in tasks]
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            i = index[fut.key]
            try:
                yield i, fut.result()
            except Exception as error:        # the worker died (twice): the run's error, not the campaign's
                yield i, crashed(tasks[i], f"{type(error).__name__}: {error}")

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_engine(kind: str = "local", workers: int | None = None, scheduler: str | None = None,
                initializer: Callable | None = None):
    if kind not in ENGINES:
        raise ValueError(f"--engine: '{kind}' is not one of {', '.join(ENGINES)}")
    if scheduler and kind != "dask":
        raise ValueError("--scheduler needs --engine dask")
    workers = default_workers() if workers is None else workers
    if workers < 1:
        raise ValueError(f"--workers: at least 1, got {workers}")
    if kind == "dask":
        return Dask(workers, scheduler, initializer)
    return Serial(initializer) if workers == 1 else Pool(workers, initializer)
