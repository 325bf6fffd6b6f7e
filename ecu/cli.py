"""Command line of the ECU process: `python -m ecu --bus BUS --mode MODE --vehicle-model FILE ...`."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from can import CanError

from node.lifecycle import CLOCKS
from rrlog import add_arguments, from_args
from typedtoml import ConfigError, parse_sets

from .modes import MODES


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m ecu", description="the ECU on a CAN bus (AFS + ESP)")
    ap.add_argument("--bus", default="auto", help="auto, socketcan:CHANNEL, udp:GROUP:PORT, config")
    ap.add_argument("--mode", default="integrated", choices=MODES)
    ap.add_argument("--vehicle-model", required=True, help="the ECU's vehicle model TOML")
    ap.add_argument("--tuning", default="default", help="built-in tuning name or a TOML file")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="tuning override (esp.k_yaw_nmps=20000)")
    ap.add_argument("--clock", default="realtime", choices=CLOCKS)
    ap.add_argument("--duration", type=float, help="stop after this many seconds of ECU time")
    ap.add_argument("--out", help="directory for ecu.csv and the status file")
    ap.add_argument("--phase", type=float, default=0.0, help="realtime: cycle offset after the start time, s")
    ap.add_argument("--rt", action="store_true", help="SCHED_FIFO, CPU affinity, frozen GC (falls back cleanly)")
    ap.add_argument("--cpu", type=int, help="with --rt: the CPU to run on")
    ap.add_argument("--wait-start", action="store_true", help="print READY, then read START <t0> from stdin")
    ap.add_argument("--append", action="store_true", help="append to an existing ecu.csv (a restarted ECU)")
    ap.add_argument("--status", default="ecu.json", help="status file name in --out")
    add_arguments(ap)
    return ap


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    from .process import EcuConfig, EcuProcess
    out = Path(a.out) if a.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    try:
        cfg = EcuConfig(bus=a.bus, mode=a.mode, vehicle_model=Path(a.vehicle_model), tuning=a.tuning,
                        sets=parse_sets(a.set), clock=a.clock, duration_s=a.duration, out=out, phase_s=a.phase,
                        rt=a.rt, cpu=a.cpu, wait_start=a.wait_start, append=a.append, status_name=a.status,
                        target=from_args(a))
        return EcuProcess(cfg).run()
    except (ConfigError, ValueError, OSError, CanError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
