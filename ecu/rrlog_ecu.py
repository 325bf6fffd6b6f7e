"""The ECU's logging: `EcuLog` at the edge of the ECU process's loop, `log_rows` for a finished run.

    log = EcuLog(target.recorder("ecu"))                              # or rrlog.recorder_for(target, "ecu")
    while running:
        late = time.perf_counter() - deadline
        t0 = time.perf_counter()
        out = core.step(inputs)
        log.add(t, out, lateness_s=late, compute_s=time.perf_counter() - t0)
        log.health(t, parser.health)                                 # rate-limited inside
    log.close()

A row is the commands, the fault flags and the core's LOG_KEYS (the columns of ecu.csv); `add` takes the
Outputs themselves or such a row. The entity mapping is in `rrlog_entities.py`, which only the writer imports.
"""
from __future__ import annotations

import numpy as np

from rrlog.csv_rows import CsvSpec
from rrlog.node_log import NodeLog

from .rows import FIELDS, output_values
from .signals import Outputs

ECU_MAPPING = "ecu.rrlog_entities:Ecu"


class EcuLog(NodeLog):
    """The ECU's share of a run's recording. With a NullRecorder (logging off) every call returns at once."""

    def __init__(self, recorder, csv: CsvSpec | None = None):
        """`csv` (rows.csv_spec): the recording's writer process also writes ecu.csv from the table's rows."""
        super().__init__(recorder, "ecu")
        if not self.on:
            return
        self.rows = recorder.table("ecu", len(FIELDS), ECU_MAPPING, csv=csv)
        recorder.sync()                         # the writer's start-up is done before the loop starts

    def add(self, t: float, out: Outputs | dict, lateness_s: float | None = None,
            compute_s: float | None = None) -> None:
        """One ECU cycle at sim time t: its Outputs (or an ecu.csv row), and its lateness and compute time."""
        if not self.on:
            return
        self.rows.add(t, output_values(out) if isinstance(out, Outputs) else [out[k] for k in FIELDS])
        if lateness_s is not None or compute_s is not None:
            self.loop_timing(t, lateness_s, compute_s)

    def add_values(self, t: float, values: list) -> None:
        """One ECU cycle from its output_values (computed once for ecu.csv and the recording)."""
        if self.on:
            self.rows.add(t, values)


def log_rows(recorder, rows: list[dict]) -> None:
    """A finished run's ECU rows (ecu.csv's) in one go: one chunk per entity."""
    log = EcuLog(recorder)
    if log.on and rows:
        log.rows.add_block(np.array([r["time_s"] for r in rows]),
                           np.array([[r[k] for k in FIELDS] for r in rows], dtype=float))
