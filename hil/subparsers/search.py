"""`python -m hil search`: the highest ISO 3888-2 entry speed that passes, per mode."""
from __future__ import annotations

import json
from pathlib import Path

from ecu.modes import MODES
from node.args import make_dir
from typedtoml import parse_sets

from .common import add_common, mode_list


def add_subparser(subparsers) -> None:
    s = subparsers.add_parser("search", help="highest ISO 3888-2 entry speed that passes, per mode",
                              description=__doc__)
    add_common(s, scenario=False)
    s.add_argument("--modes", default=",".join(MODES), help="the modes, comma-separated")
    s.add_argument("--low", type=float, default=40.0, help="lowest entry speed, km/h")
    s.add_argument("--high", type=float, default=90.0, help="highest entry speed, km/h")
    s.add_argument("--out", help="directory for iso3888_2_speed.json (default: print only)")
    s.add_argument("--workers", type=int, help="processes to run on (default: every core)")
    s.set_defaults(func=search_command)


def search_command(a) -> int:
    from ..search import scan
    overrides = parse_sets(a.set)
    rows = scan(a.vehicle, mode_list(a.modes), a.low, a.high, a.tuning, overrides, a.workers)
    for m, r in rows.items():
        best = "none" if r["max_pass_kmh"] is None else f"{r['max_pass_kmh']:.0f} km/h"
        print(f"{m:11s} highest pass {best:9s} ({len(r['passed_kmh'])} of {int(a.high - a.low) + 1} speeds pass)")
    if a.out:
        make_dir(Path(a.out))
        (Path(a.out) / "iso3888_2_speed.json").write_text(json.dumps({"vehicle": a.vehicle, "modes": rows},
                                                                     indent=2) + "\n")
    return 0
