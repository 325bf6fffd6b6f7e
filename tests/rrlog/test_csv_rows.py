"""A table's CSV written by the log writer process (rrlog.csv_rows): csv.DictWriter's bytes, complete after a
SIGKILL of the loop's process, one writer at a time on a file, and rows the writer lost named, not hidden."""
from __future__ import annotations

import csv
import io
import math
import subprocess
import sys
import threading
import time

import numpy as np

from rrlog import CsvSpec, Recorder, new_recording_id, wait_written
from rrlog.csv_rows import CsvRows
from rrlog.ring import RingWriter
from rrlog.writer import Writer

MAPPING = "rrlog.series:Columns"
SERIES = {"series": [{"entity": "x/a", "label": "a"}, {"entity": "x/flag", "label": "flag"},
                     {"entity": "x/b", "label": "b"}]}
HEADER = ("time_s", "a", "flag", "b")
SPEC_FLAGS = (1,)


def dictwriter_bytes(rows: list[tuple]) -> bytes:
    """The reference: csv.DictWriter on the rows, the flag a bool."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=list(HEADER))
    w.writeheader()
    for t, a, flag, b in rows:
        w.writerow({"time_s": t, "a": a, "flag": bool(flag), "b": b})
    return buf.getvalue().encode()


def test_rows_are_csv_dictwriters_bytes(tmp_path):
    rng = np.random.default_rng(7)
    rows = [(i * 0.01, float(v), i % 3 == 0, float(w)) for i, (v, w) in enumerate(rng.normal(0, 1e5, (500, 2)))]
    rows += [(5.0, -0.0, True, math.nan), (5.01, 1e-300, False, -math.inf), (5.02, 0.1 + 0.2, False, 123456789.0)]
    path = tmp_path / "x.csv"
    with Recorder("x", new_recording_id(), path=tmp_path / "x.rrd") as rec:
        tab = rec.table("x", 3, MAPPING, SERIES, csv=CsvSpec(str(path), HEADER, SPEC_FLAGS))
        for t, a, flag, b in rows:
            tab.add(t, a, float(flag), b)
    assert path.read_bytes() == dictwriter_bytes(rows)


CHILD = """
import sys, time
from rrlog import CsvSpec, Recorder
rec = Recorder("x", sys.argv[2], path=sys.argv[1] + ".rrd")
tab = rec.table("x", 3, "rrlog.series:Columns", {"series": [{"entity": "x/a", "label": "a"},
    {"entity": "x/flag", "label": "flag"}, {"entity": "x/b", "label": "b"}]},
    csv=CsvSpec(sys.argv[1], ("time_s", "a", "flag", "b"), (1,)))
rec.sync()
i = 0
while True:
    tab.add(i * 1e-2, float(i), float(i % 2), -2.0 * i)
    i += 1
    if i % 100 == 0:
        print("written", i, flush=True)
    time.sleep(0.0005)
"""


def test_a_sigkilled_loop_leaves_every_row_it_wrote(tmp_path):
    """The rows are in the ring when the loop dies: its writer still writes them all, and a reader waits for it."""
    path = tmp_path / "x.csv"
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(path), new_recording_id()], stdout=subprocess.PIPE,
                         text=True)
    written = 0
    while written < 700:
        written = int(p.stdout.readline().split()[1])
    p.kill()
    p.wait()
    p.stdout.close()
    assert wait_written(path, 30.0), "the writer did not let go of the file"
    text = path.read_bytes().decode()
    assert text.endswith("\r\n")
    rows = list(csv.reader(io.StringIO(text, newline="")))
    assert tuple(rows[0]) == HEADER
    body = rows[1:]
    assert len(body) >= written                                  # none lost, even those written last
    for i, r in enumerate(body):                                 # in order, whole, flags as bools
        assert r == [str(i * 1e-2), str(float(i)), str(bool(i % 2)), str(-2.0 * i)], (i, r)


def test_a_second_writer_appends_after_the_first_has_finished(tmp_path):
    path = tmp_path / "x.csv"
    first = CsvRows(CsvSpec(str(path), HEADER, SPEC_FLAGS))
    first.write(np.array([[0.0, 0.0, 1.0, 1.0, 2.0]]))
    assert not wait_written(path, 0.1)                           # it holds the file
    opened = []
    second = threading.Thread(target=lambda: opened.append(CsvRows(CsvSpec(str(path), HEADER, SPEC_FLAGS,
                                                                           append=True))))
    second.start()
    time.sleep(0.3)
    assert not opened                                            # it waits its turn
    first.write(np.array([[0.01, 0.0, 3.0, 0.0, 4.0]]))
    first.close()
    second.join(10.0)
    opened[0].write(np.array([[0.02, 0.0, 5.0, 1.0, 6.0]]))
    opened[0].close()
    assert wait_written(path, 0.1)
    assert path.read_bytes() == dictwriter_bytes([(0.0, 1.0, True, 2.0), (0.01, 3.0, False, 4.0),
                                                  (0.02, 5.0, True, 6.0)])


def test_rows_lost_in_the_ring_mark_the_csv_incomplete_and_name_it(tmp_path):
    """A writer that fell a whole ring behind: the CSV would miss rows, so it is not passed off as whole."""
    path = tmp_path / "x.csv"
    w = Writer({"application_id": "t", "recording_id": new_recording_id(), "process": "x",
                "path": str(tmp_path / "x.rrd"), "live": None, "blueprint": None, "name": None, "flush_s": 0.25})
    ring = RingWriter(5, 16, "x")
    w.handle(("table", "x", str(ring.path), 5, 16, MAPPING, SERIES,
              {"path": str(path), "header": HEADER, "flags": SPEC_FLAGS, "append": False}))
    for i in range(10):
        ring.row()[:] = (i, 0.0, i, 0.0, i)
        ring.commit()
    w.drain()
    assert w.failed is None
    for i in range(10, 40):                                      # more than the ring holds, before a drain
        ring.row()[:] = (i, 0.0, i, 0.0, i)
        ring.commit()
    w.drain()
    assert w.failed is not None and str(w.failed).startswith(f"{path}: incomplete (")
    assert "overwritten" in str(w.failed)
    assert not path.exists() and (tmp_path / "x.csv.incomplete").exists()
    assert len((tmp_path / "x.csv.incomplete").read_text().splitlines()) == 11     # what got there still reads
    try:
        w.close()
    except Exception as e:                                       # noqa: BLE001 - the error is the point
        assert e is w.failed
    else:
        raise AssertionError("close() must raise the CSV's error")


def test_a_successors_writer_opens_its_csv_only_with_its_first_rows(tmp_path):
    """A restarted ECU stands by from the run's start while its predecessor writes ecu.csv: its writer must not
    wait for the file (its messages would stall) nor hold it (the predecessor could not write); its rows follow."""
    path = tmp_path / "x.csv"
    first = CsvRows(CsvSpec(str(path), HEADER, SPEC_FLAGS))
    first.write(np.array([[0.0, 0.0, 1.0, 1.0, 2.0]]))
    w = Writer({"application_id": "t", "recording_id": new_recording_id(), "process": "x",
                "path": str(tmp_path / "x.rrd"), "live": None, "blueprint": None, "name": None, "flush_s": 0.25})
    ring = RingWriter(5, 16, "x")
    start = time.monotonic()
    w.handle(("table", "x", str(ring.path), 5, 16, MAPPING, SERIES,
              {"path": str(path), "header": HEADER, "flags": SPEC_FLAGS, "append": True}))
    w.drain()                                                    # no rows yet: nothing opened
    assert time.monotonic() - start < 1.0 and w.failed is None
    first.write(np.array([[0.01, 0.0, 3.0, 0.0, 4.0]]))          # the predecessor still writes
    first.close()
    ring.row()[:] = (0.02, 0.0, 5.0, 1.0, 6.0)
    ring.commit()
    w.drain()
    w.close()
    assert path.read_bytes() == dictwriter_bytes([(0.0, 1.0, True, 2.0), (0.01, 3.0, False, 4.0),
                                                  (0.02, 5.0, True, 6.0)])
