"""Logging to rerun from the plant, the ECU and the harness: one recording per run, one file per process.

`Recorder` (recorder.py) is what a process holds; `Target` (target.py) is what the harness hands out. The
mappings from a process's rows to entities live with the process (`plant_sim/rrlog_entities.py`,
`ecu/rrlog_entities.py`), so neither package imports the other.
"""
from .csv_rows import CsvSpec, wait_written
from .recorder import APP_ID, NullRecorder, Recorder, Table
from .target import DEFAULT_LIVE, Target, add_arguments, from_args, loopback_address, new_recording_id, recorder_for

__all__ = ["APP_ID", "CsvSpec", "DEFAULT_LIVE", "NullRecorder", "Recorder", "Table", "Target", "add_arguments",
           "from_args", "loopback_address", "new_recording_id", "recorder_for", "wait_written"]
