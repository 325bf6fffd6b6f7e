"""A finished in-process run into its recording: the plant's, the ECU's and the harness's shares, each in its own
file of the run directory (plant.rrd, ecu.rrd, hil.rrd) under one recording id, or streamed to a live viewer.
The harness's share carries the default blueprint, the run's events and its report."""
from __future__ import annotations

import json

from ecu.rrlog_ecu import log_rows
from plant_sim.rrlog_plant import log_run
from rrlog import Target
from rrlog.timing import health_entities

from .recording import FILES, Logging, live      # noqa: F401  (how runs are recorded, where they were)

BLUEPRINT = "hil.blueprint:build"


def run_name(setup) -> str:
    return f"{setup.scenario.name} on {setup.vehicle.name}, {setup.mode}"


def harness_recorder(target: Target, name: str):
    """The harness's own share (hil.rrd): its events and report, and the default blueprint. In-line: the
    harness has no real-time loop. A bus run opens it next to the processes it starts with target.argv()."""
    return target.recorder("hil", inline=True, blueprint=BLUEPRINT, name=name)


def log_inproc(target: Target, setup, loop, report: dict) -> None:
    end = float(loop.run.rec.t[-1]) if len(loop.run.rec.t) else 0.0
    with harness_recorder(target, run_name(setup)) as hil:
        hil.event(0.0, f"in-process run: {run_name(setup)}, recording {target.recording_id}")
        with target.recorder("plant", inline=True) as plant:
            log_run(plant, loop.run, setup.tuning.period_s)
            plant.scalars(end, health_entities("plant", loop.health.get("plant", {})))
        with target.recorder("ecu", inline=True) as ecu:
            log_rows(ecu, loop.ecu_rows)
            ecu.scalars(end, health_entities("ecu", loop.health.get("ecu", {})))
        hil.event(end, f"run done: {len(loop.run.rec.t)} plant samples, {len(loop.ecu_rows)} ECU cycles")
        log_report(hil, report)


def log_report(hil, report: dict) -> None:
    """The run's report (report.json) as a document beside the harness's events."""
    hil.document("hil/report", "```json\n" + json.dumps(report, indent=2) + "\n```")
