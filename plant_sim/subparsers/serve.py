"""`python -m plant_sim serve`: the plant as a real-time (or lock-step) process on a CAN bus."""
from __future__ import annotations

from node.args import NodeArgs, add_node_arguments

from ..params import load_vehicle
from ..process import LOCKSTEP_WAIT_S
from ..scenario import load_scenario
from .common import add_scenario, add_sets, add_vehicle, plant_sets


def add_subparser(subparsers) -> None:
    s = subparsers.add_parser("serve", help="run the plant on a CAN bus against an ECU (real time or lock-step)",
                              description=__doc__)
    add_scenario(s)
    add_vehicle(s)
    add_sets(s, "scenario key or vehicle.KEY override")
    s.add_argument("--lockstep-wait", type=float, default=LOCKSTEP_WAIT_S,
                   help="lock-step: longest wait for a period's commands, s (then as if missing)")
    add_node_arguments(s, out_help="directory for truth.csv, recording.f64 and plant.json")
    s.set_defaults(func=serve_command)


def serve_command(a) -> int:
    from ..process import PlantConfig, PlantProcess
    o = plant_sets(a.set)
    scenario, vehicle = load_scenario(a.scenario, o.scenario), load_vehicle(a.vehicle, o.vehicle)
    node = NodeArgs.from_namespace(a)
    cfg = PlantConfig(bus=node.bus, clock=node.clock, out=node.make_out(), rt=node.rt, cpu=node.cpu,
                      wait_start=node.wait_start, lockstep_wait_s=a.lockstep_wait, target=node.target,
                      key=node.key(), peer_timeout_s=node.peer_timeout_s)
    return PlantProcess(scenario, vehicle, cfg).run()
