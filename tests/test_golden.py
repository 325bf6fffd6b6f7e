"""Refactors keep behaviour: the fixed in-process runs of tests/golden/runs.py give byte-identical files.

A deliberate change of behaviour regenerates the hashes (`python tests/golden/runs.py --update`) in its own commit.
"""
import importlib.util
import json
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location("golden_runs", Path(__file__).parent / "golden" / "runs.py")
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)
EXPECTED = json.loads(golden.HASHES.read_text())


def test_every_run_has_hashes():
    assert sorted(EXPECTED) == sorted(name for name, *_ in golden.RUNS)
    assert len(EXPECTED) >= 15


@pytest.mark.parametrize("name", [r[0] for r in golden.RUNS])
def test_outputs_byte_identical(name, tmp_path):
    got = golden.run(name, tmp_path)
    differ = [f for f in golden.FILES if got[f] != EXPECTED[name][f]]
    assert not differ, f"{name}: {', '.join(differ)} changed (files kept in {tmp_path})"
