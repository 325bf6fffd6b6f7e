"""`python -m plant_sim serve`: the plant as a real-time (or lock-step) process on a CAN bus."""
from __future__ import annotations

import sys
from pathlib import Path

from can import CanError

from node.lifecycle import CLOCKS
from rrlog import add_arguments, from_args
from typedtoml import parse_sets, split_sets

from .params import load_vehicle
from .scenario import load_scenario


def cmd_serve(a) -> int:
    from .process import PlantConfig, PlantProcess
    o = split_sets(parse_sets(a.set), only=("scenario", "vehicle"))
    scenario, vehicle = load_scenario(a.scenario, o.scenario), load_vehicle(a.vehicle, o.vehicle)
    out = Path(a.out) if a.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    cfg = PlantConfig(bus=a.bus, clock=a.clock, out=out, rt=a.rt, cpu=a.cpu, wait_start=a.wait_start,
                      lockstep_wait_s=a.lockstep_wait, target=from_args(a))
    try:
        return PlantProcess(scenario, vehicle, cfg).run()
    except (OSError, CanError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def add_parser(subparsers) -> None:
    s = subparsers.add_parser("serve", help="run the plant on a CAN bus against an ECU (real time or lock-step)")
    s.add_argument("--bus", default="auto", help="auto, socketcan:CHANNEL, udp:GROUP:PORT, config")
    s.add_argument("--scenario", required=True, help="built-in scenario name or a TOML file")
    s.add_argument("--vehicle", default="sedan", help="built-in vehicle name or a TOML file")
    s.add_argument("--set", action="append", metavar="KEY=VALUE", help="scenario key or vehicle.KEY override")
    s.add_argument("--clock", default="realtime", choices=CLOCKS)
    s.add_argument("--out", help="directory for truth.csv, recording.f64 and plant.json")
    s.add_argument("--rt", action="store_true", help="SCHED_FIFO, CPU affinity, frozen GC (falls back cleanly)")
    s.add_argument("--cpu", type=int, help="with --rt: the CPU to run on")
    s.add_argument("--wait-start", action="store_true", help="print READY, then read START <t0> from stdin")
    s.add_argument("--lockstep-wait", type=float, default=1.0,
                   help="lock-step: longest wait for a period's commands, s (then as if missing)")
    add_arguments(s)
    s.set_defaults(func=cmd_serve)
