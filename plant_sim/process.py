"""The plant as a process on a CAN bus: the compiled vehicle and driver, its sensors and actuators behind the
DBC codec.

``realtime``: one plant step per 1 ms on absolute deadlines. Each step sends the sensor frames due at their DBC cycle
time, takes the command frames that arrived (fed at the plant's time), applies the latest requests and integrates.
Overrun policy (node.realtime): late steps catch up back to back, at most MAX_BURST_STEPS of them (one ECU period:
the plant must not run far ahead of commands the ECU had no chance to send); a longer stall slips the schedule by
whole sensor cycles instead, so the phase against the ECU's cycle is kept and simulated time lags the wall clock by
the slips, which are counted. Commands missing beyond their timeout fall back safely (PlantFrames.requests): no
corrective angle, no ESP pressure; the driver's pedal still brakes.

``lockstep``: per ECU period the plant sends its sensor frames (PLANT_SimTime last), waits until the command frames
due that period arrived, the ones answering this very sensor cycle (their echo matches), feeds them at its time
and only then integrates the period: the in-process loop's order, over a wire. The wait has a wall-clock limit
(LOCKSTEP_WAIT_S); after a miss the plant goes on as if the commands were missing and waits only LOST_WAIT_S per
period until the ECU answers again, so a dead ECU slows the run to about real time instead of stalling it.

Latency: every ESC_Dynamics send is timed; the first command echoing its counter closes the end-to-end figure.
The recording is journaled row by row (plant_sim.journal; in real time a sensor step's row by the step after it, so
a SIGKILL loses at most the last millisecond's row); truth.csv and the status file are written on the way out.
"""
from __future__ import annotations

import time
from array import array
from dataclasses import dataclass
from pathlib import Path

import can

from common.outfiles import finish_all
from dbc.codec import frame_id, received
from dbc.wire import ECHOED_FRAME
from node.lifecycle import Node, log_security, open_node
from node.realtime import Budget, RateKeeper, stats
from dbc.schedule import Schedule
from node.transport import send_frames
from rrlog import Target, recorder_for

from .actuators import request_limits
from .frames import PlantFrames
from .journal import Journal, filled_rows
from .params import Vehicle
from .rrlog_plant import PlantLog
from .scenario import Scenario
from .sensors import SensorCluster
from .signals import truth_columns, write_csv
from .simulate import Run, warm_up

LOCKSTEP_WAIT_S = 1.0
LOST_WAIT_S = 0.01
POLL_S = 0.1
MAX_BURST_STEPS = 10


@dataclass
class PlantConfig:
    bus: str
    clock: str = "realtime"
    out: Path | None = None
    rt: bool = False
    cpu: int | None = None
    wait_start: bool = False
    lockstep_wait_s: float = LOCKSTEP_WAIT_S
    lost_wait_s: float = LOST_WAIT_S
    max_burst: int = MAX_BURST_STEPS
    target: Target | None = None            # the run's recording (None: logging off)
    key: bytes | None = None                # the run's SecOC key (None: no authentication)
    peer_timeout_s: float | None = None     # no command this long after the start: exit 1 (None: wait)


class Latency:
    """End to end: an echoed sensor frame (ESC_Dynamics) sent, the first command echoing its counter arriving back."""

    def __init__(self):
        self.sent: dict[int, float] = {}
        self.values = array("d")
        self.unanswered = 0

    def on_send(self, counter: int, t: float) -> None:
        if counter in self.sent:
            self.unanswered += 1            # its counter came round again without an answer
        self.sent[counter] = t

    def on_echo(self, counter: int, arrival: float) -> None:
        sent = self.sent.pop(counter, None)
        if sent is not None:
            self.values.append(arrival - sent)


# the sensor step's time: the sensors read, their frames encoded and signed, sent; the commands fed (SecOC, E2E,
# decode) and applied; the physics step; then its journal and recording, done in the step after it; and the
# rehearsal of the read and the encoding in the step before it (Rehearsal)
BUDGET_PARTS = ("read", "encode", "send", "feed", "physics", "journal", "log", "rehearse")


class Rehearsal:
    """The sensor step's read and encoding on scratch state, run in the idle step before it. A step that comes
    every 10th finds its code and data evicted by the 1 ms steps between; the rehearsal brings them back into the
    cache 1 ms before they count (the ECU waits for what follows). The same code on its own sensors and frames (the
    same key): nothing of the run's state moves, and what it makes is thrown away."""

    def __init__(self, run: Run, key: bytes | None, limits):
        self.sensors = SensorCluster.for_run(run)
        self.frames = PlantFrames(key, limits)

    def __call__(self, x, u, dt: float, t: float) -> None:
        self.frames.sensor_frames(self.sensors.read(x, u, dt, t), t)


class PlantProcess(Node):
    def __init__(self, scenario: Scenario, vehicle: Vehicle, cfg: PlantConfig):
        super().__init__(cfg)
        self.run_ = run = Run(scenario, vehicle)
        self.sensors = SensorCluster.for_run(run)
        self.frames = PlantFrames(cfg.key, request_limits(vehicle))
        self.sensor_period = min(c for _, _, c in self.frames.packer.messages())
        self.command_period = min(c for _, _, c in self.frames.parser.messages())
        self.sensor_every = int(round(self.sensor_period / run.h))
        self.echo_signal = {m.name: s.name for m in received("PLANT") for s in m.signals
                            if s.name.endswith("_SensorEcho")}
        self.dynamics_id = frame_id(ECHOED_FRAME)
        self.rehearsal = Rehearsal(run, cfg.key, request_limits(vehicle)) if cfg.clock == "realtime" else None
        self._warm()
        # the recorder's writer process starts before any real-time setup, so it does not inherit it
        self.log = PlantLog(recorder_for(cfg.target, "plant"), vehicle, scenario)
        self.logged_rows = 0
        self.reading = None
        self.rt_setup, self.bus, self.description, self.rx = open_node("PLANT", cfg.bus, cfg.rt, cfg.cpu)
        self.journal = Journal(cfg.out / "recording.f64", run.rec.dt) if cfg.out else None
        self.latency = Latency()
        self.budget = Budget(BUDGET_PARTS)
        self.tx_errors = 0
        self.rk: RateKeeper | None = None
        self.waits = array("d")
        self.missed_periods = 0
        self.sensor_steps = array("d")          # the wall time of each step that sent sensor frames, its work
        self.lag_s: float | None = None

    def _warm(self) -> None:
        """Compile (or load) the kernels before the start, on throwaway state."""
        warm_up()

    # --- the wire --------------------------------------------------------------------------------------------
    def send(self, frames: list[tuple[int, bytes]]) -> None:
        self.tx_errors += send_frames(self.bus, frames)

    def send_sensors(self, t: float) -> None:
        b, start = self.budget, time.perf_counter()
        reading = self.reading = self.sensors.read(self.run_.x, self.run_.u, self.sensor_period, t)
        read = time.perf_counter()
        frames = self.frames.sensor_frames(reading, t, self.sensors.invalid(t))
        encoded = time.perf_counter()
        if any(fid == self.dynamics_id for fid, _ in frames):
            self.latency.on_send(self.frames.dyn_counter, time.monotonic())
        self.send(frames)                       # the sample leaves at once (one datagram on udp_loopback)
        b.add("read", read - start)
        b.add("encode", encoded - read)
        b.add("send", time.perf_counter() - encoded)

    def feed(self, arrival: float, msg: can.Message, t: float) -> list[str]:
        """Feed one frame at plant time t: the messages it made accepted (with SecOC, the cycle's commands come
        with their authenticator) that answer the latest sensor cycle."""
        answering = []
        for accepted in self.frames.auth.feed_message(msg, t):
            echo = self.echo_signal.get(accepted)
            if echo is None:
                answering.append(accepted)      # nothing to match: its acceptance is enough
                continue
            counter = int(self.frames.parser.values(accepted)[echo])
            self.latency.on_echo(counter, arrival)
            if counter == self.frames.dyn_counter:
                answering.append(accepted)
        log_security("plant", self.frames.auth, self.log)
        return answering

    # --- loops -----------------------------------------------------------------------------------------------
    def run_realtime(self) -> None:
        run = self.run_
        rk = self.rk = RateKeeper(run.h, self.t0, "catch_up", self.cfg.max_burst, self.sensor_period)
        b, clock = self.budget, time.perf_counter
        # the sensor step's bookkeeping (journal, recording) is done by the step after it, which has nothing
        # else to do, so the step that sends the frames and takes the commands stays short
        defer = self.sensor_every > 1
        held = None                                  # (t, lateness, compute) of a sensor step not logged yet
        while not run.done and not self._ended():
            rk.wait()
            t = run.t
            sensor_step = run.k % self.sensor_every == 0
            if sensor_step:                          # first: the ECU's cycle waits for these
                self.send_sensors(t)
            start = clock()
            for arrival, msg in self.rx.drain():
                self.feed(arrival, msg, t)
            self.frames.apply_requests(self.run_.u, t)
            if sensor_step and self.peer_silent(self.heard(), "command from the ECU"):
                return
            fed = clock()
            run.advance(1)
            stepped = clock()
            if sensor_step:                          # the budget of the step that sends the sensor frames
                b.add("feed", fed - start)
                b.add("physics", stepped - fed)
                if defer:
                    rk.done()
                    self.sensor_steps.append(rk.compute[-1])
                    held = (t, rk.lateness[-1], rk.compute[-1])
                    continue
            self._journal()
            rk.done()
            if sensor_step:
                self.sensor_steps.append(rk.compute[-1])
            journaled = clock()
            if held is not None:
                self._log(*held)
            self._log(t, rk.lateness[-1], rk.compute[-1])
            if sensor_step or held is not None:      # the sensor step's bookkeeping, wherever it was done
                b.add("journal", journaled - stepped)
                b.add("log", clock() - journaled)
                b.close_cycle()
            held = None
            if self.rehearsal is not None and run.k % self.sensor_every == 0:    # the next step sends
                start = clock()
                self.rehearsal(run.x, run.u, self.sensor_period, run.t)
                b.add("rehearse", clock() - start)
        self._journal()
        if held is not None:
            self._log(*held)
        # behind the wall clock at the end, slips included (the last step's deadline is t0 + t - h)
        self.lag_s = time.monotonic() - self.t0 - (run.t - run.h)

    def run_lockstep(self) -> None:
        run = self.run_
        every = int(round(self.command_period / run.h))
        # the ECU's send grid, from the DBC cycle times it receives (its authenticator only with a key)
        auth = self.frames.auth
        expected = Schedule(self.frames.parser, exclude=() if auth.verifier else auth.auth_names)
        in_sync = True
        while not run.done and not self._ended():
            t = run.t
            self.send_sensors(t)
            start = time.monotonic()
            in_sync = self._await(set(expected.due(t)), t, self.cfg.lockstep_wait_s if in_sync
                                  else self.cfg.lost_wait_s)
            self.waits.append(time.monotonic() - start)
            self.missed_periods += not in_sync
            if self.peer_silent(self.heard(), "command from the ECU"):
                return
            self.frames.apply_requests(self.run_.u, t)
            run.advance(every)
            self._journal()
            self._log(t, None, None)            # lock-step has no deadlines to be late for

    def heard(self) -> bool:
        """A command from the ECU was accepted at least once."""
        return self.frames.parser.total("accepted") > 0

    def _await(self, due: set[str], t: float, limit_s: float) -> bool:
        """Feed arriving frames at t until every due command answered this cycle; False on the time limit."""
        end = time.monotonic() + limit_s
        while due and not self._ended():
            left = end - time.monotonic()
            if left <= 0:
                return False
            item = self.rx.get(min(left, POLL_S))
            if item is None:
                continue
            due.difference_update(self.feed(item[0], item[1], t))
        return not due

    def _log(self, t: float, lateness_s: float | None, compute_s: float | None) -> None:
        """The recording's new rows (the same 100 Hz samples as truth.csv), the sensors sent, the step's timing."""
        log = self.log
        if not log.on:
            return
        rec, new = self.run_.rec, filled_rows(self.run_)
        for r in range(self.logged_rows, new):
            log.add(rec.t[r], rec.x[r], rec.y[r], rec.u[r], self.reading if r == new - 1 else None)
            self.reading = None
        self.logged_rows = new
        if lateness_s is not None:
            log.loop_timing(t, lateness_s, compute_s)
        log.health(t, self.frames.parser.health)

    def _journal(self) -> None:
        if self.journal is not None:
            self.journal.sync(self.run_)

    def _close_journal(self) -> None:
        if self.journal is not None:
            self._journal()                     # a row the loop held back when it stopped
            self.journal.close()

    def ended_as(self) -> str:
        if self.run_.rolled_over_s is not None:
            self.log.event(self.run_.rolled_over_s, f"plant: rolled over at t = {self.run_.rolled_over_s:.2f} s",
                           "WARN")
        return "finished" if self.run_.done else f"stopped ({self.stop.reason})"

    # --- on the way out --------------------------------------------------------------------------------------
    def close(self, started: bool) -> None:
        if started:           # tells the ECU the run is over, before its sensor timeouts would
            self.send(self.frames.end_frames(self.run_.t))
        self.rx.close()
        self.bus.shutdown()
        self.log.health(self.run_.t, self.frames.parser.health, force=True)
        self.log.event(self.run_.t, f"plant: {self.exit}")
        steps = [self.log.close]
        if self.cfg.out is not None:
            out, rec = self.cfg.out, self.run_.rec.head(filled_rows(self.run_))
            steps += [self._close_journal,
                      lambda: write_csv(out / "truth.csv", truth_columns(rec)),
                      lambda: self.write_status(out / "plant.json")]
        try:
            finish_all(*steps)
        finally:
            print(f"plant: {self.exit} at t = {self.run_.t:.3f} s", flush=True)

    def status(self) -> dict:
        if self.rk is not None:
            timing = {**self.rk.summary(), "budget": self.budget.summary(), "sensor_step_s": stats(self.sensor_steps)}
        else:
            timing = {"policy": "lockstep", "period_s": self.command_period, "cycles": len(self.waits),
                      "wait_s": stats(self.waits), "missed_periods": self.missed_periods}
        return {"node": "PLANT", "bus": self.description, "clock": self.cfg.clock, "t0": self.t0,
                "exit": self.exit, "sim_time_s": self.run_.t, "steps": self.run_.k,
                "rolled_over_s": self.run_.rolled_over_s,
                "rows": filled_rows(self.run_), "lag_s": self.lag_s, "timing": timing,
                "end_to_end_s": stats(self.latency.values), "unanswered": self.latency.unanswered,
                "health": self.frames.auth.health(), "auth": self.frames.auth.status(),
                "security": self.frames.auth.security(),
                "tx_errors": self.tx_errors,
                "rx_errors": self.rx.errors,
                "clamped": self.frames.packer.clamped, "rt_setup": self.rt_setup}
