"""Command line of the plant: `simulate` (open loop), `params` (resolved parameters), `serve` (HIL process)."""
from __future__ import annotations

import argparse

from node.args import Formatter, add_debug_argument, run_command

from .subparsers import params, serve, simulate

SUBCOMMANDS = (simulate, params, serve)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m plant_sim", description=__doc__, formatter_class=Formatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    for module in SUBCOMMANDS:
        module.add_subparser(sub)
    for parser in sub.choices.values():
        parser.formatter_class = Formatter
    add_debug_argument(ap, sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    return run_command(build_parser(), argv)
