"""bench.json: one entry per figure (name, value, unit, and where there is one its baseline and the ratio)."""
from __future__ import annotations

import json
import platform
import time
from pathlib import Path


class BenchFile:
    def __init__(self, path: str | Path = "bench.json"):
        self.path = Path(path)
        self.entries: list[dict] = []

    def add(self, name: str, value: float, unit: str, baseline: float | None = None,
            baseline_name: str | None = None, note: str = "") -> dict:
        e = {"name": name, "value": value, "unit": unit}
        if baseline is not None:
            e["baseline"] = baseline
            e["baseline_name"] = baseline_name or ""
            e["ratio"] = value / baseline if baseline else None
        if note:
            e["note"] = note
        self.entries.append(e)
        return e

    def write(self) -> None:
        doc = {"machine": {"python": platform.python_version(), "platform": platform.platform(),
                           "processor": platform.processor() or platform.machine()},
               "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "entries": self.entries}
        self.path.write_text(json.dumps(doc, indent=2) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> "BenchFile":
        """A bench.json written before, to print or to put in the README again."""
        b = cls(path)
        b.entries = json.loads(b.path.read_text())["entries"]
        return b

    def markdown(self) -> str:
        """The figures as the README's table: value with unit, the baseline measured in the same run, the ratio."""
        lines = ["| figure | value | baseline (same run) | ratio |", "|---|---|---|---|"]
        for e in self.entries:
            base = f"{e['baseline_name']}: {e['baseline']:.4g} {e['unit']}" if "baseline" in e else ""
            ratio = f"{e['ratio']:.3g}" if e.get("ratio") is not None else ""
            note = f" ({e['note']})" if e.get("note") else ""
            lines.append(f"| {e['name']}{note} | {e['value']:.4g} {e['unit']} | {base} | {ratio} |")
        return "\n".join(lines)

    def table(self) -> str:
        rows = [("figure", "value", "unit", "baseline", "ratio")]
        for e in self.entries:
            base = f"{e['baseline']:.4g} ({e['baseline_name']})" if "baseline" in e else ""
            ratio = f"{e['ratio']:.3g}" if e.get("ratio") is not None else ""
            rows.append((e["name"], f"{e['value']:.4g}", e["unit"], base, ratio))
        widths = [max(len(r[i]) for r in rows) for i in range(5)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        return "\n".join(lines)
