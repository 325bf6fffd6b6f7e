"""Run every ``vcan`` test in the vcan VM when this host has no vcan0.

One boot for the whole set: the VM is slow (about 5 s to boot, Python about
10x slower). Failing to start the VM is a failure, not a skip, so CI cannot
pass without the SocketCAN path having run; ``HIL_SKIP_VCAN_VM=1`` opts out.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from node.transport import vcan_ready
from hil_support import ROOT, WALL_CLOCK, seed_numba_cache

pytestmark = WALL_CLOCK
SCRIPT = ROOT / "tools" / "vcan-vm" / "run-in-vcan-vm"
TIMEOUT_S = 3000            # a hang guard only: on a loaded host the emulated VM takes two or three times its 10 min
# Numba settings follow the tests into the VM when the caller set them; HIL_NUMBA_SEED names the plant's kernels
# compiled here for a generic CPU (tests/hil_support.py), so the VM loads them instead of compiling for minutes.
PASS_ENV = "NUMBA_CACHE_DIR NUMBA_CPU_NAME NUMBA_CPU_FEATURES HIL_NUMBA_SEED HIL_TIMEOUT_SCALE"
VM_SLOWDOWN = 10            # the emulated VM runs about this much slower: its start-up waits scale with it
PYTEST = [sys.executable, "-m", "pytest", "-q", "-m", "vcan", "-p", "no:xdist", "-p", "no:cacheprovider"]


def vcan_tests() -> list[str]:
    """The node ids of every vcan test, collected on this host: collecting the whole suite in the VM (importing every
    test module through its slow file system) took it about two minutes, for six tests in two files."""
    tests = str(Path(__file__).parent.relative_to(ROOT))
    done = subprocess.run([*PYTEST, "--collect-only", tests], cwd=ROOT, capture_output=True, text=True, timeout=600)
    ids = [line for line in done.stdout.splitlines() if "::" in line and not line.startswith(" ")]
    assert done.returncode == 0 and ids, f"collecting the vcan tests failed:\n{done.stdout[-3000:]}{done.stderr[-3000:]}"
    return ids


def run_in_vm(command: list[str]) -> tuple[int, str]:
    """Exit status and output of ``command`` in the VM; kills the VM on timeout."""
    env = {**os.environ, "HIL_NUMBA_SEED": str(seed_numba_cache()), "HIL_TIMEOUT_SCALE": str(VM_SLOWDOWN),
           "VCAN_VM_ENV": f"{os.environ.get('VCAN_VM_ENV', '')} {PASS_ENV}".strip()}
    proc = subprocess.Popen([str(SCRIPT), *command], cwd=ROOT, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        pytest.fail(f"vcan VM still running after {TIMEOUT_S} s:\n{out[-4000:]}")
    return proc.returncode, out


def counts(output: str) -> dict[str, int]:
    """Outcome counts from pytest's closing line."""
    lines = [line for line in output.splitlines() if re.search(r"\bin [\d.]+s\b", line)]
    found = re.findall(r"(\d+) (passed|failed|skipped|errors?|xfailed|xpassed)", lines[-1] if lines else "")
    return {word: int(n) for n, word in found}


def test_vcan_tests_pass_in_vm():
    ok, why = vcan_ready()
    if ok:
        pytest.skip("this host has vcan0: the vcan tests run directly")
    if os.environ.get("HIL_SKIP_VCAN_VM") == "1":
        pytest.skip(f"HIL_SKIP_VCAN_VM=1: vcan tests not run (host: {why})")
    ids = vcan_tests()
    status, output = run_in_vm([*PYTEST, *ids])
    tally = counts(output)
    report = f"vcan tests in the VM (exit {status}, {tally}):\n{output[-6000:]}"
    assert status == 0, report
    assert tally.get("passed", 0) == len(ids), report
    assert set(tally) == {"passed"}, report  # a skip inside the VM means vcan0 was missed
