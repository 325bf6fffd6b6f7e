"""numba for the project's kernels (the plant's model, the frame packer), with a compile cache that follows the
sources.

Numba's cache does not notice when a kernel's callees in other files change, so the cache lives in a directory
named after a hash of the sources the kernels are built from (`plant_sim`, `common` and `dbc`): any edit gets a
fresh cache. Only kernel modules import this one, so configuration never imports numba.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

__all__ = ["njit"]

SOURCES = tuple(Path(__file__).parents[1] / p for p in ("plant_sim", "common", "dbc"))


def cache_dir() -> str:
    digest = hashlib.sha1()
    for root in SOURCES:
        for src in sorted(root.rglob("*.py")):
            digest.update(src.relative_to(root.parent).as_posix().encode())
            digest.update(src.read_bytes())
    base = os.environ.get("PLANT_SIM_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "chassis-hil")
    return os.path.join(base, "numba-" + digest.hexdigest()[:16])


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = cache_dir()
