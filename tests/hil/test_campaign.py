"""Campaigns: a spec expands into hashed cases; the same spec gives byte-identical results.csv whatever runs it
(one process, a local pool, a Dask cluster on loopback); an interrupted campaign resumes to the same rows; a failed
run is a row with its error; the summary's win rates and junit.xml say what the rows say."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

from config_support import edited, raises
from hil.campaign import engine as E
from hil.campaign import summary
from hil.campaign.run import CampaignConfig, run_campaign
from hil.campaign.spec import expand, load_spec, vehicle_sets
from hil_support import ROOT, WALL_CLOCK
from plant_sim.params import load_vehicle

TINY = Path(__file__).parent / "data" / "tiny_campaign.toml"


def campaign(out: Path, **kw) -> int:
    return run_campaign(CampaignConfig(TINY, out, **kw), log=lambda *a: None)


# --- the spec -----------------------------------------------------------------------------------------------

def test_a_spec_expands_into_hashed_cases():
    spec = load_spec(TINY)
    cases = expand(spec)
    assert [(c.family, c.variant) for c in cases] == [("swd", "nominal"), ("swd", "heavy"), ("dlc", "nominal")]
    assert len({c.id for c in cases}) == 3 and expand(spec) == cases            # ids from the settings alone
    heavy = dict(cases[1].sets)
    sedan = load_vehicle("sedan").spec.body
    assert heavy["vehicle.body.mass_kg"] == pytest.approx(1.25 * sedan.mass_kg)
    assert heavy["vehicle.body.cg_height_m"] == pytest.approx(sedan.cg_height_m + 0.05)
    drawn = dict(cases[2].sets)["speed.initial_kmh"]
    assert 50.0 <= drawn <= 60.0 and drawn == round(drawn, 4)                     # seeded, rounded
    assert cases[0].modes == ("none", "esp")


def test_variants_are_relative_to_each_vehicle():
    spec = load_spec(ROOT / "campaigns" / "standard.toml")
    for name in ("sedan", "suv"):
        sets = vehicle_sets(name, spec.variants["loaded"])
        assert sets["vehicle.body.mass_kg"] == pytest.approx(1.2 * load_vehicle(name).spec.body.mass_kg)


def test_the_shipped_campaigns_load():
    for name, runs in (("smoke", None), ("standard", 324), ("training", None), ("validation", None)):
        spec = load_spec(ROOT / "campaigns" / f"{name}.toml")
        cases = expand(spec, lambda vehicle, variant: 25.0)          # A stands in: only the counts matter here
        n = sum(len(c.modes) for c in cases)
        assert runs is None or n == runs, (name, n)


@pytest.mark.parametrize("old,new,key,words", [
    ('modes = ["none", "esp"]', 'modes = ["none", "turbo"]', "modes", "unknown mode 'turbo'"),
    ('time_limit_s = 120', 'time_limits = 120', "time_limits", "unknown key"),
    ('{ uniform = [50.0, 60.0] }', '{ uniform = [50.0] }', "family[1].sample.speed.initial_kmh.uniform",
     "two numbers"),
    ('variants = ["nominal", "heavy"]', 'variants = ["nominal", "light"]', "family[0].variants",
     "unknown variant 'light'"),
    ('"steering.amplitude_deg" = [150.0]', '"steering.amplitude_deg" = []', "family[0].grid.steering.amplitude_deg",
     "non-empty list"),
])
def test_bad_specs_name_the_file_and_the_key(tmp_path, old, new, key, words):
    raises(load_spec, edited(TINY, tmp_path, old, new), key, words)


# --- running it ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    assert campaign(out, workers=1) == 0
    return out


@WALL_CLOCK
def test_results_are_the_same_whatever_runs_them(serial, tmp_path):
    assert campaign(tmp_path / "pool", workers=2) == 0
    assert campaign(tmp_path / "dask", workers=2, engine="dask") == 0
    want = (serial / "results.csv").read_bytes()
    assert (tmp_path / "pool" / "results.csv").read_bytes() == want
    assert (tmp_path / "dask" / "results.csv").read_bytes() == want
    rows = (serial / "results.csv").read_text().splitlines()
    assert len(rows) == 1 + 6
    for name in ("results.parquet", "timing.csv", "summary.md", "summary.json", "junit.xml"):
        assert (tmp_path / "dask" / name).stat().st_size > 0, name


def test_results_hold_settings_kpis_and_verdicts(serial):
    import pyarrow.parquet as pq
    t = pq.read_table(serial / "results.parquet").to_pylist()
    assert [r["mode"] for r in t] == ["none", "esp"] * 3
    assert all(r["error"] == "" for r in t)
    swd = [r for r in t if r["family"] == "swd"]
    assert {r["verdict"] for r in swd} <= {"FAIL", "n/e"}           # no A given: stable runs have no verdict
    assert all(r["fmvss126.yaw_ratio_cos_1_00"] is not None for r in swd)
    dlc = [r for r in t if r["family"] == "dlc"]
    assert all(r["verdict"] in ("pass", "FAIL") and r["friction"] == 1.0 for r in dlc)
    assert all(r["false_alarm"] is False and r["sensor_flag_s"] is None for r in t)    # no sensor was faulty
    timing = (serial / "timing.csv").read_text().splitlines()
    assert timing[0] == "id,wall_s,run_s,worker" and len(timing) == 7
    assert "wall_s" not in (serial / "results.csv").read_text().splitlines()[0]   # reproducible: no clocks


def test_junit_has_one_case_per_run_and_the_failures(serial):
    root = ET.parse(serial / "junit.xml").getroot()
    cases = root.findall(".//testcase")
    rows = json.loads((serial / "summary.json").read_text())
    assert len(cases) == 6 == rows["runs"]
    failed = [c for c in cases if c.find("failure") is not None]
    with open(serial / "results.csv", newline="") as f:
        body = list(csv.DictReader(f))
    bad = [r for r in body if r["verdict"] == "FAIL" or r["spun"] == "true" or r["rolled_over"] == "true"]
    assert bad
    assert len(failed) == len(bad) and sum(int(s.get("failures")) for s in root.findall("testsuite")) == len(bad)
    assert all("python -m hil run" in c.find("failure").text for c in failed)


@WALL_CLOCK
def test_an_interrupted_campaign_resumes_to_the_same_rows(tmp_path):
    """Twelve amplitudes, so that Ctrl-C lands while the campaign runs."""
    spec = edited(TINY, tmp_path, '"steering.amplitude_deg" = [150.0]',
                  '"steering.amplitude_deg" = [' + ", ".join(f"{a:.1f}" for a in range(60, 180, 10)) + "]")
    whole, out = tmp_path / "whole", tmp_path / "resumed"
    assert run_campaign(CampaignConfig(spec, whole, workers=1), log=lambda *a: None) == 0
    proc = subprocess.Popen([sys.executable, "-m", "hil", "campaign", str(spec), "--out", str(out), "--workers", "1"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    journal = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not journal.exists() or len(journal.read_text().splitlines()) < 2):
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    output, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, output
    partial = (out / "results.csv").read_text().splitlines()
    total = len((whole / "results.csv").read_text().splitlines()) - 1
    assert 2 <= len(partial) - 1 < total, output
    assert json.loads((out / "summary.json").read_text())["complete"] is False
    assert run_campaign(CampaignConfig(spec, out, workers=1, resume=True), log=lambda *a: None) == 0
    assert (out / "results.csv").read_bytes() == (whole / "results.csv").read_bytes()
    assert len((out / "runs.jsonl").read_text().splitlines()) == total          # none was run twice


def test_a_run_over_its_time_limit_is_a_row_with_its_error(tmp_path):
    spec = edited(TINY, tmp_path, "time_limit_s = 120", "time_limit_s = 0.001")
    assert run_campaign(CampaignConfig(spec, tmp_path / "out", workers=1), log=lambda *a: None) == 0
    lines = (tmp_path / "out" / "results.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert len(lines) == 7 and all("RunTimeLimit: over its time limit" in line for line in lines[1:])
    assert header[-1] == "error"
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["errors"] == 6 and s["complete"]


# --- the engine and the summary on their own --------------------------------------------------------------------

def _die_on_two(x):
    if x == 2:
        os._exit(3)                     # a worker that dies under its task (a segfault, the OOM killer)
    return x * 10


def test_a_worker_that_dies_is_a_result_not_a_lost_batch():
    pool = E.Pool(2)
    try:
        got = dict(pool.run(_die_on_two, [1, 2, 3, 4], lambda t, why: f"died: {t}"))
    finally:
        pool.close()
    assert got == {0: 10, 1: "died: 2", 2: 30, 3: 40}


def test_win_rates_and_bests_from_rows():
    def row(case, mode, yaw, beta):
        return {"case_id": case, "mode": mode, "family": "f", "friction": 1.0, "error": "",
                "yaw_rate_rms_error_dps": yaw, "peak_sideslip_deg": beta, "speed_loss_kmh": 1.0}
    rows = [row("a", "x", 1.0, 5.0), row("a", "y", 2.0, 4.0), row("b", "x", 3.0, 3.0), row("b", "y", 2.5, 6.0),
            row("c", "x", 0.5, 1.0), row("c", "y", 0.7, 1.0)]
    w = summary.win_rates(rows, ["x", "y"])
    assert w["yaw_rate_rms_error_dps"]["x"]["y"] == pytest.approx(2 / 3)
    assert w["peak_sideslip_deg"]["y"]["x"] == pytest.approx(1 / 3)            # a tie is no win
    g = summary.groups(rows, ["x", "y"])[0]
    assert g["kpi"]["yaw_rate_rms_error_dps"]["best"] == "x" and g["cases"] == 3


def test_false_alarms_are_the_flagged_runs_without_injected_faults():
    rows = [{"id": "a-x", "mode": "x", "false_alarm": True}, {"id": "b-x", "mode": "x", "false_alarm": False},
            {"id": "a-y", "mode": "y", "false_alarm": None}]
    assert summary.false_alarms(rows, ["x", "y"]) == {"x": ["a-x"], "y": []}


def test_the_reproducing_command_is_the_run():
    row = {"scenario": "iso3888_2", "vehicle": "suv", "mode": "esp", "fmvss_a_deg": None, "id": "abc-esp",
           "sets": json.dumps({"road.mu": 0.3, "speed.initial_kmh": 45.0})}
    assert summary.command(row) == ("python -m hil run --bus inproc --scenario iso3888_2 --vehicle suv --mode esp"
                                    " --set road.mu=0.3 --set speed.initial_kmh=45.0 --out runs/repro/abc-esp")
