"""The README's results tables, regenerated from the code: `python -m hil.tables [--readme README.md] [--out DIR]`.

Runs the comparisons the README shows (the paper's sine, the sine with dwell at 270 deg, the lane change at 80 km/h
on both vehicles, every mode), split-mu and straight braking, the FMVSS 126 procedure and the ISO 3888-2 speed scan
on both vehicles, and the standard campaign's summary, and writes the tables between the README's
`<!-- results:begin -->` and `<!-- results:end -->` markers (or prints them). The prose around them is the author's.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ecu.modes import MODES
from node.args import Formatter

from .campaign.run import CampaignConfig, run_campaign
from .fmt import num
from .fmvss126 import procedure
from .kpi import BRAKING_MAX_HEADING_DEG, BRAKING_MAX_LATERAL_M
from .kpi_table import markdown as compare_table
from .runner import resolve
from .search import scan
from .standards import locked_percent

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
VEHICLES = ("sedan", "suv")
CASES = (("paper_sine", {}, "The paper's sine (5 deg road-wheel, 100 km/h, 0.5 Hz)"),
         ("fmvss126_swd", {"steering.amplitude_deg": 270.0}, "Sine with dwell at 270 deg (FMVSS 126, 80 km/h)"),
         ("iso3888_2", {}, "ISO 3888-2 double lane change, 80 km/h entry"))


def comparisons(out: Path, a_of: dict) -> list[str]:
    from .compare import compare
    parts = []
    for scenario, sets, title in CASES:
        for vehicle in VEHICLES:
            setups = [resolve(scenario, vehicle, m, sets=sets) for m in MODES]
            a = a_of[vehicle] if scenario == "fmvss126_swd" else None
            reports = compare(setups, out / f"{scenario}_{vehicle}", a, log=None)
            parts.append(compare_table(reports, f"{title} — {vehicle}").replace("### ", "#### ", 1))
    return parts


BRAKING = (("split_mu_braking", "Split-mu braking from 100 km/h (friction 0.2 left / 1.0 right), lane-keeping driver"),
           ("straight_braking", "Straight braking from 100 km/h on friction 1.0"))


LOCKED_REFERENCE_SHARE = 0.9       # `none`'s stop is the locked-wheel stop if all four wheels were locked this long


def braking_tables(out: Path) -> list[str]:
    """Each stop's figures per mode (hil.kpi.braking): the targets are at most 10 deg of heading change, 1 m of
    lateral deviation and 1.3 x the ideal stopping distance for the mean friction. On a straight stop, `none`
    (no ABS) locks its wheels: its stop, with the same pedal on the same car, is the locked-wheel stop each mode's
    is compared with; the static-load formula beside it leaves out the pedal's build-up and the load transfer."""
    from .compare import compare
    parts = []
    for scenario, title in BRAKING:
        lines = [f"#### {title}", "", "| vehicle | mode | stopping distance (m) | ratio to ideal | wheels locked (%) |"
                 " locked-wheel stop (m) | vs locked | static-load formula (m) | heading change (deg) |"
                 " lateral deviation (m) | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for vehicle in VEHICLES:
            reports = compare([resolve(scenario, vehicle, m) for m in MODES], out / f"{scenario}_{vehicle}",
                              None, log=None)
            locked = locked_stop(reports)
            for r in reports:
                lines.append(braking_row(vehicle, r, locked))
        parts.append("\n".join(lines) + "\n")
    return parts


def locked_stop(reports: list[dict]) -> float | None:
    """`none`'s stopping distance if it stopped straight on locked wheels, else None (no locked reference)."""
    b = next(r["braking"] for r in reports if r["mode"] == "none")
    straight = b["heading_change_deg"] <= BRAKING_MAX_HEADING_DEG and b["lateral_deviation_m"] <= BRAKING_MAX_LATERAL_M
    if b["stopping_distance_m"] is None or not straight or b.get("locked_share", 0.0) < LOCKED_REFERENCE_SHARE:
        return None
    return b["stopping_distance_m"]


def braking_row(vehicle: str, r: dict, locked: float | None = None) -> str:
    """One stop's row of the braking table; the numbers through hil.fmt.num (no -0.00)."""
    b = r["braking"]
    dist = "not stopped" if b["stopping_distance_m"] is None else num(b["stopping_distance_m"], "{:.1f}")
    verdict = {True: "pass", False: "FAIL", None: "not evaluated"}[b["pass"]]
    versus = "" if locked is None or b["stopping_distance_m"] is None else \
        num((b["stopping_distance_m"] / locked - 1) * 100, "{:+.1f} %")
    cells = (vehicle, r["mode"], dist, num(b["stopping_distance_ratio"], none=""),
             locked_percent(b, none=""), num(locked, "{:.1f}", none=""), versus,
             num(b.get("locked_wheel_stopping_distance_m"), "{:.1f}", none=""), num(b["heading_change_deg"], "{:.1f}"),
             num(b["lateral_deviation_m"]), verdict)
    return "| " + " | ".join(cells) + " |"


def fmvss_table(out: Path) -> tuple[str, dict]:
    lines = ["#### FMVSS 126 procedure (`python -m hil fmvss126 --vehicle V --modes "
             + ",".join(MODES) + "`)",
             "A from the slowly increasing steer at 0.3 g; the series from 1.5 A in 0.5 A steps to max(6.5 A, 270 deg),"
             " first steer to the left.", "",
             "| vehicle | A (deg) | runs | " + " | ".join(MODES) + " |", "|---|---|---|" + "---|" * len(MODES)]
    a_of = {}
    for vehicle in VEHICLES:
        cells, a, n = [], None, 0
        for m in MODES:
            r = procedure(vehicle, m, out / f"fmvss126_{vehicle}" / m)
            a, n = r["A_deg"], len(r["runs"])
            failed = [x for x in r["runs"] if not x["pass"]]
            if not failed:
                cells.append("pass")
            else:
                first = failed[0]
                why = "rolls over" if first.get("fail_reason") else "fails"
                cells.append(f"FAIL ({len(failed)} of {n}; {why} from {first['amplitude_deg']:.0f} deg ="
                             f" {first['amplitude_A']:.1f} A)")
        a_of[vehicle] = a
        lines.append(f"| {vehicle} | {a:.1f} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n", a_of


def search_table(lo: float = 40.0, hi: float = 85.0) -> str:
    n = int(hi - lo) + 1
    lines = [f"#### ISO 3888-2: highest entry speed that passes (`python -m hil search --vehicle V --low {lo:g}"
             f" --high {hi:g}`)",
             f"A 1 km/h scan from {lo:g} to {hi:g} km/h (in brackets how many of the {n} speeds passed).", "",
             "| vehicle | " + " | ".join(MODES) + " |", "|---|" + "---|" * len(MODES)]
    for vehicle in VEHICLES:
        r = scan(vehicle, list(MODES), lo, hi)
        cells = [("none" if r[m]["max_pass_kmh"] is None else f"{r[m]['max_pass_kmh']:.0f}")
                 + f" ({len(r[m]['passed_kmh'])})" for m in MODES]
        lines.append(f"| {vehicle} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def campaign_table(out: Path) -> str:
    spec = Path(__file__).resolve().parents[1] / "campaigns" / "standard.toml"
    code = run_campaign(CampaignConfig(spec, out / "standard"), log=lambda *a: None)
    if code != 0:
        raise RuntimeError(f"the standard campaign ended with {code}")
    md = (out / "standard" / "summary.md").read_text()
    body = md[md.index("## yaw-rate RMS error"):md.index("## Worst cases")]
    return ("#### The standard campaign (`python -m hil campaign campaigns/standard.toml`)\n\n"
            + body.replace("## ", "##### "))


def build(out: Path) -> str:
    fmvss, a_of = fmvss_table(out)
    parts = [*comparisons(out, a_of), *braking_tables(out), fmvss, search_table(), campaign_table(out)]
    return "\n".join(parts)


def markers_missing(path: str | Path, begin: str = BEGIN, end: str = END) -> str | None:
    """Why `path` cannot take a table between `begin` and `end` (None when it can): checked before a long run."""
    p = Path(path)
    if not p.is_file():
        return f"{p}: no such file"
    text = p.read_text()
    return None if begin in text and end in text else f"{p}: no {begin} ... {end} markers"


def replace_between(text: str, body: str, begin: str = BEGIN, end: str = END) -> str:
    """`text` with what lies between the markers `begin` and `end` replaced by `body`."""
    if begin not in text or end not in text:
        raise ValueError(f"the README has no {begin} ... {end} section")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{body}\n{end}{tail}"


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m hil.tables", description=__doc__.splitlines()[0],
                                 formatter_class=Formatter)
    ap.add_argument("--readme", help="rewrite the tables in this README (default: print them)")
    ap.add_argument("--out", default="runs/tables", help="where the runs go")
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    if a.readme and (why := markers_missing(a.readme)):
        ap.error(f"--readme {why}")        # before the runs, not after them
    body = build(Path(a.out))
    if a.readme:
        p = Path(a.readme)
        p.write_text(replace_between(p.read_text(), body))
        print(f"rewrote the results tables in {p}")
    else:
        sys.stdout.write(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
