"""The ECU as a process on a CAN bus: the pure core behind the DBC codec, on its own clock.

``realtime``: a fixed-rate loop on absolute deadlines at the core's period, phase-shifted by ``phase_s`` after the
start time (overrun policy: skip, see node.realtime). Each cycle takes the frames that arrived, feeds them at their
arrival time (so the E2E and timeout checks see when they came, not when the loop got to them), steps the core and
sends the commands that are due. The core steps once per new sensor sample (see Sample): a cycle that finds none
waits up to SAMPLE_WAIT_S for it, then holds and re-sends the last commands; one that finds several (after a late
cycle) steps through each, oldest first, so the core's filters and integrators advance with the plant's time
however late either process runs.
When the sensor frames time out, the core steps every cycle on the fault path: control stops (AFS angle and brake
requests ramp to zero), the fault flag is set, and control resumes once the frames are valid again.

``lockstep``: input-paced. The plant's cycle ends with PLANT_SimTime; the ECU then feeds that cycle's frames at
the simulated time the frame carries, steps and answers, exactly as the in-process loop does, so its outputs
are bit-identical to it.

Ends on the plant's last frame (SimRunning = 0), on SIGTERM or SIGINT, after ``duration_s``, or when the harness
that started it is gone; ecu.csv is written row by row (by the recording's writer process when there is a
recording, see ecu.rows), the status file (health and timing) on the way out.
"""
from __future__ import annotations

import math
import time
from array import array
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import can

from common.outfiles import finish_all
from dbc.codec import frame_id
from dbc.wire import TIME_FRAME
from node.lifecycle import Node, log_security, open_node
from node.realtime import Budget, RateKeeper, stats
from node.transport import send_frames
from rrlog import Target, recorder_for

from .calibration import load_tuning
from .core import EcuCore
from .frames import EcuFrames
from .rows import RowWriter, csv_spec, output_values
from .rrlog_ecu import EcuLog
from .signals import FAULT_NAMES
from .vehicle_model import load_vehicle_model
from .wire import SENSORS

WAIT_POLL_S = 0.1
LOOPS = ("event", "phase")
BUDGET_PARTS = ("feed", "step", "encode", "send", "book", "rehearse")   # a cycle's time: frames in (SecOC, E2E,
# decode), the core, the commands encoded and signed, sent, then ecu.csv and the recording; and the event loop's
# rehearsal before it (Rehearsal)
# event loop: with no complete sample for one period and this margin, the cycle holds (or runs the fault path)
EVENT_MARGIN_S = 0.005
# ... and once a sample's first frame came, the rest (back to back) is polled for this long before the loop sleeps
EVENT_SPIN_S = 0.0005
# ... and rehearses its last cycle this long before the next sample is due (Rehearsal)
REHEARSE_LEAD_S = 0.002
# A cycle without a new sample waits this long for one (a plant running a little late) before it holds; the
# wait also lets the reader thread take what is pending before a timeout is declared.
SAMPLE_WAIT_S = 0.003


@dataclass
class EcuConfig:
    bus: str
    mode: str
    vehicle_model: Path
    tuning: str = "default"
    sets: dict = field(default_factory=dict)
    clock: str = "realtime"
    duration_s: float | None = None
    out: Path | None = None
    phase_s: float = 0.0
    rt: bool = False
    cpu: int | None = None
    wait_start: bool = False
    append: bool = False
    status_name: str = "ecu.json"
    target: Target | None = None            # the run's recording (None: logging off)
    key: bytes | None = None                # the run's SecOC key (None: no authentication)
    peer_timeout_s: float | None = None     # no sensor frame this long after the start: exit 1 (None: wait)
    loop: str = "event"                     # realtime: "event" (step on each complete sample) or "phase"
    standby: bool = False                   # a restarted ECU: ready without the bus, opened on the start

    @property
    def process_name(self) -> str:
        """'ecu', or 'ecu_2' for a restarted ECU (from its status file name): its own .rrd in the run."""
        return Path(self.status_name).stem


class Sample:
    """When the frames fed so far make a new sensor sample: every sensor message has a new frame since the last
    step, and the plant's time frame, which closes its cycle, has come too (unless the plant sends none, as a real
    vehicle would not).

    The core steps once per sample, so it advances with the plant's time even when one process runs late."""

    def __init__(self):
        self.fresh: set[str] = set()

    def complete(self, accepted: str | None, time_frame_valid: bool) -> bool:
        if accepted is None:
            return False
        self.fresh.add(accepted)
        if self.fresh.issuperset(SENSORS) and (accepted == TIME_FRAME or not time_frame_valid):
            self.fresh.clear()
            return True
        return False


class Rehearsal:
    """The event loop's last cycle once more, shortly before the next sample is due, on a core and frames of its
    own (the same mode, vehicle model, tuning and key) fed the same frames at the same times, one cycle behind. The
    loop sleeps about 8 ms between samples and finds the cycle's code and data evicted from the cache; rehearsed,
    they are back when the sample comes. What it makes is thrown away: nothing of the ECU's own state moves. A
    cycle it had no time to rehearse is fed with the next (its frames keep its counters and freshness in step); it
    keeps the last MAX_FRAMES frames at most (a sample that never completes, a burst: older ones are let go, and
    its checks resynchronise as the ECU's do after lost frames)."""

    MAX_FRAMES = 64

    def __init__(self, mode: str, vm, tuning, key: bytes | None):
        self.core = EcuCore(mode, vm, tuning)
        self.frames = EcuFrames(mode, key)
        self.sample = Sample()
        self.taking: deque = deque(maxlen=self.MAX_FRAMES)     # (message, t) of the cycle being received
        self.due: deque = deque(maxlen=self.MAX_FRAMES)        # those of the cycles to rehearse

    def take(self, msg: can.Message, t: float) -> None:
        self.taking.append((msg, t))

    def cycle_done(self) -> None:
        self.due.extend(self.taking)
        self.taking.clear()

    def __call__(self) -> list[tuple[int, bytes]]:
        """The due cycles fed, their last sample stepped: the command frames it made (the loop throws them away)."""
        frames, last = self.frames, None
        for msg, t in self.due:
            for name in frames.auth.feed_message(msg, t):
                if self.sample.complete(name, frames.parser.is_valid(TIME_FRAME, t)):
                    last = t
        self.due.clear()
        return [] if last is None else frames.command_frames(self.core.step(frames.inputs(last)), last)


class EventTiming:
    """The event loop's timing, in RateKeeper.summary()'s terms: lateness is the wake-up after the sample's last
    frame arrived, compute from that arrival to the commands sent; an overrun a compute beyond the period;
    `fallbacks` the cycles that had no sample in time."""

    def __init__(self, period: float):
        self.period = period
        self.lateness, self.compute = array("d"), array("d")
        self.fallbacks = 0

    def add(self, lateness: float, compute: float) -> None:
        self.lateness.append(lateness)
        self.compute.append(compute)

    def summary(self) -> dict:
        return {"policy": "event", "period_s": self.period, "cycles": len(self.compute),
                "lateness_s": stats(self.lateness), "compute_s": stats(self.compute),
                "overruns": sum(c > self.period for c in self.compute), "skipped": 0, "slips": 0,
                "slipped_s": 0.0, "fallbacks": self.fallbacks}


class EcuProcess(Node):
    def __init__(self, cfg: EcuConfig):
        super().__init__(cfg)
        tuning = load_tuning(cfg.tuning, cfg.sets)
        self.period = tuning.period_s
        vm = load_vehicle_model(cfg.vehicle_model)
        self.core = EcuCore(cfg.mode, vm, tuning)
        self.frames = EcuFrames(cfg.mode, cfg.key)
        self.time_id = frame_id(TIME_FRAME)
        # the recorder's writer process starts before any real-time setup, so it does not inherit it
        # with a recording its writer process writes ecu.csv too, off the loop; without one the loop does
        csv = csv_spec(cfg.out / "ecu.csv", cfg.append) if cfg.out else None
        self.log = EcuLog(recorder_for(cfg.target, cfg.process_name), csv if cfg.target else None)
        if cfg.loop not in LOOPS:
            raise ValueError(f"loop must be one of {LOOPS}, got {cfg.loop!r}")
        self.event_driven = cfg.clock == "realtime" and cfg.loop == "event"
        self.rehearsal = Rehearsal(cfg.mode, vm, tuning, cfg.key) if self.event_driven else None
        self.rt_setup = self.bus = self.description = self.rx = None
        if not cfg.standby:
            self.open_bus()
        self.rows = RowWriter(csv.path, cfg.append) if csv and not self.log.on else None
        self.booked = 0                  # rows of ecu.csv (and of the recording's ECU table)
        self.tx_errors = 0
        self.last_out = None
        self.rk: RateKeeper | None = None
        self.event_timing: EventTiming | None = None
        self.compute = array("d")        # lock-step: from the cycle's last frame to its commands sent
        self.sample = Sample()
        self.steps = self.held = self.catch_ups = 0
        self.unbooked: list = []         # (t, outputs) of the steps whose row is not written yet
        self.budget = Budget(BUDGET_PARTS)

    def open_bus(self) -> None:
        self.rt_setup, self.bus, self.description, self.rx = open_node("ECU", self.cfg.bus, self.cfg.rt, self.cfg.cpu,
                                                                      reader=not self.event_driven)

    def on_start(self) -> None:
        """A standby ECU joins the bus only now: a socket opened while it stood by would hold its predecessor's
        frames, stale samples with old counters, and reading them through would delay its first cycle."""
        if self.bus is None:
            self.open_bus()

    # --- one cycle -------------------------------------------------------------------------------------------
    def step(self, t: float) -> None:
        """Step the core on the inputs at t; its row is written by book(), after the commands have left."""
        start = time.perf_counter()
        self.last_out = self.core.step(self.frames.inputs(t))
        self.budget.add("step", time.perf_counter() - start)
        self.steps += 1
        self.unbooked.append((t, self.last_out))

    def feed(self, msg: can.Message, t: float) -> list[str]:
        """The messages this frame makes accepted (dbc.secoc.Endpoint.feed_message), timed."""
        start = time.perf_counter()
        names = self.frames.auth.feed_message(msg, t)
        self.budget.add("feed", time.perf_counter() - start)
        return names

    def send(self, t: float) -> None:
        start = time.perf_counter()
        frames = self.frames.command_frames(self.last_out, t)
        encoded = time.perf_counter()
        self.tx_errors += send_frames(self.bus, frames)
        self.budget.add("encode", encoded - start)
        self.budget.add("send", time.perf_counter() - encoded)

    def log_end(self) -> None:
        self.log.event(self.last_t(), f"{self.cfg.process_name}: {self.exit}")
        self.log.health(self.last_t(), self.frames.parser.health, force=True)

    def book(self) -> None:
        """The bookkeeping of the cycle's steps, once its commands are sent: ecu.csv's rows, the recording; the
        cycle's budget closes with it."""
        start = time.perf_counter()
        for t, out in self.unbooked:
            values = output_values(out)
            if self.rows is not None:
                self.rows.write_values(t, values)
            self.log.add_values(t, values)
            self.log.health(t, self.frames.parser.health)
        self.booked += len(self.unbooked)
        self.unbooked.clear()
        self.budget.add("book", time.perf_counter() - start)
        self.budget.close_cycle()

    # --- loops -----------------------------------------------------------------------------------------------
    def run_realtime(self) -> None:
        if self.event_driven:
            self.run_event()
        else:
            self.run_phase()

    def run_event(self) -> None:
        """Step as soon as a sample is complete (its last frame, PLANT_SimTime or with SecOC its authenticator,
        arrived), send at once, then book, and REHEARSE_LEAD_S before the next sample is due rehearse the cycle
        (Rehearsal). Without one for a period and EVENT_MARGIN_S, the cycle holds the last commands, or runs the
        fault path once the sensor frames have timed out, and so on every period."""
        t0 = self.t0
        timing = self.event_timing = EventTiming(self.period)
        fallback = self.period + EVENT_MARGIN_S
        time.sleep(max(t0 - time.monotonic(), 0.0))    # the run starts at t0 (the plant's first frames then)
        deadline = max(t0, time.monotonic()) + fallback     # a restarted ECU's first wait is from its own start
        rehearsal, rehearse_at = self.rehearsal, math.inf
        while not self._ended():
            # the rest of a sample begun is due at once (sent back to back): polled for, not slept for
            item = self.rx.get(min(deadline, rehearse_at) - time.monotonic(),
                               EVENT_SPIN_S if self.sample.fresh else 0.0)
            woke = time.monotonic()
            if item is None and rehearse_at < deadline:     # woken for the rehearsal, not by the deadline
                rehearse_at = math.inf
                rehearsal()
                self.budget.add("rehearse", time.monotonic() - woke)
                continue
            if item is not None:
                arrival, msg = item
                t = arrival - t0
                before = self.steps
                if rehearsal is not None:
                    rehearsal.take(msg, t)
                for name in self.feed(msg, t):
                    if name == TIME_FRAME and not self.frames.parser.values(TIME_FRAME)["SimRunning"]:
                        self.exit = "plant finished"
                        return
                    if self.sample.complete(name, self.frames.parser.is_valid(TIME_FRAME, t)):
                        self.step(t)
                log_security(self.cfg.process_name, self.frames.auth, self.log)
                if self.steps == before:
                    # a frame from before the deadline: what else came by then is read first (a loop that woke
                    # late finds it in the socket); a hold now would be stepped after the sample it misses
                    if arrival < deadline:
                        continue
                else:
                    self.catch_ups += self.steps - before > 1
                    self.send(t)
                    timing.add(woke - arrival, time.monotonic() - arrival)
                    self.book()
                    self.log.loop_timing(t, woke - arrival, timing.compute[-1])
                    deadline = time.monotonic() + fallback
                    if rehearsal is not None:
                        rehearsal.cycle_done()
                        rehearse_at = arrival + self.period - REHEARSE_LEAD_S
                    if self.cfg.duration_s is not None and t >= self.cfg.duration_s:
                        self.exit = "duration reached"
                        return
                    continue
            # no sample by the deadline: hold, or the fault path on our clock, at the deadline (a loop that woke late
            # still steps in time order: every frame from before it was fed above, the next ones came after it)
            t = min(time.monotonic(), deadline) - t0
            if self.peer_silent(self.frames.parser.total("accepted") > 0, "sensor frame from the plant"):
                return
            if self.last_out is None or not self.frames.sensors_valid(t):
                self.step(t)
            else:
                self.held += 1
            timing.fallbacks += 1
            self.send(t)
            self.book()
            deadline += self.period
            if deadline < time.monotonic():           # a stall: the next fallback from now, not a burst
                deadline = time.monotonic() + self.period
            if self.cfg.duration_s is not None and t >= self.cfg.duration_s:
                self.exit = "duration reached"
                return

    def run_phase(self) -> None:
        t0 = self.t0
        rk = self.rk = RateKeeper(self.period, t0 + self.cfg.phase_s, "skip")
        rk.align()
        while not self._ended():
            rk.wait()
            t = time.monotonic() - t0
            samples = self._take_samples(t0, time.monotonic() + SAMPLE_WAIT_S)
            if samples is None:
                self.exit = "plant finished"
                return
            if self.peer_silent(self.frames.parser.total("accepted") > 0, "sensor frame from the plant"):
                return
            if not samples:
                if self.last_out is None or not self.frames.sensors_valid(t):
                    self.step(t)        # the fault path runs on the ECU's clock: commands fade in real time
                else:
                    self.held += 1      # no new sample yet: the last commands stand
            self.catch_ups += samples > 1
            self.send(t)
            rk.done()
            self.book()
            self.log.loop_timing(t, rk.lateness[-1], rk.compute[-1])
            if self.cfg.duration_s is not None and t >= self.cfg.duration_s:
                self.exit = "duration reached"
                return

    def _take_samples(self, t0: float, until: float) -> int | None:
        """Feed what arrived, at its arrival time, stepping the core on each sample it completes; if none is
        complete, wait for one until `until`. The number of samples, or None if the plant said it finished."""
        n = 0
        while True:
            batch = self.rx.drain()
            if not batch:
                left = until - time.monotonic()
                item = self.rx.get(left) if n == 0 and left > 0 else None
                if item is None:
                    return n
                batch = [item]
            for arrival, msg in batch:
                t = arrival - t0
                for name in self.feed(msg, t):
                    if name == TIME_FRAME and not self.frames.parser.values(TIME_FRAME)["SimRunning"]:
                        return None
                    if self.sample.complete(name, self.frames.parser.is_valid(TIME_FRAME, t)):
                        self.step(t)
                        n += 1
            log_security(self.cfg.process_name, self.frames.auth, self.log)

    def run_lockstep(self) -> None:
        pending: list[can.Message] = []
        last_t = None
        while not self._ended():
            item = self.rx.get(WAIT_POLL_S)
            if item is None:
                if self.peer_silent(last_t is not None, "sensor cycle from the plant"):
                    return
                continue
            _, msg = item
            pending.append(msg)
            # a cycle ends with the time frame, or with SecOC with its authenticator after it
            if msg.arbitration_id != (self.frames.auth.trigger_id or self.time_id):
                continue
            # in lock-step the time frame's own time is the time the cycle's frames are fed at
            time_msg = next((m for m in reversed(pending) if m.arbitration_id == self.time_id), None)
            time_values = self.frames.parser.peek(TIME_FRAME, time_msg.data) if time_msg is not None else None
            if time_values is None:     # a broken time frame: the cycle still ends, one period on
                t = 0.0 if last_t is None else last_t + self.period
            else:
                t = time_values["SimTime"]
            start = time.monotonic()
            accepted = [n for m in pending for n in self.feed(m, t)]
            pending.clear()
            log_security(self.cfg.process_name, self.frames.auth, self.log)
            if TIME_FRAME in accepted and not self.frames.parser.values(TIME_FRAME)["SimRunning"]:
                self.exit = "plant finished"        # only an accepted (authenticated) time frame says so
                return
            self.step(t)
            self.send(t)
            self.compute.append(time.monotonic() - start)
            self.book()
            self.log.loop_timing(t, float("nan"), self.compute[-1])     # input-paced: no deadline
            last_t = t
            if self.cfg.duration_s is not None and t >= self.cfg.duration_s:
                self.exit = "duration reached"
                return

    def ended_as(self) -> str:
        return f"stopped ({self.stop.reason})" if self.stop else self.exit

    def last_t(self) -> float:
        last = self.frames.parser.last_time(TIME_FRAME)
        return 0.0 if last is None else last

    # --- on the way out --------------------------------------------------------------------------------------
    def status(self) -> dict:
        if self.rk is not None:
            timing = self.rk.summary()
        elif self.event_timing is not None:
            timing = self.event_timing.summary()
        else:
            timing = {"policy": "input-paced", "period_s": self.period, "cycles": len(self.compute),
                      "compute_s": stats(self.compute)}
        timing["budget"] = self.budget.summary()
        faults = None
        if self.last_out is not None:
            f = self.last_out.faults
            faults = {**{n: getattr(f, n) for n in FAULT_NAMES}, "degraded": self.last_out.degraded}
        return {"node": "ECU", "bus": self.description, "clock": self.cfg.clock, "mode": self.cfg.mode,
                "t0": self.t0, "exit": self.exit, "rows": self.booked if self.cfg.out else 0,
                "core_steps": self.steps, "held_cycles": self.held, "catch_up_cycles": self.catch_ups,
                "timing": timing, "health": self.frames.auth.health(), "auth": self.frames.auth.status(),
                "security": self.frames.auth.security(),
                "tx_errors": self.tx_errors,
                "rx_errors": self.rx.errors if self.rx else 0, "faults_at_exit": faults, "rt_setup": self.rt_setup}

    def close(self, started: bool = True) -> None:
        if self.bus is not None:            # a standby stopped before its start never opened it
            self.rx.close()
            self.bus.shutdown()
        steps = [self.book, self.log_end, self.log.close]      # book: a loop may return before the last book()
        if self.rows is not None:
            steps.append(self.rows.close)
        if self.cfg.out is not None:
            steps.append(lambda: self.write_status(self.cfg.out / self.cfg.status_name))
        try:
            finish_all(*steps)
        finally:
            print(f"ecu: {self.exit}", flush=True)
