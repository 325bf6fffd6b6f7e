"""The run's rerun recording: read back what the in-process mode and the loop API write, live streaming to a local
server, the blueprint; the viewer command; the static figures of compare. (The recording library alone:
tests/rrlog.)"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hil.compare import compare
from hil.figures import FIGURES
from hil.rerun_log import FILES
from hil.runner import resolve, run_one
from hil_support import views
from rrlog import Target
from rrlog.readback import rows, stores

CLI = [sys.executable, "-m", "rerun_cli"]


@pytest.fixture(scope="module")
def inproc_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    setup = resolve("iso3888_2", "sedan", "integrated", sets={"duration_s": 4.0})
    return out, run_one(setup, out, log=FILES)


def test_inproc_run_writes_one_recording_in_three_files(inproc_run):
    out, _ = inproc_run
    found = {p: stores(out / f"{p}.rrd") for p in ("plant", "ecu", "hil")}
    recordings = {s for ss in found.values() for s in ss if s[0] == "recording"}
    assert len(recordings) == 1, recordings                       # same application and recording id
    assert all(sum(s[0] == "recording" for s in ss) == 1 for ss in found.values())
    assert any(s[0] == "blueprint" for s in found["hil"])           # the default layout travels with the run
    r = subprocess.run([*CLI, "rrd", "verify", *(str(out / f"{p}.rrd") for p in found)], capture_output=True)
    assert r.returncode == 0, r.stderr.decode()[-2000:]


def test_inproc_entities_and_sample_counts(inproc_run):
    out, res = inproc_run
    plant, ecu, hil = (rows(out / f"{p}.rrd") for p in ("plant", "ecu", "hil"))
    n_plant, n_ecu = len(res.truth["time_s"]), len(res.ecu)
    assert n_plant > 100 and n_ecu > 100
    for e in ("/plant/vehicle/yaw_rate", "/plant/vehicle/sideslip", "/plant/vehicle/roll", "/plant/wheels/fl/fz",
              "/plant/wheels/rr/fy", "/plant/wheels/rl/brake_pressure", "/plant/driver/handwheel",
              "/world/car", "/world/car/wheels/fr"):
        assert plant[e] == n_plant, e
    assert plant["/plant/sensors/yaw_rate"] == n_ecu                # one reading per ECU period
    assert 0 < plant["/world/path"] < n_plant
    for e in ("/ecu/reference/yaw_rate", "/ecu/estimate/sideslip", "/ecu/commands/afs",
              "/ecu/commands/pressure/fl", "/ecu/active/esp", "/ecu/decision/oversteer"):
        assert ecu[e] == n_ecu, e
    assert hil["/hil/events"] == 2
    static = rows(out / "plant.rrd", static=True)
    assert static["/world/cones"] == 1 and static["/world/car/body"] == 1 and static["/plant/vehicle/yaw_rate"] == 1


def test_the_three_files_merge_into_one_recording(inproc_run, tmp_path):
    out, _ = inproc_run
    merged = tmp_path / "merged.rrd"
    subprocess.run([*CLI, "rrd", "merge", *(str(out / f"{p}.rrd") for p in ("plant", "ecu", "hil")),
                    "-o", str(merged)], check=True, capture_output=True)
    assert sum(s[0] == "recording" for s in stores(merged)) == 1
    entities = rows(merged)
    assert entities["/plant/vehicle/yaw_rate"] and entities["/ecu/reference/yaw_rate"] and entities["/hil/events"]


def test_loop_api_through_writer_processes(tmp_path):
    """PlantLog and EcuLog as the process loops call them: rows go through the writer process."""
    from ecu.rrlog_ecu import EcuLog
    from plant_sim.params import load_vehicle
    from plant_sim.rrlog_plant import PlantLog
    from plant_sim.scenario import load_scenario
    from plant_sim.sensors import SensorCluster
    from plant_sim.simulate import Run
    from hil.inproc import run_inproc
    from hil.calibrate import vehicle_model
    from ecu.calibration import load_tuning
    sc, veh = load_scenario("paper_sine", {"duration_s": 1.0}), load_vehicle("sedan")
    target = Target.new(dir=tmp_path)
    plant, ecu = PlantLog(target.recorder("plant"), veh, sc), EcuLog(target.recorder("ecu"))
    run = Run(sc, veh)
    sensors = SensorCluster.for_run(run)
    steps = 0
    while not run.done:
        reading = sensors.read(run.x, run.u, 0.01, run.t) if run.k % 10 == 0 else None
        plant.add(run.t, run.x, run.y, run.u, reading, lateness_s=1e-5, compute_s=2e-5)
        run.advance(1)
        steps += 1
    loop = run_inproc(sc, veh, "integrated", vehicle_model(veh), load_tuning("default"))
    for r in loop.ecu_rows:
        ecu.add(r["time_s"], r, lateness_s=1e-4)
    ecu.health(1.0, lambda: loop.health["ecu"])
    plant.close()
    ecu.close()
    p, e = rows(tmp_path / "plant.rrd"), rows(tmp_path / "ecu.rrd")
    assert p["/plant/vehicle/yaw_rate"] == steps == 1000
    assert p["/plant/sensors/handwheel"] == 100 and p["/plant/timing/lateness"] == steps
    assert e["/ecu/commands/afs"] == len(loop.ecu_rows) == e["/ecu/timing/lateness"]
    assert e["/ecu/health/total/received"] == 1
    assert stores(tmp_path / "plant.rrd")[0][2] == stores(tmp_path / "ecu.rrd")[0][2] == target.recording_id


def test_view_command_line(inproc_run, tmp_path):
    out, _ = inproc_run
    run = [sys.executable, "-m", "hil", "view"]
    env = {**os.environ, "TMPDIR": str(tmp_path)}       # where the printed command's blueprint stays
    done = subprocess.run([*run, str(out), "--dry-run"], capture_output=True, text=True, check=True, env=env)
    line = done.stdout
    (kept,) = tmp_path.glob("chassis-hil-view-*")
    assert f"{kept / 'blueprint.rbl'}" in line and str(kept) in done.stderr
    assert "--bind 127.0.0.1" in line and "--web-viewer" not in line
    assert all(str(out / f"{p}.rrd") in line for p in ("plant", "ecu", "hil"))
    web = subprocess.run([*run, str(out), "--web", "--dry-run"], capture_output=True, text=True, check=True,
                         env=env).stdout
    assert "--web-viewer" in web and "--bind 127.0.0.1" in web
    listen = subprocess.run([*run, "--dry-run"], capture_output=True, text=True, check=True, env=env).stdout
    assert "--port 9876" in listen and "--bind 127.0.0.1" in listen
    assert len(list(tmp_path.glob("chassis-hil-view-*"))) == 2        # the listener's command makes no file
    bad = subprocess.run([*run, "--live", "0.0.0.0:9876", "--dry-run"], capture_output=True, text=True)
    assert bad.returncode == 2


# `hil view DIR` with the viewer replaced by a stand-in that shows what it was given and waits (or not)
FAKE_VIEWER = """
import sys, time
from pathlib import Path
import hil.view
def viewer(cmd, env=None):
    assert Path(cmd[-1]).is_file(), cmd[-1]
    print("viewing", cmd[-1], flush=True)
    time.sleep(float(sys.argv[2]))
    return 0
hil.view.subprocess.call = viewer
sys.exit(hil.view.view(sys.argv[1], False, None, False))
"""


@pytest.mark.parametrize("how", ["exit", "sigterm"])
def test_the_viewers_generated_files_go_with_it(inproc_run, tmp_path, how):
    """The fitted blueprint lives in a temporary directory while the viewer runs, and is gone after it exits or
    after `hil view` is stopped by SIGTERM (as a served web viewer is)."""
    out, _ = inproc_run
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    proc = subprocess.Popen([sys.executable, "-c", FAKE_VIEWER, str(out), "0" if how == "exit" else "60"],
                            env=env, stdout=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    assert line.startswith("viewing ") and str(tmp_path) in line
    if how == "sigterm":
        assert Path(line.split()[1]).is_file()
        proc.send_signal(signal.SIGTERM)
    assert proc.wait(30) == (0 if how == "exit" else 128 + signal.SIGTERM)
    assert not list(tmp_path.iterdir())


def test_view_adds_the_blueprint_when_no_file_carries_it(inproc_run, tmp_path):
    from hil.view import command
    out, _ = inproc_run
    only = tmp_path / "only"
    only.mkdir()
    (only / "plant.rrd").write_bytes((out / "plant.rrd").read_bytes())
    cmd = command(only, tmp_path)
    assert cmd[-1] == str(tmp_path / "blueprint.rbl") and Path(cmd[-1]).exists()


def test_view_of_a_run_directory_fits_the_blueprint_to_its_data(inproc_run, tmp_path):
    from hil.view import command
    out, _ = inproc_run
    cmd = command(out, tmp_path)
    rbl = Path(cmd[-1])
    assert rbl.suffix == ".rbl" and rbl.stat().st_size > 0
    assert [s[0] for s in stores(rbl)] == ["blueprint"]


def test_the_3d_view_tracks_an_entity_with_geometry(inproc_run):
    """rerun's camera follows the tracked entity's own bounding box: it must be the body, not the pose's parent."""
    from hil.blueprint import build
    out, _ = inproc_run
    (view,) = [v for v in views(build().root_container) if type(v).__name__ == "Spatial3DView"]
    (tracked,) = view.properties["EyeControls3D"].tracking_entity.as_arrow_array().to_pylist()
    assert tracked == "/world/car/body" and tracked in rows(out / "plant.rrd", static=True)


def test_view_web_serves_on_the_ports_given_without_a_browser(inproc_run, tmp_path):
    from hil.view import command
    out, _ = inproc_run
    cmd = command(out, tmp_path, web=True, port=19876, web_port=19090, open_browser=False)
    assert cmd[3:10] == ["--bind", "127.0.0.1", "--serve-web", "--port", "19876", "--web-viewer-port", "19090"]
    web = command(out, tmp_path, web=True)
    assert "--web-viewer" in web and "--port" not in web


def test_cones_turn_red_when_first_hit_as_the_kpi_counts_them(inproc_run):
    """The 3-D view's cone colours change once per cone the ISO 3888-2 KPI counts, with a plant event each."""
    out, res = inproc_run
    hit = res.report["iso3888_2"]["cones_hit"]
    temporal = rows(out / "plant.rrd")
    assert temporal.get("/world/cones", 0) == 1 + len(set(res.report["iso3888_2"]["cones"]))    # start + each hit
    assert temporal.get("/plant/events", 0) >= hit


def test_compare_writes_the_figures_and_embeds_them(tmp_path):
    setups = [resolve("iso7401_step", "sedan", m, sets={"duration_s": 2.0}) for m in ("none", "integrated")]
    compare(setups, tmp_path, log=None)
    md = (tmp_path / "compare.md").read_text()
    for name in FIGURES:
        assert (tmp_path / name).stat().st_size > 10_000
        assert f"]({name})" in md
    assert not list(tmp_path.rglob("*.rrd"))                         # logging off
    assert [r["mode"] for r in json.loads((tmp_path / "compare.json").read_text())] == ["none", "integrated"]


def wait_until_saved(path: Path, entity: str, count: int, timeout_s: float = 20.0) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            if path.exists() and rows(path)[entity] >= count:
                return
        except Exception:               # caught mid-write: read again
            pass
        time.sleep(0.2)


def test_live_streams_all_three_shares_to_a_local_server(tmp_path):
    """--live: a local rerun server that saves what it receives (no viewer window) gets one recording."""
    from hil.rerun_log import live
    from hil.screenshot import free_port
    from rrlog.target import viewer_listening
    port = free_port()
    import rerun_cli
    saved = tmp_path / "live.rrd"
    binary = Path(rerun_cli.__file__).parent / "rerun"              # the binary itself, so SIGINT reaches it
    server = subprocess.Popen([str(binary), "--save", str(saved), "--bind", "127.0.0.1", "--port", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        end = time.monotonic() + 20.0
        while not viewer_listening(f"127.0.0.1:{port}") and time.monotonic() < end:
            time.sleep(0.1)
        res = run_one(resolve("iso7401_step", "sedan", "integrated", sets={"duration_s": 1.5}), tmp_path / "run",
                      log=live(f"127.0.0.1:{port}"))
        wait_until_saved(saved, "/hil/events", 2)       # a loaded server may still be writing what it received
    finally:
        server.send_signal(signal.SIGINT)
        try:
            server.wait(20.0)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
    assert not list((tmp_path / "run").glob("*.rrd"))
    assert sum(s[0] == "recording" for s in stores(saved)) == 1
    got = rows(saved)
    assert got["/plant/vehicle/yaw_rate"] == len(res.truth["time_s"]) and got["/ecu/commands/afs"] == len(res.ecu)
    assert got["/hil/events"] == 2


def test_every_view_of_the_blueprint_shows_logged_entities(inproc_run):
    """Each expression names logged entities (timing and process events come from the real processes only)."""
    from hil.blueprint import build
    out, _ = inproc_run
    logged = set()
    for p in ("plant", "ecu", "hil"):
        logged |= set(rows(out / f"{p}.rrd")) | set(rows(out / f"{p}.rrd", static=True))
    found = list(views(build().root_container))
    assert len(found) >= 12
    for v in found:
        for expr in [v.contents] if isinstance(v.contents, str) else v.contents:
            path = expr.replace("$origin", str(v.origin).rstrip("/"))
            if path.endswith("/**"):
                hit = any(e == path[:-3] or e.startswith(path[:-2]) for e in logged)
            else:
                hit = path in logged or "/timing/" in path or path.endswith("/events")
            assert hit, (v.name, expr)
