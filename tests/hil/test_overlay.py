"""A directory of runs opens as one recording per group in which every run's curves overlay (the paper's figures)."""
from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ecu.modes import MODES as ALL_MODES
from hil import overlay
from hil.campaign.run import RUNS_DIR, CampaignConfig, run_campaign
from hil.compare import compare
from hil.recording import FILES
from hil.runner import resolve
from rrlog import palette as P
from rrlog.readback import rows, stores

MODES = ("none", "esp", "integrated")
TINY = Path(__file__).parent / "data" / "tiny_campaign.toml"


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    compare([resolve("paper_sine", "sedan", m, sets={"duration_s": 1.5}) for m in MODES], out, log=FILES, workers=1)
    return out


def _rows_of(path: Path) -> int:
    with open(path, newline="") as f:
        return sum(1 for _ in csv.reader(f)) - 1


def test_every_mode_overlays_in_each_paper_plot(compared, tmp_path):
    assert list(overlay.groups(compared)) == [compared]
    (path,) = overlay.write(compared, tmp_path)
    assert [s[0] for s in stores(path)] == ["recording", "blueprint"]
    got = rows(path)
    n_truth, n_ecu = _rows_of(compared / "none" / "truth.csv"), _rows_of(compared / "none" / "ecu.csv")
    for _, entities in overlay.PLOTS:
        for e in entities:
            for m in MODES:
                want = n_ecu if e.startswith("ecu/") else n_truth
                assert got[f"/{overlay.ROOT}/{e}/{m}"] == want, (e, m)
    # every plot of the blueprint shows one curve per mode
    bp = overlay.blueprint()
    plots = list(bp.root_container.contents)
    assert len(plots) == len(overlay.PLOTS)
    for view, (_, entities) in zip(plots, overlay.PLOTS):
        shown = [p for p in got if any(p.startswith(c.removesuffix("**")) for c in view.contents)]
        assert len(shown) == len(MODES) * len(entities), view.name


def test_each_mode_has_its_own_colour_that_reads_in_both_themes():
    colours = [overlay.colour(i, m) for i, m in enumerate(ALL_MODES)]
    assert len(set(colours)) == len(colours)
    assert all(P.reads_in_both_themes(c) for c in colours)


def test_view_of_a_compare_directory_opens_the_overlay_first(compared, tmp_path):
    env = {**os.environ, "TMPDIR": str(tmp_path)}          # where the printed command's overlays stay
    line = subprocess.run([sys.executable, "-m", "hil", "view", str(compared), "--dry-run"], capture_output=True,
                          text=True, check=True, env=env).stdout.split()
    files = [Path(x) for x in line if x.endswith((".rrd", ".rbl"))]
    assert files[0].name == f"overlay_{compared.name}.rrd" and files[0].exists()
    assert all(compared / m / "plant.rrd" in files for m in MODES)     # and each mode's own recording


def test_a_single_run_has_no_overlay(compared):
    assert overlay.groups(compared / "none") == {}


def test_a_campaign_that_keeps_its_runs_overlays_each_case(tmp_path):
    out = tmp_path / "campaign"
    assert run_campaign(CampaignConfig(TINY, out, workers=1, keep_runs=True), log=lambda *a: None) == 0
    with open(out / "results.csv", newline="") as f:
        results = list(csv.DictReader(f))
    found = overlay.groups(out)
    assert sorted(g.name for g in found) == sorted({r["case_id"] for r in results})
    for group, runs in found.items():
        assert group.parent == out / RUNS_DIR
        assert sorted(r.name for r in runs) == sorted(r["mode"] for r in results if r["case_id"] == group.name)
