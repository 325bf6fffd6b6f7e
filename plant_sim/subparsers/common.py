"""Arguments the plant's subcommands share: the scenario, the vehicle and the --set overrides."""
from __future__ import annotations

from typedtoml import Overrides, builtin_names, parse_sets, split_sets

from ..params import VEHICLE_DIR
from ..scenario import SCENARIO_DIR

PLANT_SETS = ("scenario", "vehicle")         # the plant takes scenario keys and vehicle.KEY, not ecu.KEY


def add_scenario(parser) -> None:
    parser.add_argument("--scenario", required=True,
                        help=f"built-in name ({', '.join(builtin_names(SCENARIO_DIR))}) or a TOML file")


def add_vehicle(parser) -> None:
    parser.add_argument("--vehicle", default="sedan",
                        help=f"built-in name ({', '.join(builtin_names(VEHICLE_DIR))}) or a TOML file")


def add_sets(parser, help_: str) -> None:
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", help=help_)


def plant_sets(items: list[str] | None) -> Overrides:
    """The --set items, parsed and split; an ecu.KEY is an error."""
    return split_sets(parse_sets(items), only=PLANT_SETS)
