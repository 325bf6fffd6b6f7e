"""Command line of the plant: `simulate` (open loop), `params` (resolved parameters), `serve` (HIL process)."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from typedtoml import ConfigError, builtin_names, parse_sets, split_sets

from .derived import derive
from .params import VEHICLE_DIR, load_vehicle
from .plant import DEFAULT_STEP_S
from .scenario import SCENARIO_DIR, load_scenario


def cmd_simulate(a) -> int:
    from .signals import truth_columns, write_csv
    from .simulate import simulate, warm_up
    from .summary import summarise
    o = split_sets(parse_sets(a.set), only=("scenario", "vehicle"))
    veh = load_vehicle(a.vehicle, o.vehicle)
    sc = load_scenario(a.scenario, o.scenario)
    warm_up()
    t0 = time.perf_counter()
    run = simulate(sc, veh, a.step, a.record)
    elapsed = time.perf_counter() - t0
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    cols = truth_columns(run.rec)
    write_csv(out / "truth.csv", cols)
    summary = {"scenario": sc.name, "scenario_file": sc.source_file, "vehicle": veh.name,
               "vehicle_file": veh.source_file, "step_s": a.step, "steps": run.n_steps,
               "wall_time_s": elapsed, "real_time_factor": sc.duration_s / elapsed, **summarise(cols)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"{sc.name} on {veh.name}: {run.n_steps} steps of {a.step * 1e3:g} ms in {elapsed * 1e3:.1f} ms"
          f" ({summary['real_time_factor']:.0f}x real time)")
    for key in ("peak_yaw_rate_radps", "peak_sideslip_deg", "peak_lat_accel_mps2", "final_speed_kmh", "spun"):
        print(f"  {key:24s} {summary[key]:.3f}" if not isinstance(summary[key], bool) else
              f"  {key:24s} {summary[key]}")
    print(f"wrote {out / 'truth.csv'} and {out / 'summary.json'}")
    return 0


def cmd_params(a) -> int:
    veh = load_vehicle(a.vehicle, split_sets(parse_sets(a.set)).vehicle)
    from dataclasses import asdict
    out = {"vehicle_file": veh.source_file, "parameters": asdict(veh.spec),
           "front_tyre": asdict(veh.front_tyre), "rear_tyre": asdict(veh.rear_tyre),
           "derived": derive(veh).as_dict()}
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m plant_sim", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    vehicles, scenarios = ", ".join(builtin_names(VEHICLE_DIR)), ", ".join(builtin_names(SCENARIO_DIR))
    s = sub.add_parser("simulate", help="run a scenario open loop and write truth.csv and summary.json")
    s.add_argument("--scenario", required=True, help=f"built-in name ({scenarios}) or a TOML file")
    s.add_argument("--vehicle", default="sedan", help=f"built-in name ({vehicles}) or a TOML file")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--step", type=float, default=DEFAULT_STEP_S, help="fixed step, s (default 0.001)")
    s.add_argument("--record", type=float, default=0.01, help="recording interval, s (default 0.01)")
    s.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key (steering.amplitude_deg=180) or a vehicle key (vehicle.body.mass_kg=1600)")
    s.set_defaults(func=cmd_simulate)
    p = sub.add_parser("params", help="print the resolved vehicle parameters and derived values as JSON")
    p.add_argument("--vehicle", default="sedan", help=f"built-in name ({vehicles}) or a TOML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a vehicle key (vehicle.KEY)")
    p.set_defaults(func=cmd_params)
    from .serve import add_parser as add_serve       # python-can only when the command line is built
    add_serve(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, ValueError, FloatingPointError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
