"""A campaign spec (TOML) and the cases it expands to.

    name = "standard"
    modes = ["none", "afs", "esp", "parallel", "integrated"]
    time_limit_s = 120                  # wall clock per run; a run over it is a row with its error

    [variants.loaded]                   # vehicle variants, relative to each vehicle's own values
    scale = { "body.mass_kg" = 1.2 }    # times the vehicle's value
    add = { "body.cg_height_m" = 0.05 } # plus
    sets = { "sensors.seed" = 3 }       # set to (vehicle keys)

    [[family]]                          # one manoeuvre family
    name = "swd"
    scenario = "fmvss126_swd"           # built-in name or a TOML file (relative to the spec)
    vehicles = ["sedan", "suv"]
    variants = ["nominal", "loaded"]    # "nominal" is always defined; default: every variant
    modes = [...]                       # default: the campaign's
    sets = { duration_s = 6.5 }         # any --set key, for every case
    fmvss_a = true                      # find A per vehicle and variant (slowly increasing steer); the grid may
                                        # then give amplitudes as multiples of it ("steering.amplitude_A")
    [family.grid]                       # every combination, in the order written
    "steering.amplitude_deg" = [90.0, 180.0, 270.0]
    "road.mu" = [1.0, 0.6, 0.3]
    [family.sample]                     # seeded random draws, each combined with every grid point
    count = 10
    seed = 1
    "road.mu" = { uniform = [0.2, 1.0] }           # or { normal = [mean, sd] }, { choice = [a, b, ...] }

A case is a scenario, a vehicle and its variant, a tuning and the resolved overrides (variants turned into absolute
vehicle values); its id is a hash of exactly those, so the same spec gives the same cases and ids whatever runs
them. Every error names the spec file and the key.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import random
from dataclasses import dataclass, field
from pathlib import Path

from ecu.modes import MODES
from plant_sim.params import VEHICLE_DIR
from plant_sim.scenario import SCENARIO_DIR
from typedtoml import ConfigError, read_toml, resolve

NOMINAL = "nominal"
AMPLITUDE_A = "steering.amplitude_A"
DISTRIBUTIONS = ("uniform", "normal", "choice")
SAMPLE_DECIMALS = 4                     # drawn values are rounded, so the reproducing command is short and exact


@dataclass(frozen=True)
class Variant:
    name: str
    description: str = ""
    scale: dict = field(default_factory=dict)
    add: dict = field(default_factory=dict)
    sets: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Family:
    name: str
    scenario: str
    vehicles: tuple[str, ...]
    variants: tuple[str, ...]
    modes: tuple[str, ...]
    sets: dict
    grid: dict
    sample: dict | None
    fmvss_a: bool = False


@dataclass(frozen=True)
class Spec:
    path: Path
    name: str
    description: str
    modes: tuple[str, ...]
    tuning: str
    time_limit_s: float
    variants: dict
    families: tuple[Family, ...]


@dataclass(frozen=True)
class Case:
    """One setting to run in every mode of its family."""
    family: str
    scenario: str                      # as the spec names it
    scenario_path: str                 # where it is, for running
    vehicle: str
    variant: str
    tuning: str
    sets: tuple                        # (key, value) pairs, sorted: scenario keys, vehicle.*, ecu.*
    a_deg: float | None = None         # FMVSS 126's A for this vehicle, when the family finds it
    modes: tuple[str, ...] = field(default=(), compare=False)      # the family's; not part of the setting

    def settings(self) -> dict:
        return {"scenario": self.scenario, "vehicle": self.vehicle, "tuning": self.tuning,
                "sets": [[k, v] for k, v in self.sets], "a_deg": self.a_deg}

    @property
    def id(self) -> str:
        text = json.dumps(self.settings(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha1(text.encode()).hexdigest()[:12]


def load_spec(path: str | Path) -> Spec:
    path = Path(path)
    data = read_toml(path)
    _known(data, path, "", ("name", "description", "modes", "tuning", "time_limit_s", "variants", "family"))
    modes = _modes(data.get("modes", list(MODES)), path, "modes")
    limit = data.get("time_limit_s", 300.0)
    if not isinstance(limit, (int, float)) or isinstance(limit, bool) or not limit > 0:
        raise ConfigError(path, "time_limit_s", f"expected a positive number of seconds, got {limit!r}")
    variants = {NOMINAL: Variant(NOMINAL, "the vehicle as its file says")}
    for name, v in _table(data.get("variants", {}), path, "variants").items():
        variants[name] = _variant(name, v, path)
    families = data.get("family")
    if not isinstance(families, list) or not families:
        raise ConfigError(path, "family", "expected at least one [[family]] table")
    fams = tuple(_family(i, f, path, modes, variants) for i, f in enumerate(families))
    names = [f.name for f in fams]
    if len(set(names)) != len(names):
        raise ConfigError(path, "family", f"family names must differ, got {names}")
    return Spec(path, str(data.get("name", path.stem)), str(data.get("description", "")), modes,
                str(data.get("tuning", "default")), float(limit), variants, fams)


def _known(data: dict, path: Path, prefix: str, keys: tuple[str, ...]) -> None:
    for k in data:
        if k not in keys:
            raise ConfigError(path, f"{prefix}{k}", f"unknown key; expected one of: {', '.join(keys)}")


def _table(value, path: Path, key: str) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(path, key, f"expected a table, got {value!r}")
    return value


def _modes(value, path: Path, key: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not value:
        raise ConfigError(path, key, "expected a list of modes")
    for m in value:
        if m not in MODES:
            raise ConfigError(path, key, f"unknown mode {m!r}; known: {', '.join(MODES)}")
    return tuple(value)


def _numbers(table: dict, path: Path, key: str) -> dict:
    for k, v in table.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise ConfigError(path, f"{key}.{k}", f"expected a number, got {v!r}")
    return dict(table)


def _variant(name: str, v, path: Path) -> Variant:
    key = f"variants.{name}"
    v = _table(v, path, key)
    _known(v, path, key + ".", ("description", "scale", "add", "sets"))
    return Variant(name, str(v.get("description", "")), _numbers(_table(v.get("scale", {}), path, key + ".scale"),
                                                                     path, key + ".scale"),
                   _numbers(_table(v.get("add", {}), path, key + ".add"), path, key + ".add"),
                   dict(_table(v.get("sets", {}), path, key + ".sets")))


def _family(i: int, f, path: Path, modes: tuple[str, ...], variants: dict) -> Family:
    key = f"family[{i}]"
    f = _table(f, path, key)
    _known(f, path, key + ".", ("name", "scenario", "vehicles", "variants", "modes", "sets", "grid", "sample",
                                "fmvss_a"))
    if "scenario" not in f:
        raise ConfigError(path, f"{key}.scenario", "missing key (a built-in scenario name or a TOML file)")
    vehicles = f.get("vehicles", ["sedan"])
    if not isinstance(vehicles, list) or not vehicles:
        raise ConfigError(path, f"{key}.vehicles", "expected a list of vehicles")
    names = f.get("variants", list(variants))
    for n in names:
        if n not in variants:
            raise ConfigError(path, f"{key}.variants", f"unknown variant {n!r}; defined: {', '.join(variants)}")
    grid = _table(f.get("grid", {}), path, f"{key}.grid")
    for k, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(path, f"{key}.grid.{k}", "expected a non-empty list of values")
    sample = f.get("sample")
    if sample is not None:
        sample = _sample(_table(sample, path, f"{key}.sample"), path, f"{key}.sample")
    fam = Family(str(f.get("name", f"family{i}")), str(f["scenario"]), tuple(vehicles), tuple(names),
                 _modes(f["modes"], path, f"{key}.modes") if "modes" in f else modes,
                 dict(_table(f.get("sets", {}), path, f"{key}.sets")), dict(grid), sample, bool(f.get("fmvss_a")))
    if AMPLITUDE_A in grid and not fam.fmvss_a:
        raise ConfigError(path, f"{key}.grid.{AMPLITUDE_A}", "amplitudes in A need fmvss_a = true")
    return fam


def _sample(s: dict, path: Path, key: str) -> dict:
    count, seed = s.get("count"), s.get("seed", 0)
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise ConfigError(path, f"{key}.count", f"expected a positive integer, got {count!r}")
    out = {"count": count, "seed": seed, "keys": {}}
    for k, d in s.items():
        if k in ("count", "seed"):
            continue
        d = _table(d, path, f"{key}.{k}")
        if len(d) != 1 or next(iter(d)) not in DISTRIBUTIONS:
            raise ConfigError(path, f"{key}.{k}", f"expected one of {{uniform = [lo, hi]}}, {{normal = [mean, sd]}}"
                                                  f", {{choice = [...]}}; got {d!r}")
        kind, args = next(iter(d.items()))
        if not isinstance(args, list) or (kind != "choice" and len(args) != 2) or not args:
            raise ConfigError(path, f"{key}.{k}.{kind}", f"expected a list of two numbers, got {args!r}")
        out["keys"][k] = (kind, tuple(args))
    if not out["keys"]:
        raise ConfigError(path, key, "a sample needs at least one key to draw")
    return out


def draws(sample: dict) -> list[dict]:
    """The sample's draws, in order, from its seed."""
    rng = random.Random(sample["seed"])
    out = []
    for _ in range(sample["count"]):
        d = {}
        for k, (kind, args) in sample["keys"].items():
            if kind == "uniform":
                d[k] = round(rng.uniform(*args), SAMPLE_DECIMALS)
            elif kind == "normal":
                d[k] = round(rng.gauss(*args), SAMPLE_DECIMALS)
            else:
                d[k] = rng.choice(args)
        out.append(d)
    return out


def scenario_path(spec: Spec, scenario: str) -> str:
    """A built-in name, or a file relative to the spec (errors name the spec)."""
    p = Path(scenario)
    if p.suffix == ".toml" or len(p.parts) > 1:
        p = p if p.is_absolute() else spec.path.parent / p
        return str(resolve(p, SCENARIO_DIR, "scenario"))
    return str(resolve(scenario, SCENARIO_DIR, "scenario"))


def vehicle_sets(vehicle: str, variant: Variant) -> dict:
    """A variant as absolute vehicle overrides (`vehicle.KEY`: value) from the vehicle file's own values."""
    data = read_toml(resolve(vehicle, VEHICLE_DIR, "vehicle"))
    out = {}
    for key, factor in variant.scale.items():
        out[f"vehicle.{key}"] = _get(data, key, vehicle) * factor
    for key, delta in variant.add.items():
        out[f"vehicle.{key}"] = out.get(f"vehicle.{key}", _get(data, key, vehicle)) + delta
    out.update({f"vehicle.{k}": v for k, v in variant.sets.items()})
    return out


def _get(data: dict, dotted: str, vehicle: str) -> float:
    node = data
    for k in dotted.split("."):
        if not isinstance(node, dict) or k not in node:
            raise ConfigError(f"vehicle {vehicle}", dotted, "a variant scales or adds to a key the file does not have")
        node = node[k]
    if not isinstance(node, (int, float)) or isinstance(node, bool):
        raise ConfigError(f"vehicle {vehicle}", dotted, f"not a number ({node!r}); a variant can only scale numbers")
    return float(node)


def points(family: Family) -> list[dict]:
    """The family's grid points, each with every sample draw (one empty point without either)."""
    keys = list(family.grid)
    grid = [dict(zip(keys, combo)) for combo in itertools.product(*(family.grid[k] for k in keys))] or [{}]
    if family.sample is None:
        return grid
    return [{**g, **d} for g in grid for d in draws(family.sample)]


def expand(spec: Spec, a_of=None) -> list[Case]:
    """Every case of the spec, in the spec's order. `a_of(vehicle, variant)` gives FMVSS 126's A where a family
    asks for it."""
    cases, seen = [], set()
    for fam in spec.families:
        where = scenario_path(spec, fam.scenario)
        for vehicle in fam.vehicles:
            for vname in fam.variants:
                vsets = vehicle_sets(vehicle, spec.variants[vname])
                a_deg = a_of(vehicle, vname) if fam.fmvss_a and a_of is not None else None
                for point in points(fam):
                    sets = {**fam.sets, **vsets, **point}
                    if AMPLITUDE_A in sets:
                        if a_deg is None:
                            raise ValueError(f"{spec.path}: family {fam.name}: amplitudes in A without A")
                        sets["steering.amplitude_deg"] = round(sets.pop(AMPLITUDE_A) * a_deg, 3)
                    case = Case(fam.name, fam.scenario, where, vehicle, vname, spec.tuning,
                                tuple(sorted(sets.items())), a_deg, fam.modes)
                    if case.id not in seen:             # two families may name the same setting once
                        seen.add(case.id)
                        cases.append(case)
    return cases
