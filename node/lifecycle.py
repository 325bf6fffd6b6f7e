"""The life of a node process (plant or ECU): stop on SIGTERM or SIGINT, start when the harness says so, stop when
the harness is gone.

Handshake with a harness (``--wait-start``): the process prints ``READY`` once its bus is open and its code warm,
then reads ``START <t0>`` from stdin, t0 being the run's start on the monotonic clock (the same instant in every
process). End of stdin before that means the harness gave up. A standby ECU (``--standby``, for a restart) is
READY before it opens its bus, and joins the bus when it is started, t0 then being in the past.
"""
from __future__ import annotations

import faulthandler
import json
import os
import signal
import sys
import time
from pathlib import Path

from common.outfiles import OutputError, write_whole
from common.timeouts import start_timeout
from dbc.filters import rx_filters
from dbc.secoc import event_text

from .realtime import realtime_release, realtime_setup
from .rx_queue import DirectRx, RxQueue
from .transport import open_bus

READY = "READY"
CLOCKS = ("realtime", "lockstep")        # paced by the wall clock, or by the other node's frames
DUMP_SIGNAL = signal.SIGUSR1
PARENT_CHECK_S = 0.5


class Stopped(Exception):
    """A stop signal arrived while the process was blocked before its loop."""


class StopFlag:
    """Set by SIGTERM or SIGINT; the loop checks it and ends cleanly so the files are complete."""

    def __init__(self):
        self.reason: str | None = None
        self.raise_now = False
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, self._on_signal)
        faulthandler.register(DUMP_SIGNAL, all_threads=True)    # where a hung process is stuck, on request

    def _on_signal(self, signum, _frame) -> None:
        self.set(signal.Signals(signum).name)
        if self.raise_now:
            raise Stopped(self.reason)

    def set(self, reason: str) -> None:
        if self.reason is None:
            self.reason = reason

    def __bool__(self) -> bool:
        return self.reason is not None


def wait_for_start(stop: StopFlag) -> float:
    """READY on stdout, then t0 from stdin."""
    print(READY, flush=True)
    stop.raise_now = True
    try:
        if stop:
            raise Stopped(stop.reason)
        line = sys.stdin.readline()
    finally:
        stop.raise_now = False
    word, _, value = line.strip().partition(" ")
    if word != "START":
        raise Stopped("no start from the harness")
    return float(value)


def log_security(node: str, endpoint, log) -> None:
    """Each security event the node's receiver found since the last call (dbc.secoc.Refusals): printed (the
    harness's log of the node) and logged as a WARN event in the recording."""
    for ev in endpoint.refusals.take_new():
        text = event_text(node, ev)
        print(text, flush=True)
        log.event(ev["first_s"], text, "WARN")


PR_SET_PDEATHSIG = 1               # prctl(2)


def parent_death_signal(sig: int) -> None:
    """Linux: the kernel sends `sig` to this process when the one that started it dies (a harness killed by
    SIGKILL cannot end its children itself); the polling of ParentWatch.gone covers other systems."""
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
    except (OSError, AttributeError):
        pass


class ParentWatch:
    """True once the process that started this one is gone (its children are then re-parented)."""

    def __init__(self, enabled: bool):
        self.ppid = os.getppid() if enabled else None
        self._next = 0.0
        if enabled:
            parent_death_signal(signal.SIGTERM)

    def gone(self) -> bool:
        if self.ppid is None:
            return False
        now = time.monotonic()
        if now < self._next:
            return False
        self._next = now + PARENT_CHECK_S
        return os.getppid() != self.ppid


def should_stop(stop: StopFlag, watch: ParentWatch) -> bool:
    """True once a signal came or the harness is gone; a gone harness stops the process as a signal would."""
    if watch.gone():
        stop.set("harness gone")
    return bool(stop)


def open_node(node: str, spec: str, rt: bool, cpu: int | None, reader: bool = True):
    """A process's side of the bus: the optional real-time setup first (the reader thread inherits it), the bus
    with the DBC's receive filters for `node` (e.g. "ECU"), and its reader thread (`reader` False: none, the loop
    reads the bus itself). (rt_setup, bus, description, rx)."""
    name = node.lower()
    setup = realtime_setup(cpu) if rt else None
    if setup:
        print(f"{name}: real-time setup {setup}", flush=True)
    bus, description = open_bus(spec, node=name, can_filters=rx_filters(node))
    print(description, flush=True)
    return setup, bus, description, RxQueue(bus) if reader else DirectRx(bus)


class Node:
    """What the plant and the ECU processes share: the stop flag, the watch on the harness, and the run itself:
    wait for the start, the loop of the chosen clock, and a way out that closes the files on every path (after
    a crash too, which is then re-raised). A subclass supplies run_realtime, run_lockstep, ended_as and close."""

    def __init__(self, cfg):
        if cfg.clock not in CLOCKS:
            raise ValueError(f"clock must be one of {CLOCKS}, got {cfg.clock!r}")
        self.cfg = cfg
        self.stop = StopFlag()
        self.watch = ParentWatch(cfg.wait_start)
        self.exit = "running"
        self.t0 = 0.0
        self.alone = False                  # set by a loop that heard nothing from its peer (exit code 1)

    def peer_silent(self, heard: bool, what: str) -> bool:
        """True (and the exit says why) once `peer_timeout_s` passed since the start without `heard`: a process
        started alone says that nobody answers instead of running on without a word."""
        limit = getattr(self.cfg, "peer_timeout_s", None)
        if heard or not limit or time.monotonic() - self.t0 < start_timeout(limit):
            return False
        self.alone = True
        self.exit = f"nobody answers: no {what} within {start_timeout(limit):g} s (--peer-timeout)"
        return True

    def _ended(self) -> bool:
        return should_stop(self.stop, self.watch)

    def run(self) -> int:
        try:
            self.t0 = wait_for_start(self.stop) if self.cfg.wait_start else time.monotonic()
        except Stopped as why:
            self.exit = f"stopped before start ({why})"
            self.close(started=False)
            return 1
        failure = None
        try:
            self.on_start()
            (self.run_lockstep if self.cfg.clock == "lockstep" else self.run_realtime)()
            if not self.alone:
                self.exit = self.ended_as()
        except BaseException as error:
            # a full disk: the file is named (the other files are still completed in close()); else a crash
            if isinstance(error, Exception):
                self.exit = f"failed: {error}" if isinstance(error, OutputError) else f"crashed: {error!r}"
            failure = error
        if self.cfg.rt:
            realtime_release()
        try:
            self.close(started=True)
        except OutputError:
            if failure is None:
                raise
        if failure is not None:
            raise failure                   # the first error is the one named
        return 1 if self.alone else 0

    def on_start(self) -> None:
        """What a process does once the harness started it, before its loop (nothing by default)."""

    def run_realtime(self) -> None:
        raise NotImplementedError

    def run_lockstep(self) -> None:
        raise NotImplementedError

    def ended_as(self) -> str:
        """The exit once the loop returned (it may have set self.exit on its way)."""
        raise NotImplementedError

    def close(self, started: bool) -> None:
        """Release the bus and complete the files; `started`: the loop ran."""
        raise NotImplementedError

    def status(self) -> dict:
        """What the status file says about the run."""
        raise NotImplementedError

    def write_status(self, path: Path) -> None:
        """The status file, replaced whole, so that the harness never reads half of one."""
        write_whole(path, json.dumps(self.status(), indent=2) + "\n")
