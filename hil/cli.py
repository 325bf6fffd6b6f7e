"""Command line of the harness: run one closed loop, compare modes, the FMVSS 126 procedure, the ISO 3888-2
speed search, and the demo."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from node.lifecycle import CLOCKS
from ecu.calibration import MODES
from rrlog.target import DEFAULT_LIVE
from typedtoml import ConfigError, parse_sets


def logging_choice(a):
    """--no-log, --live [ADDR], or (the default) .rrd files in each run's directory."""
    from .rerun_log import FILES, live
    if a.no_log:
        return None
    return live(a.live) if a.live else FILES


def run_config(a):
    from .config import RunConfig
    return RunConfig(scenario=a.scenario, out=a.out, vehicle=a.vehicle, mode=a.mode, tuning=a.tuning,
                     sets=parse_sets(a.set), bus=a.bus, clock=a.clock, log=logging_choice(a),
                     inject=tuple(a.inject or ()), baselines=a.baselines, hang_timeout_s=a.hang_timeout,
                     start_timeout_s=a.start_timeout, time_limit_s=a.time_limit, rt=a.rt, plant_cpu=a.plant_cpu,
                     ecu_cpu=a.ecu_cpu)


def cmd_run(a) -> int:
    from .runner import run_one
    cfg = run_config(a)
    if not cfg.inproc:
        from .bus_run import run_bus
        return run_bus(cfg)
    setup = cfg.setup()
    log = cfg.log
    t0 = time.perf_counter()
    rep = run_one(setup, cfg.out, log=log).report
    print(f"{setup.scenario.name} on {setup.vehicle.name}, mode {a.mode}, in-process:"
          f" {time.perf_counter() - t0:.2f} s")
    print(json.dumps({k: v for k, v in rep.items() if k != "health"}, indent=2))
    rrds = ", plant.rrd, ecu.rrd, hil.rrd (python -m hil view " + a.out + ")" if log and not log.live else ""
    print(f"wrote {a.out}/truth.csv, ecu.csv, report.json{rrds}")
    return 0


def mode_list(text: str) -> list[str]:
    """--modes none,afs,...: the names, in order (resolve() says which one is unknown)."""
    return [m.strip() for m in text.split(",") if m.strip()]


def cmd_compare(a) -> int:
    from .compare import compare
    from .runner import resolve
    setups = [resolve(a.scenario, a.vehicle, m, a.tuning, parse_sets(a.set)) for m in mode_list(a.modes)]
    compare(setups, Path(a.out), log=logging_choice(a))
    print((Path(a.out) / "compare.md").read_text())
    print(f"wrote {a.out}/compare.md, compare.json and one directory per mode")
    return 0


def cmd_fmvss126(a) -> int:
    from .fmvss126 import procedure
    for m in mode_list(a.modes):
        procedure(a.vehicle, m, Path(a.out) / m, a.tuning, parse_sets(a.set))
        print((Path(a.out) / m / "fmvss126.md").read_text())
    return 0


def cmd_search(a) -> int:
    from .search import scan
    rows = {}
    for m in mode_list(a.modes):
        r = rows[m] = scan(a.vehicle, m, a.low, a.high, a.tuning, parse_sets(a.set))
        best = "none" if r["max_pass_kmh"] is None else f"{r['max_pass_kmh']:.0f} km/h"
        print(f"{m:11s} highest pass {best:9s} ({len(r['passed_kmh'])} of {int(a.high - a.low) + 1} speeds pass)")
    if a.out:
        Path(a.out).mkdir(parents=True, exist_ok=True)
        (Path(a.out) / "iso3888_2_speed.json").write_text(json.dumps({"vehicle": a.vehicle, "modes": rows},
                                                                     indent=2) + "\n")
    return 0


def cmd_view(a) -> int:
    from .view import view
    return view(a.dir, a.web, a.live, a.dry_run)


def cmd_demo(a) -> int:
    from .demo import demo
    return demo(Path(a.out))


def add_common(p, scenario=True):
    if scenario:
        p.add_argument("--scenario", required=True, help="built-in scenario name or a TOML file")
    p.add_argument("--vehicle", default="sedan", help="built-in vehicle name or a TOML file")
    p.add_argument("--tuning", default="default", help="ECU tuning: built-in name or a TOML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override: scenario key, vehicle.KEY or ecu.KEY (e.g. ecu.esp.k_yaw_nmps=20000)")


def add_logging(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--no-log", action="store_true", help="no rerun recording")
    g.add_argument("--live", nargs="?", const=DEFAULT_LIVE, metavar="HOST:PORT",
                   help=f"stream the recording to a viewer on this machine (default {DEFAULT_LIVE}) instead of"
                        " writing .rrd files into the run directory")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m hil", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="one closed-loop run")
    add_common(r)
    r.add_argument("--mode", default="integrated", choices=MODES)
    r.add_argument("--bus", default="inproc", help="inproc, auto, socketcan:CHANNEL, udp:GROUP:PORT")
    r.add_argument("--clock", default="realtime", choices=CLOCKS)
    r.add_argument("--out", required=True)
    add_logging(r)
    b = r.add_argument_group("over a bus (any --bus but inproc)")
    b.add_argument("--inject", action="append", metavar="ACTION:PROCESS@T",
                   help="process fault at plant time T: kill|term|stop:plant|ecu, restart:ecu (e.g. kill:ecu@1.5)")
    b.add_argument("--baselines", action=argparse.BooleanOptionalAction, default=True,
                   help="measure the bare ping-pong and deadline-loop baselines after the run (default: yes)")
    b.add_argument("--hang-timeout", type=float, default=3.0, help="a process silent this long is hung, s")
    b.add_argument("--start-timeout", type=float, default=180.0, help="longest wait for both processes, s")
    b.add_argument("--time-limit", type=float, help="longest run, s (default: from the duration and clock)")
    b.add_argument("--rt", action="store_true", help="real-time setup in both processes (falls back cleanly)")
    b.add_argument("--plant-cpu", type=int, default=1, help="with --rt: the plant's CPU")
    b.add_argument("--ecu-cpu", type=int, default=0, help="with --rt: the ECU's CPU")
    r.set_defaults(func=cmd_run)
    c = sub.add_parser("compare", help="run a scenario in several modes; writes compare.md and compare.json")
    add_common(c)
    c.add_argument("--modes", default=",".join(MODES))
    c.add_argument("--out", required=True)
    add_logging(c)
    c.set_defaults(func=cmd_compare)
    f = sub.add_parser("fmvss126", help="the full FMVSS 126 procedure (find A, then the sine-with-dwell series)")
    add_common(f, scenario=False)
    f.add_argument("--modes", default="integrated")
    f.add_argument("--out", required=True)
    f.set_defaults(func=cmd_fmvss126)
    s = sub.add_parser("search", help="highest ISO 3888-2 entry speed that passes, per mode")
    add_common(s, scenario=False)
    s.add_argument("--modes", default=",".join(MODES))
    s.add_argument("--low", type=float, default=40.0)
    s.add_argument("--high", type=float, default=90.0)
    s.add_argument("--out")
    s.set_defaults(func=cmd_search)
    v = sub.add_parser("view", help="open a run's recording (every .rrd under DIR) in rerun's viewer")
    v.add_argument("dir", nargs="?", help="run or compare directory; without it, wait for --live runs")
    v.add_argument("--web", action="store_true", help="serve the web viewer (on 127.0.0.1) instead of a window")
    v.add_argument("--live", metavar="HOST:PORT", help=f"port to listen on for live runs (default {DEFAULT_LIVE})")
    v.add_argument("--dry-run", action="store_true", help="print the viewer's command line, do not start it")
    v.set_defaults(func=cmd_view)
    d = sub.add_parser("demo", help="the main job on the built-in defaults")
    d.add_argument("--out", default="runs/demo")
    d.set_defaults(func=cmd_demo)
    return ap


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    try:
        return a.func(a)
    except (ConfigError, ValueError, FloatingPointError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
