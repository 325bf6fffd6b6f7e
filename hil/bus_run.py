"""`hil run --bus BUS`: the plant and the ECU as two processes on a real bus, supervised by the harness.

The harness opens its own node on the bus first (bus.log, a bus analyser's checks), starts both processes, hands
them one start time once both are ready, injects the faults it was asked for, watches both (a child that dies is
reported, one that stops sending for --hang-timeout is killed and reported), and stops both cleanly at the end or
on SIGINT/SIGTERM. Then it writes report.json (the in-process report's sections plus health and processes),
timing.json, and the truth CSV if the plant could not (rebuilt from its journal).

`run_bus(cfg)` takes the run's RunConfig (hil/config.py), from `hil run` or from code (the demo).
"""
from __future__ import annotations

import csv
import json
import signal
import sys
import time
from pathlib import Path

from common.outfiles import OutputError, write_whole
from common.timeouts import start_timeout
from dbc.secoc import AUTH_OFF, AUTH_ON, generate_key
from ecu.vehicle_model import VehicleModel
from node.args import make_dir
from node.transport import check_spec
from plant_sim.journal import read_journal
from plant_sim.plant import DEFAULT_STEP_S as PLANT_STEP_S
from plant_sim.signals import truth_columns, write_csv
from rrlog import wait_written
from rrlog.csv_rows import LOCK_WAIT_S as CSV_WAIT_S
from typedtoml import format_sets, split_sets

from . import baselines as B
from . import timing as T
from .bus_logger import BusObserver
from .bus_summary import summary
from .calibrate import write_for
from .children import Child, ended_text
from .config import RunConfig
from .faults import ACTIONS, Injection, parse_injection
from .health import health
from .rerun_log import BUS_TIMING, harness_recorder, log_report, run_name
from .runner import Setup, header, report_for, security_section

# The ECU's cycle runs 1 ms after the plant's sensor send: the frames have arrived, and its commands reach the
# plant within about 2 ms of the sample (the closed loop is sensitive to delays of 3 ms and more).
ECU_PHASE_S = 0.001
START_MARGIN_S = 0.3
POLL_S = 0.02
END_GRACE_S = 3.0          # for the ECU to end by itself after the plant's last frame
DEAD_PLANT_GRACE_S = 1.0   # an ECU whose plant died runs on this long (it must see the timeout), then SIGTERM
KEY_FILE = "secoc.key"                  # the run's SecOC key, written by the harness
OUTPUTS = (KEY_FILE, "truth.csv", "ecu.csv", "recording.f64", "plant.json", "report.json", "timing.json", "bus.log",
           "plant.log", "ecu.log", "measurement.mf4")


class SignalGuard:
    """SIGINT and SIGTERM on the harness become a flag: the run then stops both processes and writes its files."""

    def __enter__(self):
        self.reason: str | None = None
        self._old = {s: signal.signal(s, self._on) for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def _on(self, signum, _frame) -> None:
        self.reason = self.reason or signal.Signals(signum).name

    def __exit__(self, *exc) -> None:
        for s, handler in self._old.items():
            signal.signal(s, handler)


def process_sets(sets: dict) -> tuple[list[str], list[str]]:
    """--set items for the plant (scenario keys, vehicle.*) and for the ECU (ecu.*, prefix dropped), the values
    written back as TOML literals (each process reads exactly the values the harness resolved)."""
    o = split_sets(sets)
    return format_sets(o.scenario) + format_sets(o.vehicle, "vehicle"), format_sets(o.ecu)


class BusRun:
    def __init__(self, cfg: RunConfig, setup: Setup, vm: VehicleModel, target=None):
        self.cfg, self.setup, self.vm, self.out = cfg, setup, vm, cfg.out   # vm: the vehicle model the ECU was given
        self.target = target                    # the run's recording, shared with both processes
        self.hil = harness_recorder(target, run_name(setup)) if target else None
        if self.hil:
            self.hil.document("hil/timing_note", BUS_TIMING)
        self.injections: list[Injection] = [parse_injection(s) for s in cfg.inject]
        self.plant_sets, self.ecu_sets = process_sets(cfg.sets)
        self.observer: BusObserver | None = None
        self.plant: Child | None = None
        self.ecus: list[Child] = []             # the ECUs started, in order
        self.standby: list[Child] = []          # one ready ECU per restart asked, in order (see hil.faults)
        self.t0: float | None = None
        self.outcome = "not started"
        self.plant_ended_early = False
        self.events: list[str] = []

    # --- processes -------------------------------------------------------------------------------------------
    def node_argv(self, cpu: int, sets: list[str]) -> list[str]:
        """What both processes are given: node.args's arguments, their --set items and the recording."""
        c = self.cfg
        argv = ["--bus", c.bus, "--clock", c.clock, "--out", str(self.out), "--wait-start"]
        argv += ["--key-file", str(self.out / KEY_FILE)] if c.auth else ["--no-auth"]
        argv += [x for s in sets for x in ("--set", s)]
        argv += self.target.argv() if self.target else []
        argv += ["--rt", "--cpu", str(cpu)] if c.rt else []
        return argv + (["--debug"] if c.debug else [])

    def plant_argv(self) -> list[str]:
        c = self.cfg
        return [sys.executable, "-m", "plant_sim", "serve", "--scenario", c.scenario, "--vehicle", c.vehicle,
                *self.node_argv(c.plant_cpu, self.plant_sets)]

    def ecu_argv(self, n: int) -> list[str]:
        c = self.cfg
        argv = [sys.executable, "-m", "ecu", "--mode", c.mode, "--vehicle-model", str(self.out / "ecu_vehicle.toml"),
                "--tuning", c.tuning, "--loop", c.ecu_loop, "--phase", repr(ECU_PHASE_S), "--status",
                "ecu.json" if n == 1 else f"ecu_{n}.json"]
        argv += ["--append", "--standby"] if n > 1 else []
        return argv + self.node_argv(c.ecu_cpu, self.ecu_sets)

    def spawn_ecu(self, n: int) -> Child:
        return Child("ecu" if n == 1 else f"ecu#{n}", self.ecu_argv(n), self.out / "ecu.log")

    @property
    def ecu(self) -> Child | None:
        return self.ecus[-1] if self.ecus else None

    def note(self, text: str) -> None:
        self.events.append(text)
        print(f"[hil] {text}", flush=True)
        if self.hil is not None:
            self.hil.event(self.now(), text)

    def now(self) -> float:
        """The run's time as the harness sees it: wall time since the start (zero before it)."""
        return 0.0 if self.t0 is None else max(time.monotonic() - self.t0, 0.0)

    def close_recording(self, report: dict | None) -> None:
        """The harness's share: the outcome and the report (if there is one), then the file is closed."""
        if self.hil is None:
            return
        self.hil.event(self.now(), f"run {self.outcome}")
        if report is not None:
            log_report(self.hil, report)
        self.hil.close()

    # --- phases ----------------------------------------------------------------------------------------------
    def start(self, guard: SignalGuard) -> bool:
        self.observer = BusObserver(self.cfg.bus, self.out / "bus.log", self.cfg.clock == "lockstep",
                                    self.cfg.log_channel)
        print(self.observer.description, flush=True)
        self.plant = Child("plant", self.plant_argv(), self.out / "plant.log")
        self.ecus.append(self.spawn_ecu(1))
        restarts = sum(i.action == "restart" for i in self.injections)
        self.standby = [self.spawn_ecu(n) for n in range(2, 2 + restarts)]
        children = [self.plant, self.ecu, *self.standby]        # all set up before the run's clock starts
        wait = start_timeout(self.cfg.start_timeout_s)
        limit = time.monotonic() + wait
        while not all(c.ready.is_set() for c in children):
            if guard.reason:
                self.outcome = f"interrupted ({guard.reason}) before the start"
                return False
            dead = [c for c in children if not c.alive()]
            if dead or time.monotonic() > limit:
                why = (f"{dead[0].name} exited with code {dead[0].returncode()} before it was ready" if dead
                       else f"not ready within {wait:g} s")
                self.outcome = f"failed to start: {why}"
                return False
            time.sleep(POLL_S)
        self.t0 = time.monotonic() + START_MARGIN_S
        for c in (self.plant, self.ecu):
            c.start(self.t0)
        self.outcome = "running"
        print(f"[hil] started: {self.cfg.clock} over the bus, t0 = {self.t0:.3f}", flush=True)
        return True

    def supervise(self, guard: SignalGuard) -> None:
        limit = time.monotonic() + self.time_limit()
        while True:
            if guard.reason:
                self.outcome = f"interrupted ({guard.reason})"
                return
            self.inject()
            code = self.plant.returncode()
            if code is not None:
                self.plant_ended(code)
                return
            if self.failed():
                return
            self.watch_ecus()
            self.watch_hangs()
            if time.monotonic() > limit:
                self.outcome = f"time limit of {self.time_limit():g} s reached"
                return
            time.sleep(POLL_S)

    def failed(self) -> bool:
        """A file of the run could not be written (bus.log here, or a node's, which then ends with its error): the
        run is not what was asked, so it ends, naming the file."""
        if self.observer.failed is not None:
            self.outcome = f"failed: {self.observer.failed}"
        else:
            why = next((c for c in self.ecus if c.returncode() is not None and c.error and not c.how), None)
            if why is None:
                return False
            self.outcome = f"failed: the {why.name} ended with: {why.error}"
        self.note(self.outcome)
        return True

    def time_limit(self) -> float:
        if self.cfg.time_limit_s:
            return self.cfg.time_limit_s
        d = self.setup.scenario.duration_s
        return 2 * d + 60 if self.cfg.clock == "realtime" else 600 + 60 * d

    def plant_ended(self, code: int) -> None:
        status = self.read_status("plant.json")
        if code == 0 and status and status.get("exit") == "finished":
            self.outcome = "completed"
            return
        self.plant_ended_early = True
        how = self.plant.how or ended_text(code)
        if self.plant.error and not self.plant.how:
            how += f": {self.plant.error}"
        self.outcome = f"plant ended early: {how}"
        self.note(self.outcome)

    def inject(self) -> None:
        for inj in self.injections:
            if inj.done or self.observer.sim_time < inj.at_s:
                continue
            inj.done = True
            if inj.action == "restart":
                self.restart(inj)
                continue
            child = self.plant if inj.target == "plant" else self.ecu
            child.signal(ACTIONS[inj.action])
            if inj.action != "stop":
                child.how = f"{inj.action} injected at t = {self.observer.sim_time:.3f} s"
            child.event(f"{inj} (plant time {self.observer.sim_time:.3f} s)")

    def restart(self, inj: Injection) -> None:
        """The next standby ECU takes over: it joins the run's clock now."""
        child = self.standby.pop(0)
        if not child.alive():
            self.note(f"{inj}: no restart, the standby {child.name} exited with code {child.returncode()}")
            return
        self.note(f"{inj}: restarting the ECU")
        child.start(self.t0)
        self.ecus.append(child)
        child.event("started")

    def watch_ecus(self) -> None:
        for child in self.ecus:
            code = child.returncode()
            if code is not None and not child.reported:
                child.reported = True
                if child.how is None:
                    child.event(ended_text(code))

    def watch_hangs(self) -> None:
        """A process silent on the bus for the hang timeout is killed; the ECU only while the plant talks (a
        silent plant leaves the ECU nothing to answer), the plant only until it said it finished (it then writes
        its files without a frame; the run's time limit still bounds it)."""
        limit = self.cfg.hang_timeout_s
        plant_silent = self.observer.silent_for("PLANT", self.plant.started_at)
        if self.plant.alive() and plant_silent > limit and not self.observer.sim_ended:
            self.kill_hung(self.plant, limit)
            return
        ecu = self.ecu
        if (ecu and ecu.alive() and ecu.started_at and plant_silent < limit
                and self.observer.silent_for("ECU", ecu.started_at) > limit):
            self.kill_hung(ecu, limit)

    @staticmethod
    def kill_hung(child: Child, limit: float) -> None:
        child.signal(signal.SIGKILL)
        child.how = f"hung: no frame for {limit:g} s, killed by the harness"
        child.event(child.how)

    def shutdown(self) -> None:
        """Stop everything still running; every wait is bounded (see Child.stop)."""
        plant_done = self.outcome == "completed"
        if self.observer is not None:
            self.observer.freeze()
        if self.plant is not None:
            self.plant.stop(0.0)
        for child in self.ecus:
            if not child.started_at:
                child.stop(0.0)
            else:
                child.stop(END_GRACE_S if plant_done else DEAD_PLANT_GRACE_S)
        for child in self.standby:              # restarts the run did not reach
            child.stop(0.0)
            self.note(f"{child.name} stood by and was never started: the run ended before its restart")
        if self.observer is not None:
            self.observer.stop()

    # --- files -----------------------------------------------------------------------------------------------
    def read_status(self, name: str) -> dict | None:
        try:
            return json.loads((self.out / name).read_text())
        except (OSError, ValueError):
            return None

    def ecu_statuses(self) -> list[dict]:
        names = ["ecu.json"] + [f"ecu_{n}.json" for n in range(2, len(self.ecus) + 1)]
        return [s for s in map(self.read_status, names) if s]

    def truth(self, plant: dict | None) -> dict | None:
        """Truth columns from the plant's journal (exact); truth.csv too if the plant could not write it."""
        try:
            rec = read_journal(self.out / "recording.f64")
        except (OSError, ValueError):
            return None
        cols = truth_columns(rec)
        if plant is None or not (self.out / "truth.csv").exists():
            write_csv(self.out / "truth.csv", cols)
        return cols

    def ecu_rows(self) -> list[dict]:
        """The first ECU's ecu.csv, if it left one."""
        path = self.out / "ecu.csv"
        if not wait_written(path):          # a killed ECU's recording writer still finishing it
            self.note(f"{path} was still being written after {CSV_WAIT_S:g} s: the report reads what it holds")
        if not path.exists():
            return []
        with open(path, newline="") as f:
            return list(csv.DictReader(f))

    def report(self, cols: dict | None, plant: dict | None, ecus: list[dict]) -> dict:
        if cols is not None and cols["time_s"].size > 1:
            rep = report_for(self.setup, cols, self.vm, self.cfg.fmvss_a_deg, self.ecu_rows())
        else:                                   # the plant left no journal, or a single row
            rep = {**header(self.setup), "kpi": None}
        rep["bus"] = self.observer.description if self.observer else None
        rep["auth"] = AUTH_ON if self.cfg.auth else AUTH_OFF
        rep["security"] = security_section(rep["auth"], plant and plant.get("security"),
                                           [e["security"] for e in ecus if "security" in e])
        rep["clock"] = self.cfg.clock
        rep["outcome"] = self.outcome
        rep["health"] = health(plant, ecus, self.observer)
        rep["processes"] = {"plant": self.plant.record() if self.plant else None,
                            "ecu": [c.record() for c in self.ecus], "events": self.events,
                            "injected": [str(i) for i in self.injections if i.done]}
        return rep


def check_bus(spec: str) -> None:
    """A spec the processes can share, checked before any file is touched."""
    check_spec(spec, "hil")
    if spec.strip().partition(":")[0] == "virtual":
        raise ValueError(f"--bus {spec!r}: python-can's virtual bus lives inside one process; for two processes"
                         " use udp:GROUP:PORT, socketcan:CHANNEL, auto or config (or inproc)")


def prepare_out(out: Path) -> None:
    make_dir(out)
    for name in OUTPUTS:
        (out / name).unlink(missing_ok=True)
    for stale in [*out.glob("ecu*.json"), *out.glob("*.rrd")]:
        stale.unlink()


def run_bus(cfg: RunConfig) -> int:
    """The run `cfg` describes, over its bus (any but inproc): the exit code (0: completed, or a plant fault
    injected on purpose; 1: it did not; 130/143: interrupted by SIGINT/SIGTERM)."""
    if cfg.inproc:
        raise ValueError("run_bus: the bus is inproc; run it with hil.runner.run_one")
    check_bus(cfg.bus)
    setup = cfg.setup()
    out = cfg.out
    prepare_out(out)
    if cfg.auth:
        generate_key(out / KEY_FILE)            # a fresh key per run, mode 0600, never in the repository
    vm = write_for(setup.vehicle, out / "ecu_vehicle.toml")
    br = BusRun(cfg, setup, vm, cfg.log.target(out) if cfg.log else None)
    with SignalGuard() as guard:            # held while the files are written too: a second signal waits
        try:
            if br.start(guard):
                br.supervise(guard)
        finally:
            br.shutdown()
        interrupted = guard.reason is not None
        failure = None
        try:
            rep = write_files(br, setup, measure=cfg.baselines and not interrupted)
        except OutputError as e:                # a full disk: the recording is still closed, then the error
            failure, rep = e, None
        try:
            br.close_recording(rep)
        except OutputError as e:
            failure = failure or e
    if failure is not None:
        raise OutputError(f"{failure}; the run: {br.outcome}") if br.outcome != "completed" else failure
    if interrupted:
        return 130 if guard.reason == "SIGINT" else 143
    injected_end = br.plant_ended_early and any(i.target == "plant" and i.done for i in br.injections)
    return 0 if br.outcome == "completed" or injected_end else 1


def write_files(br: BusRun, setup: Setup, measure: bool) -> dict:
    """report.json and timing.json; the report."""
    if br.outcome == "running":
        br.outcome = "stopped"
    plant, ecus = br.read_status("plant.json"), br.ecu_statuses()
    intrusion = intrusion_seen(plant, ecus)
    if intrusion and br.outcome == "completed":
        br.outcome = intrusion
    rep = br.report(br.truth(plant), plant, ecus)
    write_whole(br.out / "report.json", json.dumps(rep, indent=2) + "\n")
    baselines = {}
    if measure and br.observer is not None:
        print("[hil] baselines: bare deadline loops and a bare ping-pong on the same transport", flush=True)
        baselines = B.run(br.cfg.bus, [setup.tuning.period_s, PLANT_STEP_S], br.cfg.rt, None)
    longest = max(ecus, key=lambda e: e["timing"].get("cycles", 0)) if ecus else None
    tim = T.build(plant, longest, br.observer, baselines, br.cfg.clock == "lockstep") if br.observer else {}
    write_whole(br.out / "timing.json", json.dumps(tim, indent=2) + "\n")
    print_summary(br, rep, tim)
    return rep


REFUSED = ("auth_failed", "auth_stale", "malformed")     # frames that only an attacker (or a broken node) sends
# (of dbc.secoc.SECURITY_KINDS, out_of_range is left out: with SecOC it comes from the genuine ECU)


def intrusion_seen(plant: dict | None, ecus: list[dict]) -> str | None:
    """'intrusion: ...' when a node refused forged, replayed or malformed frames (per node, the count and the plant
    time of the first authentication failure), else None."""
    parts = []
    for name, status in [("plant", plant), *(("ecu", e) for e in ecus)]:
        if not status:
            continue
        refused = status["security"]["refused"]
        n = sum(int(refused[k]) for k in REFUSED)
        if n:
            first = (status.get("auth") or {}).get("first_failure_s")
            parts.append(f"the {name} refused {n} frames" + (f" (first at {first:.3f} s)" if first is not None
                                                              else ""))
    return "intrusion: " + ", ".join(parts) if parts else None


def print_summary(br: BusRun, rep: dict, tim: dict) -> None:
    print(summary(rep, tim, br.out), flush=True)
