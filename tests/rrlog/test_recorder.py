"""The recording library alone: a killed process or writer still leaves a readable file, a stopped writer
closes its file, live targets are loopback only and round-trip through the command line."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rrlog import Recorder, Target, from_args, loopback_address, new_recording_id
from rrlog.readback import rows

CLI = [sys.executable, "-m", "rerun_cli"]


CHILD = """
import os, sys, time
from rrlog import Recorder
rec = Recorder("plant", sys.argv[2], path=sys.argv[1])
tab = rec.table("x", 2, "rrlog.series:Columns", {"series": [{"entity": "plant/a", "label": "a"},
                                                            {"entity": "plant/b", "label": "b"}]})
print("writer", rec._proc.pid, flush=True)
i = 0
while True:
    tab.add(i * 1e-3, float(i), 2.0 * i)
    i += 1
    if i % 200 == 0:
        rec.sync()                      # drained and on the file
        print("synced", i, flush=True)
    time.sleep(0.0005)
"""


def _start_child(path: Path) -> tuple[subprocess.Popen, int]:
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(path), new_recording_id()], stdout=subprocess.PIPE,
                         text=True)
    writer = int(p.stdout.readline().split()[1])
    return p, writer


def _synced(p: subprocess.Popen, at_least: int) -> int:
    synced = 0
    while synced < at_least:
        synced = int(p.stdout.readline().split()[1])
    return synced


def _kill(p: subprocess.Popen) -> None:
    p.send_signal(signal.SIGKILL)
    p.wait()
    p.stdout.close()


def _gone(pid: int, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.05)
    return False


def test_sigkilled_process_leaves_a_complete_recording(tmp_path):
    """The loop's process dies by SIGKILL: its writer logs every row written and closes the file."""
    path = tmp_path / "plant.rrd"
    p, writer = _start_child(path)
    synced = _synced(p, 600)
    _kill(p)
    assert _gone(writer, 20.0), "the writer did not finish after its process was killed"
    r = subprocess.run([*CLI, "rrd", "verify", str(path)], capture_output=True)
    assert r.returncode == 0, r.stderr.decode()[-2000:]            # footer written: a complete file
    assert rows(path)["/plant/a"] >= synced


def test_sigkilled_writer_leaves_a_readable_prefix(tmp_path):
    """Both the loop's process and its writer die by SIGKILL: what was flushed still reads."""
    path = tmp_path / "plant.rrd"
    p, writer = _start_child(path)
    synced = _synced(p, 400)
    os.kill(writer, signal.SIGKILL)                                 # the writer first: no chance to finish
    _kill(p)
    assert rows(path)["/plant/a"] >= synced


def test_live_is_loopback_only_and_targets_round_trip(tmp_path):
    assert loopback_address("localhost:9876") == "127.0.0.1:9876"
    assert loopback_address(":9877") == "127.0.0.1:9877"
    for bad in ("0.0.0.0:9876", "192.168.1.10:9876", "example.com:9876", "127.0.0.1"):
        with pytest.raises(ValueError):
            loopback_address(bad)
    import argparse
    from rrlog import add_arguments
    ap = argparse.ArgumentParser()
    add_arguments(ap)
    t = Target.new(dir=tmp_path)
    assert from_args(ap.parse_args(t.argv())) == t
    assert from_args(ap.parse_args([])) is None
    with pytest.raises(ValueError):
        Recorder("plant", new_recording_id())


def test_writer_on_sigterm_logs_what_it_has_and_closes(tmp_path):
    path = tmp_path / "plant.rrd"
    rec = Recorder("plant", new_recording_id(), path=path)
    tab = rec.table("x", 1, "rrlog.series:Columns", {"series": [{"entity": "plant/a", "label": "a"}]})
    for i in range(500):
        tab.add(i * 1e-3, float(i))
    os.kill(rec._proc.pid, signal.SIGTERM)
    assert rec._proc.wait(20.0) == 0
    tab.add(0.5, 1.0)                                               # the loop goes on, its rows go nowhere
    rec.close()
    assert rows(path)["/plant/a"] == 500
    assert subprocess.run([*CLI, "rrd", "verify", str(path)], capture_output=True).returncode == 0
