"""`python -m plant_sim params`: the resolved vehicle parameters and derived values as JSON."""
from __future__ import annotations

import json
import sys
from dataclasses import asdict

from typedtoml import parse_sets, split_sets

from ..derived import derive
from ..params import load_vehicle
from .common import add_sets, add_vehicle


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("params", help="print the resolved vehicle parameters and derived values as JSON",
                              description=__doc__)
    add_vehicle(p)
    add_sets(p, "override a vehicle key (vehicle.KEY)")
    p.set_defaults(func=params_command)


def params_command(a) -> int:
    veh = load_vehicle(a.vehicle, split_sets(parse_sets(a.set)).vehicle)     # other keys are not the vehicle's
    out = {"vehicle_file": veh.source_file, "parameters": asdict(veh.spec),
           "front_tyre": asdict(veh.front_tyre), "rear_tyre": asdict(veh.rear_tyre),
           "derived": derive(veh).as_dict()}
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0
