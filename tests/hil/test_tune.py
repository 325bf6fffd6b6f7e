"""Tuning on a campaign: the objective's definition on hand-built rows (log ratios to no control, the penalty for a
case worse than it), the --param syntax, and a search on the tiny campaign that keeps only improving moves and
records every evaluation."""
import json
import math
from pathlib import Path

import pytest

from hil.campaign.tune import PENALTY, objective, parse_param, tune

TINY = Path(__file__).parent / "data" / "tiny_campaign.toml"


def row(case, rms, beta, spun=False, error=""):
    return {"case_id": case, "yaw_rate_rms_error_dps": rms, "peak_sideslip_deg": beta, "spun": spun,
            "rolled_over": False, "error": error}


def test_the_objective_is_the_mean_log_ratio_plus_the_share_worse_than_none():
    base = {"a": row("a", 9.0, 3.0), "b": row("b", 4.0, 1.0)}
    rows = [row("a", 4.0, 1.0), row("b", 4.0, 2.5)]              # b: sideslip beyond none's + 1 deg
    j, parts = objective(rows, base)
    logs = (math.log(5 / 10) + math.log(2 / 4) + math.log(5 / 5) + math.log(3.5 / 2)) / 2
    assert parts == {"mean_log_ratio": pytest.approx(logs), "worse_than_none": 1}
    assert j == pytest.approx(logs + PENALTY * 0.5)
    spun, _ = objective([row("a", 4.0, 1.0, spun=True), row("b", 4.0, 1.0)], base)
    assert spun == pytest.approx(objective([row("a", 4.0, 1.0), row("b", 4.0, 1.0)], base)[0] + PENALTY / 2)


def test_param_syntax():
    assert parse_param("ecu.esp.k_yaw_nmps=30000:1000:90000") == parse_param("esp.k_yaw_nmps=30000:1000:90000")
    p = parse_param("esp.k_beta_nmprad=80000")
    assert (p.key, p.value, p.lo, p.hi) == ("esp.k_beta_nmprad", 80000.0, -math.inf, math.inf)
    with pytest.raises(ValueError, match="KEY=START"):
        parse_param("esp.k_yaw_nmps")


def test_a_search_keeps_only_improving_moves(tmp_path):
    res = tune(TINY, "esp", [parse_param("esp.k_yaw_nmps=30000:1000:300000")], tmp_path, rounds=1, step=3.0,
               workers=1, log=lambda *_: None)
    hist = json.loads((tmp_path / "tune.json").read_text())["history"]
    assert len(hist) in (2, 3) and hist == res["history"]
    assert res["objective"] == min(h["objective"] for h in hist)
    assert res["best"] == next(h["values"] for h in hist if h["objective"] == res["objective"])
