"""The plant's recording, journaled to disk row by row as it fills: a killed plant still leaves every row it
recorded (in real time but the last millisecond's: a sensor step's row is written by the step after it), and a
reader rebuilds the exact Recording (full precision) to compute truth.csv and the KPIs from.

File: an 8-byte magic, then the recording interval, the row width and a digest of the layout's slot names (float64
each), then one row of float64 per record: t, the states, the signals, the inputs (as `layout` declares them).
"""
from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np

from common.outfiles import GuardedFile

from . import layout as L
from .plant import Recording
from .simulate import Run

MAGIC = b"HILREC2\0"
WIDTH = 1 + L.N_STATE + L.N_OUT + L.N_INPUT
LAYOUT_DIGEST = float(zlib.crc32(",".join(L.STATE.slot_names() + L.OUTPUT.slot_names()
                                          + L.INPUT.slot_names()).encode()))
HEADER = 8 + 3 * 8


def filled_rows(run: Run) -> int:
    """Rows recorded so far: row r holds the state at the start of step r * every."""
    return min((run.k + run.every - 1) // run.every, run.rec.t.size)


class Journal:
    def __init__(self, path: str | Path, dt: float):
        self._f = GuardedFile(path, "wb", buffering=0)     # a failed write: named, the file marked incomplete
        self._f.write(MAGIC + np.array([dt, WIDTH, LAYOUT_DIGEST], dtype="<f8").tobytes())
        self.rows = 0

    def sync(self, run: Run) -> None:
        n = filled_rows(run)
        if n <= self.rows:
            return
        r, a = run.rec, self.rows
        block = np.hstack([r.t[a:n, None], r.x[a:n], r.y[a:n], r.u[a:n]]).astype("<f8")
        self._f.write(block.tobytes())
        self.rows = n

    def close(self) -> None:
        self._f.close()


def read_journal(path: str | Path) -> Recording:
    raw = Path(path).read_bytes()
    if raw[:8] != MAGIC:
        raise ValueError(f"{path}: not a plant journal")
    dt, width, digest = np.frombuffer(raw, "<f8", 3, 8)
    if int(width) != WIDTH or digest != LAYOUT_DIGEST:
        raise ValueError(f"{path}: rows of {int(width)} values in another layout; this version writes {WIDTH}")
    body = raw[HEADER:]
    body = body[:len(body) // (WIDTH * 8) * WIDTH * 8]      # a row cut by a kill is dropped
    data = np.frombuffer(body, "<f8").reshape(-1, WIDTH)
    cut = np.cumsum([1, L.N_STATE, L.N_OUT])

    def part(a, b):
        return np.ascontiguousarray(data[:, a:b], dtype=float)

    return Recording(part(0, 1)[:, 0].copy(), part(cut[0], cut[1]), part(cut[1], cut[2]), part(cut[2], WIDTH),
                     float(dt))
