"""`python -m hil compare`: a scenario in several modes, in this process; writes compare.md and compare.json."""
from __future__ import annotations

from pathlib import Path

from ecu.modes import MODES
from typedtoml import parse_sets

from .common import add_common, add_logging, logging_choice, mode_list


def add_subparser(subparsers) -> None:
    c = subparsers.add_parser("compare", help="run a scenario in several modes; writes compare.md and compare.json",
                              description=__doc__)
    add_common(c)
    c.add_argument("--modes", default=",".join(MODES), help="the modes, comma-separated")
    c.add_argument("--out", required=True, help="directory for compare.md, compare.json and one per mode")
    c.add_argument("--workers", type=int, help="processes to run on (default: every core)")
    add_logging(c)
    c.set_defaults(func=compare_command)


def compare_command(a) -> int:
    from ..compare import compare
    from ..runner import resolve
    overrides = parse_sets(a.set)
    setups = [resolve(a.scenario, a.vehicle, m, a.tuning, overrides) for m in mode_list(a.modes)]
    compare(setups, Path(a.out), log=logging_choice(a), workers=a.workers)
    print((Path(a.out) / "compare.md").read_text())
    print(f"wrote {a.out}/compare.md, compare.json and one directory per mode")
    return 0
