"""Send schedule: which of a node's periodic frames are due, from their DBC cycle times."""
from __future__ import annotations

from .codec import Packer

EPS_S = 1e-9


class Schedule:
    def __init__(self, packer: Packer, t0: float = 0.0, exclude=()):
        """`exclude`: messages not on the schedule (an authenticator goes with the frames it covers)."""
        self.cycle = {name: cyc for name, _, cyc in packer.messages() if name not in exclude}
        self.next = {name: t0 for name in self.cycle}

    def due(self, t: float) -> list[str]:
        """Names due at time t, in frame-ID order; each is rescheduled on its absolute grid (no drift)."""
        out = []
        for name, cyc in self.cycle.items():
            if t + EPS_S >= self.next[name]:
                out.append(name)
                missed = int((t + EPS_S - self.next[name]) // cyc)
                self.next[name] += (missed + 1) * cyc
        return out
