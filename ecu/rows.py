"""One row of ecu.csv per ECU cycle: commands, fault flags and the cycle's log, in SI units, the columns named
from their declarations (ecu.signals).

With a recording, the ECU process leaves ecu.csv to the recording's writer process (`csv_spec`): the rows it
already puts into the ECU table's ring go to the file as well, off the loop, and a killed ECU's file is complete
once that writer has finished (rrlog.csv_rows). Without one, RowWriter appends row by row in the loop and flushes
each. Both write the same bytes as csv.DictWriter for numbers and bools (str() of each, no quoting, "\r\n").
"""
from __future__ import annotations

import csv
from pathlib import Path

from common.layout import columns_of
from common.outfiles import GuardedFile
from rrlog.csv_rows import LINE_END, CsvSpec

from .signals import COMMAND_COLUMNS, FAULT_NAMES, LOG_NAMES, CycleLog, Outputs

# a cycle's values after its time: the columns of ecu.csv and of the recording's ECU table
_COMMANDS = tuple(f.column(w) for f, w in COMMAND_COLUMNS)
_FLAGS = (*(f"fault_{n}" for n in FAULT_NAMES), "degraded")
FIELDS = (*_COMMANDS, *_FLAGS, *(f.column() for f, _ in columns_of(CycleLog)))
HEADER = ("time_s", *FIELDS)
FLAG_INDEXES = tuple(range(len(_COMMANDS), len(_COMMANDS) + len(_FLAGS)))     # of FIELDS: True/False in ecu.csv


def output_values(o: Outputs) -> list:
    """The values of FIELDS: the fault flags stay bools (True/False in ecu.csv), the log is floats."""
    c, f, log = o.commands, o.faults, o.log
    return [c.afs_cmd, *c.pressure_cmd, *c.pressure_ctl, *(getattr(f, n) for n in FAULT_NAMES), o.degraded,
            *(float(getattr(log, n)) for n in LOG_NAMES)]


def csv_spec(path: str | Path, append: bool = False) -> CsvSpec:
    """ecu.csv as the recording's writer process writes it from the ECU table's rows: the same bytes as
    RowWriter's."""
    return CsvSpec(str(path), HEADER, FLAG_INDEXES, append)


def ecu_row(t: float, o: Outputs) -> dict:
    return {"time_s": t, **dict(zip(FIELDS, output_values(o)))}


class RowWriter:
    """csv.DictWriter that writes the header with the first row; `append` continues an existing file."""

    def __init__(self, path: str | Path, append: bool = False):
        self.path, self.append = Path(path), append
        self._f: GuardedFile | None = None
        self._w: csv.DictWriter | None = None
        self._header_done = False
        if not append:
            self._open()

    def _open(self) -> None:
        """A successor's file (a restarted ECU's, which may have stood by while its predecessor wrote) is opened
        with its first row: only then is it known whether the header is written."""
        self._header_done = self.append and self.path.exists() and self.path.stat().st_size > 0
        # a failed write names the file and marks it incomplete (common.outfiles)
        self._f = GuardedFile(self.path, "a" if self.append else "w", newline="", buffering=1)

    def write(self, row: dict) -> None:
        if self._f is None:
            self._open()
        if self._w is None:
            self._w = csv.DictWriter(self._f, fieldnames=list(row))
            if not self._header_done:
                self._w.writeheader()
        self._w.writerow(row)
        self._f.flush()

    def write_values(self, t: float, values: list) -> None:
        """ecu_row(t, o)'s row from t and output_values(o) (floats and bools only: nothing csv would quote)."""
        if self._f is None:
            self._open()
        if not self._header_done:
            self._f.write(",".join(HEADER) + LINE_END)
            self._header_done = True
        self._f.write(",".join(map(str, (t, *values))) + LINE_END)
        self._f.flush()

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
