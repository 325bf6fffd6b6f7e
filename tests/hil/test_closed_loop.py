"""The closed loop in one process through the DBC codec: determinism, estimator accuracy against the plant's truth,
the FMVSS 126 procedure, and the health of the exchange."""
import json
import subprocess
import sys

import numpy as np
import pytest

from hil.fmvss126 import amplitudes, procedure
from hil.runner import resolve, run_one


def estimator_error_deg(res):
    te = np.array([r["time_s"] for r in res.ecu])
    be = np.array([r["beta_est_rad"] for r in res.ecu])
    bt = np.interp(te, res.truth["time_s"], res.truth["sideslip_rad"])
    return np.degrees(np.abs(be - bt))


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
@pytest.mark.parametrize("scenario,sets", [("iso7401_step", {}), ("paper_sine", {"steering.road_wheel_amplitude_deg": 2.0}),
                                           ("ramp_steer", {"duration_s": 15.0})])
def test_sideslip_estimate_tracks_truth_in_the_linear_range(vehicle, scenario, sets):
    res = run_one(resolve(scenario, vehicle, "none", sets=sets))
    assert np.max(np.abs(res.truth["ay_mps2"])) < 5.5          # the linear range
    assert estimator_error_deg(res).max() < 1.0


def test_speed_estimate_ignores_the_braked_wheel():
    res = run_one(resolve("fmvss126_swd", "sedan", "esp", sets={"steering.amplitude_deg": 200.0}))
    assert max(res.report["kpi"]["peak_esp_request_bar"], 0) > 20
    te = np.array([r["time_s"] for r in res.ecu])
    ve = np.array([r["speed_est_mps"] for r in res.ecu])
    vt = np.interp(te, res.truth["time_s"], res.truth["vx_mps"])
    assert np.max(np.abs(ve - vt)) < 1.0


def test_inproc_run_is_bit_identical(tmp_path):
    a = run_one(resolve("fmvss126_swd", "suv", "integrated", sets={"steering.amplitude_deg": 220.0}), tmp_path / "a")
    b = run_one(resolve("fmvss126_swd", "suv", "integrated", sets={"steering.amplitude_deg": 220.0}), tmp_path / "b")
    assert (tmp_path / "a" / "truth.csv").read_bytes() == (tmp_path / "b" / "truth.csv").read_bytes()
    assert (tmp_path / "a" / "ecu.csv").read_bytes() == (tmp_path / "b" / "ecu.csv").read_bytes()
    assert a.report == b.report


def test_codec_exchange_is_clean():
    res = run_one(resolve("fmvss126_swd", "sedan", "integrated"))
    for side in ("ecu", "plant"):
        h = res.report["health"][side]
        for k in ("crc_errors", "counter_jumps", "frames_lost", "wrong_length", "timeouts", "repeated"):
            assert h[f"total.{k}"] == 0, (side, k)
        assert h["unknown_id"] == 0
    n = len(res.ecu)
    assert res.report["health"]["ecu"]["ESC_Dynamics.accepted"] == n


@pytest.mark.parametrize("duration_s, yaw_error", [(0.95, False), (2.5, True)])
def test_a_run_cut_short_keeps_its_general_kpis_and_says_why_the_standard_is_missing(duration_s, yaw_error):
    rep = run_one(resolve("fmvss126_swd", "sedan", "integrated", sets={"duration_s": duration_s})).report
    k = rep["kpi"]
    assert 40.0 < k["final_speed_kmh"] <= 80.5
    assert (k["yaw_rate_rms_error_dps"] is not None) == yaw_error      # steering starts at 1.0 s
    assert (k["peak_sideslip_deg"] > 0.5) == yaw_error                 # no sideslip before it
    assert rep["fmvss126"] is None and "COS + 1.75 s" in rep["fmvss126_error"]
    json.dumps(rep)                                                    # still a valid report.json


def test_fmvss126_amplitude_series():
    a = 25.0
    amps = amplitudes(a)
    assert amps[0] == pytest.approx(37.5) and amps[-1] == pytest.approx(270.0)
    assert np.allclose(np.diff(amps[:-1]), 12.5)
    assert amplitudes(50.0)[-1] == pytest.approx(300.0)        # 6.5 A = 325 deg, capped at 300


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
def test_integrated_passes_fmvss126_at_every_amplitude(vehicle, tmp_path):
    r = procedure(vehicle, "integrated", tmp_path)
    assert 15 < r["A_deg"] < 40
    assert all(run["pass"] for run in r["runs"]), r["runs"]
    assert (tmp_path / "fmvss126.md").exists()


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
def test_without_control_the_vehicles_fail_fmvss126(vehicle, tmp_path):
    r = procedure(vehicle, "none", tmp_path)
    assert not r["pass"]
    assert any(run["fail_reason"] or run["yaw_ratio_cos_1_00"] > 0.35 for run in r["runs"])


def test_compare_cli_writes_table(tmp_path):
    out = tmp_path / "cmp"
    subprocess.run([sys.executable, "-m", "hil", "compare", "--scenario", "paper_sine", "--vehicle", "sedan",
                    "--modes", "none,integrated", "--out", str(out)], check=True, capture_output=True)
    md = (out / "compare.md").read_text()
    assert "| none |" in md and "| integrated |" in md
    data = json.loads((out / "compare.json").read_text())
    assert [d["mode"] for d in data] == ["none", "integrated"]
    assert data[1]["kpi"]["yaw_rate_rms_error_dps"] < data[0]["kpi"]["yaw_rate_rms_error_dps"]


def test_the_kpis_yardstick_is_not_the_ecus_tuning():
    """Mode none leaves the car alone, so an ECU bound factor must not change its yaw-rate error: the KPIs'
    reference is the project's (hil.kpi.KPI_REFERENCE), not the one the ECU is tuned with."""
    sets = {"steering.amplitude_deg": 180.0}
    a = run_one(resolve("fmvss126_swd", "sedan", "none", sets=sets)).report["kpi"]
    b = run_one(resolve("fmvss126_swd", "sedan", "none",
                        sets={**sets, "ecu.reference.yaw_bound_factor": 0.5})).report["kpi"]
    assert a["yaw_rate_rms_error_dps"] == b["yaw_rate_rms_error_dps"] > 0
