"""Shared test setup.

``@pytest.mark.vcan`` marks a test that needs SocketCAN with vcan0 up. On a
host that has it, such tests run directly (one at a time across xdist
workers, since they share vcan0). Elsewhere they are skipped here and
tests/test_vcan_vm.py runs every one of them, from any test file, in a
single boot of the vcan VM (tools/vcan-vm).

Layout: the tests of each package live in tests/<package>/ (dbc, node, plant_sim, ecu, hil, rrlog, typedtoml);
the shared helpers (hil_support, config_support) stay here, in tests/, which this file puts on sys.path so that
every subfolder imports them. The subfolders have no __init__.py (one named like a source package would shadow
it), so pytest imports each test file by its basename: keep basenames unique across the tree. With tests/ on
sys.path, tests/node/ and the like would be found as namespace packages when the repository root is not on
sys.path (plain `pytest` rather than `python -m pytest`), so the root goes on it too: a regular package anywhere
on sys.path wins over a namespace directory.
"""

from __future__ import annotations

import fcntl
import os
import socket
import sys
import tempfile
import zlib
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
for _path in (TESTS, TESTS.parent):                 # the helpers from every subfolder; the source packages
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from node.transport import vcan_ready  # noqa: E402
from rrlog.privacy import rerun_env  # noqa: E402

VCAN_OK, VCAN_WHY = vcan_ready()


def pytest_configure(config: pytest.Config) -> None:
    # every rerun process a test starts (the viewer, `rerun rrd verify`) with rerun's usage analytics off
    os.environ.update(rerun_env())
    config.addinivalue_line(
        "markers",
        "vcan: needs SocketCAN with vcan0 up; without it on the host, "
        "tests/test_vcan_vm.py runs these in the vcan VM",
    )


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    if VCAN_OK:
        return
    skip = pytest.mark.skip(reason=f"host: {VCAN_WHY}; tests/test_vcan_vm.py runs it in the vcan VM")
    for item in items:
        if item.get_closest_marker("vcan"):
            item.add_marker(skip)


@pytest.fixture(autouse=True)
def _vcan_exclusive(request: pytest.FixtureRequest):
    """Serialise vcan tests across xdist workers: they all share vcan0."""
    if not request.node.get_closest_marker("vcan"):
        yield
        return
    with open(Path(tempfile.gettempdir()) / "chassis-hil-vcan0.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


@pytest.fixture
def udp_spec(request: pytest.FixtureRequest) -> str:
    """A ``udp:GROUP:PORT`` spec private to this test, so parallel tests never
    cross-talk: the group comes from the test id, the port is free now."""
    digest = zlib.crc32(request.node.nodeid.encode())
    group = f"239.74.{digest >> 8 & 0xFF}.{digest & 0xFF}"
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    return f"udp:{group}:{port}"
