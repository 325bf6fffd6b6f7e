"""Command line of the ECU process: `python -m ecu --bus BUS --mode MODE --vehicle-model FILE ...`."""
from __future__ import annotations

import argparse
from pathlib import Path

from node.args import Formatter, NodeArgs, add_debug_argument, add_node_arguments, positive_seconds, run_command
from typedtoml import parse_sets

from .modes import MODES


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m ecu", description="the ECU on a CAN bus (AFS + ESP)",
                                 formatter_class=Formatter)
    ap.add_argument("--mode", default="integrated", choices=MODES, help="which controllers act")
    ap.add_argument("--vehicle-model", required=True, help="the ECU's vehicle model TOML")
    ap.add_argument("--tuning", default="default", help="built-in tuning name or a TOML file")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="tuning override (esp.k_yaw_nmps=20000)")
    ap.add_argument("--duration", type=positive_seconds, help="stop after this many seconds of ECU time")
    ap.add_argument("--loop", choices=("event", "phase"), default="event",
                    help="realtime: step on each complete sensor sample (event) or on a fixed-phase deadline (phase)")
    ap.add_argument("--phase", type=float, default=0.0, help="--loop phase: cycle offset after the start time, s")
    ap.add_argument("--append", action="store_true", help="append to an existing ecu.csv (a restarted ECU)")
    ap.add_argument("--standby", action="store_true",
                    help="with --wait-start: set up and ready without the bus, which it joins on the start (an ECU"
                         " that restarts into a running bus)")
    add_node_arguments(ap, out_help="directory for ecu.csv and the status file", status="ecu.json")
    add_debug_argument(ap)
    ap.set_defaults(func=run)
    return ap


def run(a: argparse.Namespace) -> int:
    from .process import EcuConfig, EcuProcess
    node = NodeArgs.from_namespace(a)
    if a.standby and not node.wait_start:
        raise ValueError("--standby waits for a harness's start: it needs --wait-start")
    cfg = EcuConfig(bus=node.bus, mode=a.mode, vehicle_model=Path(a.vehicle_model), tuning=a.tuning,
                    sets=parse_sets(a.set), clock=node.clock, duration_s=a.duration, out=node.make_out(),
                    phase_s=a.phase, rt=node.rt, cpu=node.cpu, wait_start=node.wait_start, append=a.append,
                    status_name=node.status, target=node.target, key=node.key(),
                    peer_timeout_s=node.peer_timeout_s, loop=a.loop, standby=a.standby)
    return EcuProcess(cfg).run()


def main(argv: list[str] | None = None) -> int:
    return run_command(build_parser(), argv)
