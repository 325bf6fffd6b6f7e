"""A process started alone says that nobody answers and exits with code 1 within its peer timeout, instead of
running on without a word; and it does not fall back to unauthenticated frames silently."""
import subprocess
import sys

import pytest

from hil.calibrate import write_for
from hil_support import ROOT
from plant_sim.params import load_vehicle


def run(argv, timeout=120):
    return subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def vm_file(tmp_path):
    path = tmp_path / "ecu_vehicle.toml"
    write_for(load_vehicle("sedan"), path)
    return path


@pytest.mark.parametrize("clock", ["realtime", "lockstep"])
def test_a_lone_ecu_gives_up(udp_spec, tmp_path, vm_file, clock):
    done = run(["-m", "ecu", "--bus", udp_spec, "--vehicle-model", str(vm_file), "--no-auth", "--clock", clock,
                "--peer-timeout", "1", "--out", str(tmp_path / "ecu")])
    assert done.returncode == 1, done
    assert "nobody answers: no sensor" in done.stdout and (tmp_path / "ecu" / "ecu.json").exists()


@pytest.mark.parametrize("clock", ["realtime", "lockstep"])
def test_a_lone_plant_gives_up(udp_spec, tmp_path, clock):
    done = run(["-m", "plant_sim", "serve", "--bus", udp_spec, "--scenario", "fmvss126_swd", "--no-auth",
                "--clock", clock, "--peer-timeout", "1", "--out", str(tmp_path / "plant")])
    assert done.returncode == 1, done
    assert "nobody answers: no command from the ECU" in done.stdout
    assert (tmp_path / "plant" / "truth.csv").exists()                     # its files are complete


def test_a_node_without_a_key_says_so(udp_spec, vm_file):
    done = run(["-m", "ecu", "--bus", udp_spec, "--vehicle-model", str(vm_file)])
    assert done.returncode == 2 and "no SecOC key: give --key-file FILE" in done.stderr
