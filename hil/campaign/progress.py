"""Progress of a batch: a bar with rate and ETA on a terminal (tqdm), one line every so many runs otherwise (a CI
log)."""
from __future__ import annotations

import sys
import time

LINES = 20                 # about this many lines for a whole batch when not on a terminal


def _duration(s: float) -> str:
    s = int(round(s))
    return f"{s // 60} min {s % 60:02d} s" if s >= 60 else f"{s} s"


class Progress:
    def __init__(self, total: int, what: str = "runs", stream=None):
        self.total, self.what, self.done, self.failed = total, what, 0, 0
        self.stream = stream or sys.stderr
        self.start = time.monotonic()
        self.every = max(1, total // LINES)
        self.bar = None
        if self.stream.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, unit=" runs", file=self.stream, dynamic_ncols=True, smoothing=0.1)

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += failed
        if self.bar is not None:
            self.bar.update(1)
            if self.failed:
                self.bar.set_postfix_str(f"{self.failed} failed", refresh=False)
        elif self.done % self.every == 0 or self.done == self.total:
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def line(self) -> str:
        elapsed = time.monotonic() - self.start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        tail = f", ETA {_duration(eta)}" if self.done < self.total and rate > 0 else f" in {_duration(elapsed)}"
        errs = f", {self.failed} failed" if self.failed else ""
        return (f"[campaign] {self.done}/{self.total} {self.what} ({100 * self.done / max(self.total, 1):.0f} %),"
                f" {rate:.2f}/s{errs}{tail}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
