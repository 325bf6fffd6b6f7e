"""The recording library alone: a killed process or writer still leaves a readable file, a stopped writer
closes its file, a full disk leaves a file marked incomplete and named in one line (and a writer that still stops
within its budget after a SIGTERM), live targets are loopback only and round-trip through the command line."""
from __future__ import annotations

import functools
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from common.outfiles import OutputError
from rrlog import Recorder, Target, from_args, loopback_address, new_recording_id
from rrlog.readback import rows
from rrlog.writer import TERM_BUDGET_S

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


def test_writer_on_sigterm_is_gone_within_a_second_with_a_complete_file(tmp_path):
    path = tmp_path / "plant.rrd"
    rec = Recorder("plant", new_recording_id(), path=path, blueprint="hil.blueprint:build", name="a run")
    tab = rec.table("x", 1, "rrlog.series:Columns", {"series": [{"entity": "plant/a", "label": "a"}]})
    rec.sync()
    for i in range(5000):
        tab.add(i * 1e-3, float(i))
    t0 = time.monotonic()
    os.kill(rec._proc.pid, signal.SIGTERM)
    assert rec._proc.wait(20.0) == 0
    took = time.monotonic() - t0
    rec.close()
    assert took <= TERM_BUDGET_S + 1.0, f"the writer took {took:.3f} s after SIGTERM"
    assert rows(path)["/plant/a"] == 5000
    assert subprocess.run([*CLI, "rrd", "verify", str(path)], capture_output=True).returncode == 0


def test_writer_that_cannot_finish_within_its_budget_after_sigterm_marks_its_file_incomplete(tmp_path, capfd,
                                                                                          monkeypatch):
    """Stuck in its work (here a mapping that sleeps, elsewhere a slow disk): the deadline, not the work, ends it."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")]))
    path = tmp_path / "plant.rrd"
    rec = Recorder("plant", new_recording_id(), path=path, flush_s=0.05)
    tab = rec.table("x", 1, "rrlog_slow_mapping:Slow", {"series": [{"entity": "plant/a", "label": "a"}],
                                                        "delay_s": 30.0})
    rec.sync()
    tab.add(0.0, 1.0)
    time.sleep(0.5)                                                 # the writer is in its 30 s block by now
    t0 = time.monotonic()
    os.kill(rec._proc.pid, signal.SIGTERM)
    assert rec._proc.wait(20.0) == 1
    took = time.monotonic() - t0
    error = f"{path}: could not be written (not finished within {TERM_BUDGET_S:g} s of SIGTERM)"
    with pytest.raises(OutputError, match=re.escape(error)):
        rec.close()
    assert took <= TERM_BUDGET_S + 1.0, f"the writer took {took:.3f} s after SIGTERM"
    assert capfd.readouterr().err.splitlines() == [f"error: {error}"]
    assert not path.exists() and path.with_name("plant.rrd.incomplete").exists()


def test_a_normal_recording_is_unchanged(tmp_path):
    """Written by Python from rerun's stream: the same file rerun would write, footer and blueprint included."""
    from rrlog.readback import stores
    for inline in (False, True):
        path = tmp_path / f"plant-{inline}.rrd"
        rid = new_recording_id()
        with Recorder("plant", rid, path=path, blueprint="hil.blueprint:build", name="a run", inline=inline) as rec:
            tab = rec.table("x", 2, "rrlog.series:Columns", {"series": [{"entity": "plant/a", "label": "a"},
                                                                        {"entity": "plant/b", "label": "b"}]})
            for i in range(20000):
                tab.add(i * 1e-3, float(i), 2.0 * i)
                if i % 2000 == 0:
                    rec.sync()                          # well within the ring
            rec.event(1.0, "half way")
            rec.document("plant/notes", "# notes")
            assert rec.error is None
        r = subprocess.run([*CLI, "rrd", "verify", str(path)], capture_output=True)
        assert r.returncode == 0, r.stderr.decode()[-2000:]
        got = rows(path)
        assert got["/plant/a"] == got["/plant/b"] == 20000
        assert got["/plant/events"] == 1
        assert rows(path, static=True)["/plant/notes"] == 1
        kinds = {(kind, app, rec_id if kind == "recording" else None) for kind, app, rec_id in stores(path)}
        assert kinds == {("recording", "chassis_hil", rid), ("blueprint", "chassis_hil", None)}
        assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(path.name)) == [path.name]


# --- a full disk -----------------------------------------------------------------------------------------------
DISK_BYTES = 200 * 1024

FULL_CHILD = """
import json, os, resource, signal, sys, time
import numpy as np
from common.outfiles import OutputError
from rrlog import Recorder, new_recording_id
from rrlog.readback import rows

disk, how, when = sys.argv[1:4]          # how: tmpfs (DISK_BYTES) or rlimit; when: run (fills up), term, inline
path = os.path.join(disk, "plant.rrd")
rec = Recorder("plant", new_recording_id(), path=path, inline=when == "inline")
tab = rec.table("x", 8, "rrlog.series:Columns", {"series": [{"entity": f"plant/v{k}", "label": f"v{k}"}
                                                            for k in range(8)]})
rec.sync()
writer = os.getpid() if when == "inline" else rec._proc.pid
out = {"writer": writer}
rng = np.random.default_rng(1)
i = 0

def add(n):                               # random values: nothing for the compression to take out
    global i
    for _ in range(n):
        tab.add(i * 1e-3, rng.random(8))
        i += 1

def full_now():
    if how == "tmpfs":
        with open(os.path.join(disk, "filler"), "wb", buffering=0) as f:
            try:
                while True:
                    f.write(bytes(4096))
            except OSError:
                pass
    else:                                 # the writer may not make its file any longer than it is
        hard = resource.prlimit(writer, resource.RLIMIT_FSIZE)[1]
        resource.prlimit(writer, resource.RLIMIT_FSIZE, (os.path.getsize(path), hard))

if how == "rlimit" and when in ("run", "inline"):
    resource.prlimit(writer, resource.RLIMIT_FSIZE, (DISK_BYTES, resource.prlimit(writer, resource.RLIMIT_FSIZE)[1]))
if when in ("run", "inline"):             # the loop goes on until the writer has said its file failed
    end = time.monotonic() + 60
    while rec.error is None and time.monotonic() < end:
        add(500)
        rec.sync()
        if when == "inline":
            time.sleep(0.01)              # the file's thread sees the failure on its own time
    out["error"] = None if rec.error is None else str(rec.error)
    t0 = time.monotonic()
    add(20000)                            # the loop is not held up: its rows are taken and dropped
    rec.event(1.0, "still going")
    rec.sync()
    out["loop_s"] = time.monotonic() - t0
else:                                     # the disk fills, rows are still on their way, and SIGTERM
    add(2000)
    rec.sync()
    full_now()
    add(3000)
    t0 = time.monotonic()
    os.kill(writer, signal.SIGTERM)
    out["rc"] = rec._proc.wait()
    out["term_s"] = time.monotonic() - t0
try:
    rec.close()
    out["close"] = None
except OutputError as e:
    out["close"] = str(e)
out["rc"] = None if rec._proc is None else rec._proc.returncode
out["files"] = sorted(os.listdir(disk))
os.dup2(os.open(os.devnull, os.O_WRONLY), 2)       # rerun's warning that the file is truncated is for us only
try:
    out["rows"] = rows(path + ".incomplete")["/plant/v0"]
except Exception as e:
    out["rows"] = repr(e)
print(json.dumps(out))
""".replace("DISK_BYTES", str(DISK_BYTES))


@functools.cache
def _tmpfs_ok() -> bool:
    """A small tmpfs of our own (a user and mount namespace), or else a file size limit plays the full disk."""
    try:
        return subprocess.run(["unshare", "-rm", "sh", "-c", 'mount -t tmpfs -o size=64k tmpfs "$0"', "/tmp"],
                              capture_output=True, timeout=30).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def _on_full_disk(tmp_path: Path, when: str) -> tuple[dict, list[str], str]:
    """FULL_CHILD on a DISK_BYTES filesystem: what it reports, its stderr lines, and the error the file's name
    should come with."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if _tmpfs_ok():
        how, why = "tmpfs", "No space left on device"
        cmd = ["unshare", "-rm", "sh", "-c", f'mount -t tmpfs -o size={DISK_BYTES} tmpfs "$0" && exec "$@"',
               str(disk), sys.executable, "-c", FULL_CHILD, str(disk), how, when]
    else:
        how, why = "rlimit", "File too large"
        cmd = [sys.executable, "-c", FULL_CHILD, str(disk), how, when]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert _gone(out["writer"], 5.0), "the writer is still there"       # (or the recording process)
    return out, r.stderr.splitlines(), f"{disk / 'plant.rrd'}: could not be written ({why})"


def test_full_disk_marks_the_file_incomplete_and_names_it(tmp_path):
    out, stderr, error = _on_full_disk(tmp_path, "run")
    assert out["error"] == error                                    # known to the recorder at the next sync
    assert stderr == [f"error: {error}"]                            # one line, from the writer
    assert out["close"] == error                                    # and close() raises it
    assert out["rc"] == 1
    assert "plant.rrd" not in out["files"] and "plant.rrd.incomplete" in out["files"]
    assert isinstance(out["rows"], int) and out["rows"] > 0, out["rows"]     # what got there still reads
    assert out["loop_s"] < 5.0                                      # 20000 rows and a sync: not held up


def test_writer_on_sigterm_with_the_disk_full_is_gone_within_a_second(tmp_path):
    out, stderr, error = _on_full_disk(tmp_path, "term")
    assert out["term_s"] <= 1.0, f"the writer took {out['term_s']:.3f} s after SIGTERM"
    assert out["rc"] == 1
    assert stderr == [f"error: {error}"]
    assert out["close"] == error
    assert "plant.rrd" not in out["files"] and "plant.rrd.incomplete" in out["files"]


def test_full_disk_inline_raises_on_close(tmp_path):
    """In-line (the harness logging a finished run): no writer to say it, the owner gets the OutputError."""
    out, stderr, error = _on_full_disk(tmp_path, "inline")
    assert out["error"] == out["close"] == error
    assert stderr == []
    assert "plant.rrd" not in out["files"] and "plant.rrd.incomplete" in out["files"]
