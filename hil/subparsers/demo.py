"""`python -m hil demo` (`make demo`): the main job on the built-in defaults."""
from __future__ import annotations

from pathlib import Path


def add_subparser(subparsers) -> None:
    d = subparsers.add_parser("demo", help="the main job on the built-in defaults", description=__doc__)
    d.add_argument("--out", default="runs/demo", help="directory for the demo's runs")
    d.set_defaults(func=demo_command)


def demo_command(a) -> int:
    from ..demo import demo
    return demo(Path(a.out))
