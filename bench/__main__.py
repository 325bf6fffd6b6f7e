"""`make bench`: every benchmark in one run, printed as a table and written to bench.json."""
from __future__ import annotations

import argparse
import importlib
from pathlib import Path

from hil.tables import markers_missing, replace_between
from node.args import Formatter

from .record import BenchFile

BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"

SECTIONS = ["plant_speed", "logging_cost", "codec_speed", "hil_timing", "ecu_compute", "auth_cost", "attacks", "campaign_throughput"]          # modules of bench/, run in this order


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__, formatter_class=Formatter)
    ap.add_argument("--out", default="bench.json", help="the results file")
    ap.add_argument("--only", action="append", choices=SECTIONS, metavar="SECTION",
                    help=f"run only this section (repeatable; default: all of {', '.join(SECTIONS)})")
    ap.add_argument("--readme", metavar="README", help="also write the table between the README's "
                    f"{BEGIN} and {END} markers")
    ap.add_argument("--from-json", action="store_true",
                    help="run nothing: print (and with --readme write) the table of the --out file as it is")
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    if a.readme and (why := markers_missing(a.readme, BEGIN, END)):
        ap.error(f"--readme {why}")        # before a long run
    if a.from_json and not Path(a.out).is_file():
        ap.error(f"--from-json: {a.out} does not exist (run the benchmarks first)")
    if a.from_json:
        bench = BenchFile.load(a.out)
    else:
        bench = BenchFile(a.out)
        for name in a.only or SECTIONS:
            print(f"== {name}")
            importlib.import_module(f"bench.{name}").run(bench)
        bench.write()
        print(f"\nwrote {bench.path}")
    print()
    print(bench.table())
    if a.readme:
        p = Path(a.readme)
        p.write_text(replace_between(p.read_text(), bench.markdown(), BEGIN, END))
        print(f"wrote the table into {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
