"""One closed-loop run: resolve the inputs, run, write truth.csv, ecu.csv and report.json, return the report."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from common.outfiles import write_whole
from dbc.secoc import AUTH_OFF, AUTH_ON, KEY_BYTES
from ecu.calibration import Tuning, load_tuning
from ecu.modes import MODES
from ecu.vehicle_model import VehicleModel
from ecu.rows import RowWriter
from node.args import make_dir
from plant_sim.derived import derive
from plant_sim.params import Vehicle, load_vehicle
from plant_sim.scenario import Scenario, handwheel_amplitude, load_scenario
from plant_sim.signals import truth_columns, write_csv
from typedtoml import ConfigError, split_sets

from . import kpi, standards
from .calibrate import vehicle_model, write_for
from .inproc import run_inproc


@dataclass(frozen=True)
class Setup:
    scenario: Scenario
    vehicle: Vehicle
    tuning: Tuning
    mode: str


def security_section(auth: str, plant: dict | None, ecus: list[dict]) -> dict:
    """report.json's `security`: whether frames are authenticated, and per receiving node the frames refused by
    kind and the security events (bursts of refused frames, dbc.secoc.Refusals)."""
    nodes = {"plant": plant, **{("ecu" if k == 0 else f"ecu_{k + 1}"): e for k, e in enumerate(ecus)}}
    events = sum(len(n["events"]) for n in nodes.values() if n)
    return {"auth": auth, "events": events, "nodes": nodes}


def resolve(scenario: str, vehicle: str, mode: str, tuning: str = "default", sets: dict | None = None) -> Setup:
    """`sets`: parsed --set overrides, split by typedtoml.split_sets (vehicle.*, ecu.*, the rest the scenario's)."""
    if mode not in MODES:
        raise ValueError(f"mode: '{mode}' is not one of {', '.join(MODES)}")
    o = split_sets(sets)
    sc = load_scenario(scenario, o.scenario)
    if sc.standard not in standards.STANDARDS:
        raise ConfigError(sc.source_file, "standard", f"unknown standard '{sc.standard}'; known: "
                                                      f"{', '.join(standards.STANDARDS)}")
    return Setup(sc, load_vehicle(vehicle, o.vehicle), load_tuning(tuning, o.ecu), mode)


def write_rows(path: Path, rows: list[dict]) -> None:
    w = RowWriter(path)
    for row in rows:
        w.write(row)
    w.close()


def header(setup: Setup) -> dict:
    return {"scenario": setup.scenario.name, "vehicle": setup.vehicle.name, "mode": setup.mode}


def amplitude(setup: Setup) -> float:
    """The handwheel amplitude (rad) the scenario's steering asks of this vehicle."""
    return handwheel_amplitude(setup.scenario, setup.vehicle, derive(setup.vehicle))


def report_for(setup: Setup, cols: dict, vm: VehicleModel, a_deg: float | None = None,
               ecu_rows: list[dict] | None = None) -> dict:
    """The KPIs of a run's truth columns; `vm` is the ECU's view of the vehicle (its reference model); `ecu_rows`
    (ecu.csv's) tell when the ECU flagged an injected sensor fault."""
    sc, veh = setup.scenario, setup.vehicle
    rep = {**header(setup), "kpi": kpi.general(cols, vm, kpi.KPI_REFERENCE, sc.steering.start_s,
                                               kpi.manoeuvre_end_s(cols, sc))}
    rep.update(standards.metrics(cols, sc, veh, amplitude(setup), a_deg))
    rep["rollover"] = kpi.rollover(cols)
    if ecu_rows:
        rep["sensor_flags"] = kpi.sensor_flags(sc, ecu_rows)
    if sc.sensor_faults:
        rep["sensor_fault"] = kpi.sensor_fault_response(sc, cols, ecu_rows or [])
    if rep["rollover"]["rolled_over"]:
        standards.fail_all(rep, f"rolled over at t = {rep['rollover']['time_s']:.2f} s")
    return rep


@dataclass
class Result:
    report: dict
    truth: dict
    ecu: list[dict]


def run_one(setup: Setup, out: Path | None = None, a_deg: float | None = None, log=None,
            deadline: float | None = None, auth: bool = True) -> Result:
    """`log` (a recording.Logging) records the run into `out` (plant.rrd, ecu.rrd, hil.rrd) or a live viewer;
    `deadline` (time.monotonic()) bounds its wall time (inproc.RunTimeLimit)."""
    if out is not None:
        make_dir(out)
        vm = write_for(setup.vehicle, out / "ecu_vehicle.toml")
    else:
        vm = vehicle_model(setup.vehicle)
    key = os.urandom(KEY_BYTES) if auth else None      # a fresh key per run (the frames' MACs are in no output)
    loop = run_inproc(setup.scenario, setup.vehicle, setup.mode, vm, setup.tuning, deadline, key)
    cols = truth_columns(loop.run.rec)
    rep = report_for(setup, cols, vm, a_deg, loop.ecu_rows)
    rep["health"] = loop.health
    rep["auth"] = AUTH_ON if auth else AUTH_OFF
    rep["security"] = security_section(rep["auth"], loop.security["plant"], loop.security["ecu"])
    if out is not None:
        write_csv(out / "truth.csv", cols)
        write_rows(out / "ecu.csv", loop.ecu_rows)
        write_whole(out / "report.json", json.dumps(rep, indent=2) + "\n")
    target = log.target(out) if log is not None else None
    if target is not None:
        from .rerun_log import log_inproc
        log_inproc(target, setup, loop, rep)
    return Result(rep, cols, loop.ecu_rows)
