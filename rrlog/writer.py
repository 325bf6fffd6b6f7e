"""The log writer process: `python -m rrlog.writer`, started by a Recorder, one per logging process.

It reads the recorder's messages (pickled tuples) from stdin, drains the shared rings every `flush_s` and hands the
rows to a Sink. It runs at a lower priority in its own session: the loops it serves come first, and a signal meant
for their process group does not stop it. When stdin ends (the recorder closed, or its process died, even by
SIGKILL) or on SIGTERM it drains what is left and closes the file, so the recording is complete up to the last row
the loop wrote.

Its file is complete, or marked incomplete and named. A write that fails (a full disk) renames the file
NAME.incomplete and prints one line, `error: NAME: could not be written (No space left on device)`, on stderr; the
writer goes on reading and dropping the recorder's messages (the loop is never held up), answers a sync with
`error MESSAGE` instead of `ok`, says it again as its last line on stdout and exits 1 when closed. After a SIGTERM it
is gone within TERM_BUDGET_S (2 s) whatever the disk does: the messages still in the pipe get GRACE_BUDGET_S, the
close what is left of TERM_BUDGET_S, and a file not finished by then is marked incomplete the same way.

A table may also go to a CSV file (rrlog.csv_rows, e.g. ecu.csv): its rows are written with each drain, whatever
becomes of the recording, and a CSV that fails counts as the writer's failure the same way.
"""
from __future__ import annotations

import os
import pickle
import queue
import signal
import sys
import threading
import time

from common.outfiles import OutputError

from .csv_rows import CsvRows, CsvSpec
from .ring import RingReader

NICE = 10
GRACE_S = 0.1              # after a SIGTERM, how long the next message still in the pipe may take to arrive
GRACE_BUDGET_S = 0.25      # ... and all of them together
TERM_BUDGET_S = 2.0        # from a SIGTERM to the file finished (or given up) and the writer gone: the writer runs
                           # niced, and on a loaded machine 0.7 s was too short to close a small file
CLOSE_S = 5.0              # a flush's wait for rerun otherwise
EOF_MARK = ("eof",)
TERM_MARK = ("term",)


def _messages(stream, out: queue.SimpleQueue) -> None:
    try:
        while True:
            out.put(pickle.load(stream))
    except (EOFError, OSError, pickle.UnpicklingError):
        pass
    out.put(EOF_MARK)


def say(line: str, stream=None) -> None:
    """A line to the recorder (stdout) or the terminal (stderr); a reader that has gone is no error."""
    try:
        print(line, file=stream or sys.stdout, flush=True)
    except (OSError, ValueError):
        pass


def report(e: OutputError) -> None:
    say(f"error: {e}", sys.stderr)


class Writer:
    def __init__(self, opened: dict):
        from .sink import Sink
        self.flush_s = opened.pop("flush_s")
        self.sink = Sink(**opened, on_failure=report)
        self.rings: dict[str, RingReader] = {}
        self.csvs: dict[str, CsvRows] = {}
        self.later: dict[str, CsvSpec] = {}        # CSVs opened once their table has rows
        self.unopened: list[OutputError] = []
        self.deadline: float | None = None           # after a SIGTERM: every wait for rerun ends by then

    @property
    def failed(self) -> OutputError | None:
        for e in (self.sink.failed, *self.unopened, *(c.failed for c in self.csvs.values())):
            if e is not None:
                return e
        return None

    def wait_s(self) -> float:
        if self.deadline is None:
            return CLOSE_S
        return max(0.0, min(CLOSE_S, self.deadline - time.monotonic()))

    def handle(self, msg: tuple) -> bool:
        """False once the recorder is done."""
        kind = msg[0]
        if kind == "table":
            _, name, path, width, capacity, mapping, params, csv = msg
            self.rings[name] = RingReader(path, width, capacity)       # mapped (and unlinked) even if failed
            self.sink.table(name, mapping, params)
            if csv is not None:
                spec = CsvSpec(**csv)
                if spec.append:             # a successor's (a restarted ECU's): opened with its first rows, so
                    self.later[name] = spec     # one standing by neither holds nor waits for its predecessor's lock
                else:
                    self.open_csv(name, spec)
        elif kind == "scalars":
            self.drain()
            self.sink.scalars(*msg[1:])
        elif kind == "event":
            self.drain()
            self.sink.event(*msg[1:])
        elif kind == "document":
            self.sink.document(*msg[1:])
        elif kind == "sync":
            self.drain()
            self.sink.flush(self.wait_s())
            say("ok" if self.failed is None else f"error {self.failed}")
        return kind not in ("close", "eof")

    def open_csv(self, name: str, spec: CsvSpec) -> None:
        try:
            self.csvs[name] = CsvRows(spec, on_failure=report)
        except OutputError as e:                      # not even made (or its predecessor never let go)
            self.unopened.append(e)
            report(e)

    def drain(self) -> None:
        """The rows written since the last drain, to the recording and to their CSV; a table whose outputs have
        all failed keeps its rows in the ring (they go nowhere)."""
        recording = self.sink.failed is None
        for name, ring in self.rings.items():
            later = name in self.later
            out = self.csvs.get(name)
            to_csv = out is not None and out.failed is None
            if not (recording or to_csv or later):
                continue
            dropped = ring.dropped
            block = ring.take()
            if later and (len(block) or ring.dropped):
                self.open_csv(name, self.later.pop(name))
                out = self.csvs.get(name)
                to_csv = out is not None and out.failed is None
            if to_csv and ring.dropped > dropped:
                out.lost(ring.dropped)
            elif to_csv:
                out.write(block)
            if recording and len(block):
                self.sink.block(name, block[:, 0], block[:, 1], block[:, 2:])

    def close(self) -> None:
        """OutputError if a file could not be written."""
        self.drain()
        if self.sink.failed is None:
            dropped = {n: r.dropped for n, r in self.rings.items() if r.dropped}
            if dropped:
                self.sink.event(0.0, float("nan"), f"rows overwritten before they were logged: {dropped}", "WARN")
            self.sink.close(self.wait_s())
        for c in self.csvs.values():
            c.close()
        if self.failed is not None:
            raise self.failed

    def abandon(self, why: str) -> None:
        if self.sink.out is not None:
            self.sink.out.abandon(why)
        for c in self.csvs.values():
            c.abandon(why)


def background() -> None:
    """Below the loops whatever they set up before starting us: a real-time policy and a CPU pinning are
    inherited, so drop both, then lower the priority."""
    try:
        if os.sched_getscheduler(0) != os.SCHED_OTHER:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        os.sched_setaffinity(0, range(os.cpu_count() or 1))
    except (AttributeError, OSError):
        pass
    try:
        os.nice(NICE)
    except OSError:
        pass


def foreground() -> None:
    """Told to stop: the CPU share given up comes back where that is allowed (the nice value is per thread), so
    that finishing is not a matter of what else the machine runs."""
    try:
        tids = os.listdir("/proc/self/task")
    except OSError:
        return
    for tid in tids:
        try:
            os.setpriority(os.PRIO_PROCESS, int(tid), 0)
        except (OSError, ValueError):
            pass


class Stop:
    """SIGTERM, noticed at once: the signal's byte on the wakeup fd wakes this thread even while the main thread
    waits on rerun. It tells the main loop (TERM_MARK into the inbox), takes the CPU back, and if the writer has
    not finished TERM_BUDGET_S later, marks the file incomplete, says so and exits."""

    def __init__(self, inbox: queue.SimpleQueue):
        self.inbox = inbox
        self.at: float | None = None
        self.writer: Writer | None = None
        self._lock = threading.Lock()
        self._done = threading.Event()
        r, w = os.pipe()
        os.set_blocking(w, False)
        signal.signal(signal.SIGTERM, lambda *_: None)
        signal.set_wakeup_fd(w, warn_on_full_buffer=False)
        threading.Thread(target=self._watch, args=(r,), name="sigterm", daemon=True).start()

    def _watch(self, r: int) -> None:
        while signal.SIGTERM not in os.read(r, 64):
            pass
        self.at = time.monotonic()
        if self.writer is not None:
            self.writer.deadline = self.at + TERM_BUDGET_S
        self.inbox.put(TERM_MARK)
        foreground()
        if self._done.wait(TERM_BUDGET_S):
            return
        with self._lock:
            if self._done.is_set():
                return
            w = self.writer
            if w is not None:
                w.abandon(f"not finished within {TERM_BUDGET_S:g} s of SIGTERM")
                if w.failed is not None:
                    say(f"error {w.failed}")
            os._exit(1)

    def grace_end(self) -> float:
        return (self.at or time.monotonic()) + GRACE_BUDGET_S

    def finished(self) -> None:
        """From here on the main thread exits by itself; the deadline no longer applies."""
        with self._lock:
            self._done.set()


def main() -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)           # the recorder closes us; Ctrl-C is for the loop
    background()
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    stop = Stop(inbox)
    threading.Thread(target=_messages, args=(sys.stdin.buffer, inbox), daemon=True).start()
    first = inbox.get()
    if first[0] != "open":
        return 1
    try:
        w = Writer(first[1])
    except OutputError as e:                               # the file cannot even be made
        report(e)
        say(f"error {e}")
        return 1
    stop.writer = w
    if stop.at is not None:
        w.deadline = stop.at + TERM_BUDGET_S
    say("ok")
    running, termed = True, False
    while running:
        try:
            msg = inbox.get(timeout=w.flush_s)
        except queue.Empty:
            w.drain()
            continue
        if msg is TERM_MARK:
            termed = True
            break
        running = w.handle(msg)
    if termed:                                             # what was sent before the SIGTERM, then close
        end = stop.grace_end()
        while running and w.failed is None:
            left = end - time.monotonic()
            if left <= 0:
                break
            try:
                running = w.handle(inbox.get(timeout=min(GRACE_S, left)))
            except queue.Empty:
                break
    try:
        w.close()
    except OutputError as e:
        stop.finished()
        say(f"error {e}")
        return 1
    stop.finished()
    return 0


if __name__ == "__main__":
    code = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    # the stdin reader may still be blocked in a read; a normal shutdown would wait for its lock
    os._exit(code)
