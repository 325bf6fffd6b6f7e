"""Recorder: one process's share of a run's recording, cheap enough to call at the edge of a real-time loop.

    rec = Recorder("plant", recording_id, path=run_dir / "plant.rrd")     # or live="127.0.0.1:9876"
    truth = rec.table("truth", width=3, mapping="mypkg.entities:Truth")
    while running:
        ...
        truth.add(t, yaw_rate, speed, roll)          # a few microseconds: one row into shared memory
    rec.close()                                      # or: with Recorder(...) as rec:

Every process of a run logs under the same application and recording id, each to its own file (or all to one
viewer), and rerun merges them into one recording. By default a writer process (`rrlog.writer`) does the rerun
work: the loop only writes rows into a shared-memory ring, never imports rerun, never blocks and makes no system
call per row; the writer drains the rings every `flush_s` and sends each block at once (one chunk per entity). If
the loop's process dies, even by SIGKILL, the writer still logs every row written and closes the file.
`inline=True` does the rerun work in the calling thread instead: for logging a finished run in one go.

A file that cannot be written (a full disk) is closed and renamed NAME.incomplete, and the writer says so in one line
on stderr (`error: NAME: could not be written (No space left on device)`). The loop is not held up: rows and
messages go on being taken and dropped. `error` is then the OutputError naming the file (known after a `sync` or
the close), and `close()` raises it, so the process can end with that line rather than a run that looks whole.

A table's `mapping` names ("module:attribute") a factory called with `params`; the object it makes has
`static()` -> [(entity, archetype)] logged once, and `columns(t, values)` -> [(entity, columns, rows)] for a
block of rows: columns a numpy array (a scalar series) or component columns (`rr.Archetype.columns(...)`), rows
None for all of them or an index array (see sink.Sink.block). It runs where the rerun work is done.
"""
from __future__ import annotations

import atexit
import pickle
import select
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from common.outfiles import OutputError
from common.timeouts import ENV, start_timeout

from .csv_rows import CsvSpec
from .privacy import rerun_env
from .ring import RingWriter

APP_ID = "chassis_hil"
INLINE_BATCH = 4096                 # rows an inline table holds before it sends them
RING_ROWS = 1 << 13                 # 8 s at 1 kHz: many flush periods of slack for the writer
START_TIMEOUT_S = 60.0


class Table:
    """Fixed-width rows: a sim time and `width` values. The wall-clock time of each row is taken on `add`."""

    def __init__(self, recorder: "Recorder", name: str, width: int, ring: RingWriter | None):
        self.recorder, self.name, self.width = recorder, name, width
        self.ring = ring
        self._end = width + 2
        if ring is None:
            self._buf = np.empty((INLINE_BATCH, width + 2))
            self._n = 0

    def add(self, t_s: float, *parts) -> None:
        """One row: `parts` are numbers and sequences (arrays, tuples) that together give `width` values."""
        row = self.ring.row() if self.ring is not None else self._buf[self._n]
        row[0] = t_s
        row[1] = time.time()
        o = 2
        for p in parts:
            if isinstance(p, (float, int)):
                row[o] = p
                o += 1
                continue
            try:
                k = len(p)
            except TypeError:                      # numpy scalars, bools
                row[o] = p
                o += 1
                continue
            row[o:o + k] = p
            o += k
        if o != self._end:
            raise ValueError(f"table '{self.name}': a row has {o - 2} values, the table {self.width}")
        if self.ring is not None:
            self.ring.commit()
        else:
            self._n += 1
            if self._n == INLINE_BATCH:
                self.flush()

    def add_block(self, t: np.ndarray, values: np.ndarray) -> None:
        """Many rows at once (n sim times, n x width values), without wall-clock times."""
        values = np.asarray(values, dtype=float).reshape(len(t), self.width)
        if self.ring is None:
            self.flush()
            self.recorder._sink.block(self.name, np.asarray(t, dtype=float), None, values)
            return
        step = self.ring.capacity // 2
        for i in range(0, len(t), step):
            for ti, vi in zip(t[i:i + step], values[i:i + step]):
                row = self.ring.row()
                row[0], row[1], row[2:] = ti, np.nan, vi
                self.ring.commit()
            self.recorder.sync()

    def flush(self) -> None:
        if self.ring is None and self._n:
            b = self._buf[:self._n]
            self.recorder._sink.block(self.name, b[:, 0].copy(), b[:, 1].copy(), b[:, 2:].copy())
            self._n = 0


class Recorder:
    def __init__(self, process: str, recording_id: str, *, path: str | Path | None = None, live: str | None = None,
                 application_id: str = APP_ID, blueprint: str | None = None, name: str | None = None,
                 inline: bool = False, flush_s: float = 0.25):
        """`process` prefixes this process's events; `path` is its .rrd file, or `live` a viewer's host:port;
        `blueprint` ("module:attribute", a function returning one) is sent as the default blueprint; `name`
        names the recording in the viewer."""
        if (path is None) == (live is None):
            raise ValueError("Recorder: give exactly one of path and live")
        self.process, self.recording_id = process, recording_id
        self.tables: list[Table] = []
        self.closed = False
        self._sink = self._proc = None
        self._error: OutputError | None = None
        opened = dict(application_id=application_id, recording_id=recording_id, process=process,
                      path=None if path is None else str(path), live=live, blueprint=blueprint, name=name)
        if inline:
            from .sink import Sink
            self._sink = Sink(**opened)
        else:
            self._start(opened, flush_s)

    # --- the writer process -------------------------------------------------------------------------------------
    def _start(self, opened: dict, flush_s: float) -> None:
        self._proc = subprocess.Popen([sys.executable, "-m", "rrlog.writer"], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, start_new_session=True, env=rerun_env())
        self._broken = False
        self._send(("open", {**opened, "flush_s": flush_s}))
        limit = start_timeout(START_TIMEOUT_S)
        if not self._wait_ok(limit) or self._error is not None:
            self._end(5.0)
            if self._error is not None:                    # the file could not be made
                raise self._error
            raise RuntimeError(f"rrlog: the {self.process} log writer did not start within {limit:g} s"
                               f" (exit code {self._proc.poll()}; {ENV} scales the wait)")
        atexit.register(self.close)

    def _send(self, msg: tuple) -> None:
        if self._broken:
            return
        try:
            self._proc.stdin.write(pickle.dumps(msg))
            self._proc.stdin.flush()
        except (BrokenPipeError, ValueError):
            self._gone()

    def _gone(self) -> None:
        if not self._broken:
            self._broken = True
            if self._proc.poll() is not None and self._error is None:
                self._last_words()                         # it has exited: its last words are all there
            if self._error is None:                        # else the writer has said why, in its own line
                print(f"rrlog: the {self.process} log writer has gone; logging stops", file=sys.stderr)

    def _wait_ok(self, timeout_s: float) -> bool:
        """The writer's answer: True for `ok`, and for `error MESSAGE` (its file failed; the message kept)."""
        out = self._proc.stdout
        ready, _, _ = select.select([out], [], [], timeout_s)
        return bool(ready) and self._answer(out.readline())

    def _answer(self, line: bytes) -> bool:
        line = line.strip()
        if line.startswith(b"error "):
            self._error = OutputError(line[6:].decode(errors="replace"))
            return True
        return line == b"ok"

    def _end(self, timeout_s: float) -> None:
        """Wait for the writer to exit (SIGTERM, then SIGKILL, if it takes longer), then read its last words."""
        try:
            self._proc.stdin.close()
        except OSError:
            pass
        try:
            self._proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self._proc.terminate()                         # a writer is gone within TERM_BUDGET_S of SIGTERM
            try:
                self._proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._last_words()
        self._proc.stdout.close()

    def _last_words(self) -> None:
        """What the exited writer still had to say (an `error` line names its file)."""
        try:
            rest = self._proc.stdout.read()
        except (OSError, ValueError):
            return
        for line in rest.splitlines():
            self._answer(line)

    # --- API ----------------------------------------------------------------------------------------------------
    @property
    def enabled(self) -> bool:
        return True

    @property
    def error(self) -> OutputError | None:
        """The file could not be written (it is NAME.incomplete): the error naming it, once known."""
        if self._sink is not None:
            return self._sink.failed
        return self._error

    def table(self, name: str, width: int, mapping: str, params: dict | None = None,
              capacity: int = RING_ROWS, csv: CsvSpec | None = None) -> Table:
        """`csv`: the writer process also writes the rows to that CSV file (rrlog.csv_rows), off the loop."""
        if self._sink is not None:
            if csv is not None:
                raise ValueError(f"table '{name}': a CSV is written by the writer process, not inline")
            self._sink.table(name, mapping, params)
            tab = Table(self, name, width, None)
        else:
            if csv is not None and len(csv.header) != width + 1:
                raise ValueError(f"table '{name}': {width} values, but its CSV has {len(csv.header)} columns")
            ring = RingWriter(width + 2, capacity, name)
            self._send(("table", name, str(ring.path), width + 2, capacity, mapping, params,
                        None if csv is None else asdict(csv)))
            tab = Table(self, name, width, ring)
        self.tables.append(tab)
        return tab

    def scalars(self, t_s: float, values: dict[str, float]) -> None:
        """Occasional values (entity path -> number), e.g. health counters: not for every cycle."""
        if self._sink is not None:
            self._sink.scalars(t_s, time.time(), values)
        else:
            self._send(("scalars", t_s, time.time(), dict(values)))

    def event(self, t_s: float, text: str, level: str = "INFO") -> None:
        """A line of text under `<process>/events`."""
        if self._sink is not None:
            self._sink.event(t_s, time.time(), text, level)
        else:
            self._send(("event", t_s, time.time(), text, level))

    def document(self, entity: str, text: str) -> None:
        """A static markdown document (a report, a table of settings)."""
        if self._sink is not None:
            self._sink.document(entity, text)
        else:
            self._send(("document", entity, text))

    def sync(self, timeout_s: float | None = None) -> None:
        """Wait until the writer has taken everything sent so far (tables set up, rows drained). Call it once
        before a loop starts, so that the writer's start-up work is not done while the loop runs."""
        if self._proc is not None and not self._broken and self._error is None:
            self._send(("sync",))
            if not self._broken and not self._wait_ok(timeout_s or start_timeout(START_TIMEOUT_S)):
                self._gone()

    def close(self, timeout_s: float = 30.0) -> None:
        """Send what is left and close the file (idempotent). OutputError naming the file if it could not be
        written (it is then NAME.incomplete)."""
        if self.closed:
            return
        self.closed = True
        if self._sink is not None:
            for tab in self.tables:
                tab.flush()
            self._sink.close()
            return
        atexit.unregister(self.close)
        self._send(("close",))
        self._end(timeout_s)
        for tab in self.tables:
            tab.ring.unlink()
        if self._error is not None:
            raise self._error

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class NullTable:
    def add(self, t_s: float, *parts) -> None:
        pass

    def add_block(self, t, values) -> None:
        pass


class NullRecorder:
    """Logging switched off: the same calls, doing nothing."""

    @property
    def enabled(self) -> bool:
        return False

    error = None

    def table(self, *args, **kwargs) -> NullTable:
        return NullTable()

    def scalars(self, t_s, values) -> None:
        pass

    def event(self, t_s, text, level="INFO") -> None:
        pass

    def document(self, entity, text) -> None:
        pass

    def sync(self, timeout_s: float = 0.0) -> None:
        pass

    def close(self, timeout_s: float = 0.0) -> None:
        pass

    def __enter__(self) -> "NullRecorder":
        return self

    def __exit__(self, *exc) -> None:
        pass
