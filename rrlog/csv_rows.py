"""A table's rows as a CSV file written by the log writer process, so that the loop which made the rows neither
formats nor writes them (ecu.csv).

Each row is its sim time and its values, as csv.DictWriter writes numbers and bools: str() of each, no quoting,
"\\r\\n"; the `flags` columns, 0/1 in the ring, as False/True. Each drained block is written and flushed at once,
so a killed loop's file is complete up to its last row once its writer has finished. While it writes, the writer
holds an exclusive lock on the file: a successor appending to it (a restarted ECU's writer) takes its turn, and a
reader waits with `wait_written` until the file is whole. Rows the writer could not take in time (overwritten in
the ring) make the file incomplete: it is renamed NAME.incomplete and the error names it.
"""
from __future__ import annotations

import fcntl
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from collections.abc import Callable

from common.outfiles import GuardedFile, OutputError, mark_incomplete, output_error

LINE_END = "\r\n"           # csv's default line terminator
LOCK_WAIT_S = 30.0          # a predecessor's writer finishes within a second of its process' end
POLL_S = 0.01


@dataclass(frozen=True)
class CsvSpec:
    path: str
    header: tuple[str, ...]         # the time column's name, then one per value
    flags: tuple[int, ...] = ()     # value columns written False/True
    append: bool = False            # continue an existing file (no second header)


def _lock(fd: int, kind: int, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while True:
        try:
            fcntl.flock(fd, kind | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            if time.monotonic() >= end:
                return False
            time.sleep(POLL_S)


def wait_written(path: str | Path, timeout_s: float = LOCK_WAIT_S) -> bool:
    """Wait until no writer holds `path` (its rows are all on the file); True at once if it does not exist."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return True
    try:
        return _lock(fd, fcntl.LOCK_SH, timeout_s)
    finally:
        os.close(fd)                # and with it the lock


class CsvRows:
    def __init__(self, spec: CsvSpec, lock_wait_s: float = LOCK_WAIT_S,
                 on_failure: Callable[[OutputError], None] | None = None):
        """`on_failure` is called once with the OutputError when the file fails (as rrdfile.RrdFile's)."""
        self.path = Path(spec.path)
        self.flags = spec.flags
        self.on_failure = on_failure
        self.failed: OutputError | None = None
        try:
            self._lock_fd = os.open(self.path, os.O_WRONLY | os.O_CREAT, 0o644)
        except OSError as e:
            raise output_error(self.path, e) from None
        if not _lock(self._lock_fd, fcntl.LOCK_EX, lock_wait_s):
            os.close(self._lock_fd)
            raise OutputError(f"{self.path}: still being written by another process after {lock_wait_s:g} s")
        has_rows = spec.append and self.path.stat().st_size > 0
        # opened only once locked: "w" must not truncate what a predecessor is still writing
        try:
            self._f = GuardedFile(self.path, "a" if spec.append else "w", newline="")
        except OutputError:
            self._unlock()
            raise
        if not has_rows:
            self._guarded(self._f.write, ",".join(spec.header) + LINE_END)

    def write(self, block: np.ndarray) -> None:
        """Rows as the ring holds them: sim time, wall time, the values."""
        if self.failed is not None or not len(block):
            return
        times, values = block[:, 0].tolist(), block[:, 2:].tolist()
        lines = []
        for t, v in zip(times, values):
            for i in self.flags:
                v[i] = v[i] != 0.0
            lines.append(",".join(map(str, (t, *v))))
        self._guarded(self._f.write, LINE_END.join(lines) + LINE_END)
        self._guarded(self._f.flush)

    def lost(self, rows: int) -> None:
        """`rows` rows were overwritten before they were taken: the file is not the run's."""
        self.abandon(f"{rows} rows were overwritten before they were written (its writer fell behind)")
        if self.on_failure is not None:
            self.on_failure(self.failed)

    def abandon(self, why: str) -> None:
        """Close it unfinished, marked NAME.incomplete, `failed` naming it and why."""
        if self.failed is None:
            try:
                self._f.close()
            except OutputError:
                pass
            mark_incomplete(self.path)
            self.failed = OutputError(f"{self.path}: incomplete ({why})")    # said by the caller, as it goes
        self._unlock()

    def close(self) -> None:
        if self.failed is None:
            self._guarded(self._f.close)
        self._unlock()

    def _guarded(self, op, *args) -> None:
        try:
            op(*args)
        except OutputError as e:                # the file is already closed and marked incomplete
            self._fail(e)
            self._unlock()

    def _fail(self, e: OutputError) -> None:
        self.failed = e
        if self.on_failure is not None:
            self.on_failure(e)

    def _unlock(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None
