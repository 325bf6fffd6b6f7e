"""A campaign's records: the journal it appends each finished run to (so an interrupted campaign keeps what is
done and `--resume` goes on from it), and the tables written from it: results.csv and results.parquet (one row
per run, only what physics and control decide) and timing.csv (the wall-clock figures).
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

JOURNAL = "runs.jsonl"


class Journal:
    """One JSON line per finished run, flushed as it comes; a line cut by a kill is ignored on reading."""

    def __init__(self, out: Path, resume: bool):
        self.path = out / JOURNAL
        self.done: dict[str, dict] = read_journal(self.path) if resume else {}
        if not resume:
            self.path.write_text("")
        self._f = open(self.path, "a", buffering=1)

    def add(self, result: dict) -> None:
        self._f.write(json.dumps(result, allow_nan=True) + "\n")
        self._f.flush()
        self.done[result["row"]["id"]] = result

    def close(self) -> None:
        self._f.close()


def read_journal(path: Path) -> dict[str, dict]:
    out = {}
    if not path.exists():
        return out
    for line in path.read_text().splitlines():
        try:
            r = json.loads(line)
            out[r["row"]["id"]] = r
        except (ValueError, KeyError, TypeError):
            continue                      # the line a kill cut off
    return out


LAST = ("verdict", "spun", "rolled_over", "rolled_over_s", "error")     # the verdicts close every row


def columns(rows: list[dict]) -> list[str]:
    """Every key of the rows, in the order they first appear (the rows come in the spec's order), the verdicts
    last."""
    seen: dict[str, None] = {}
    for r in rows:
        for k in r:
            seen.setdefault(k, None)
    return [k for k in seen if k not in LAST] + [k for k in LAST if k in seen]


def cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_csv(path: Path, rows: list[dict], names: list[str]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for r in rows:
            w.writerow([cell(r.get(n)) for n in names])


def _arrow_type(values: list):
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.bool_()
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.int64()
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.float64()
    return pa.string()


def write_parquet(path: Path, rows: list[dict], names: list[str]) -> None:
    arrays, fields = [], []
    for n in names:
        values = [r.get(n) for r in rows]
        kind = _arrow_type(values)
        if kind == pa.string():
            values = [None if v is None else (cell(v) if not isinstance(v, str) else v) for v in values]
        elif kind == pa.float64():
            values = [None if v is None else float(v) for v in values]
        arrays.append(pa.array(values, type=kind))
        fields.append(pa.field(n, kind))
    pq.write_table(pa.Table.from_arrays(arrays, schema=pa.schema(fields)), path)


def write_tables(out: Path, results: list[dict]) -> list[dict]:
    """results.csv, results.parquet and timing.csv from the runs' results (in the spec's order); the rows."""
    rows = [r["row"] for r in results]
    names = columns(rows)
    write_csv(out / "results.csv", rows, names)
    write_parquet(out / "results.parquet", rows, names)
    timing = [r["timing"] for r in results]
    write_csv(out / "timing.csv", timing, ["id", "wall_s", "run_s", "worker"])
    return rows


def finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
