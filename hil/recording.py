"""How runs are recorded (a choice made on the command line, kept apart from the logging itself in rerun_log.py so
that the command line stays light): files in each run's directory, live to a viewer on this machine, or none."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rrlog import Target
from rrlog.target import DEFAULT_LIVE, loopback_address, viewer_listening


@dataclass(frozen=True)
class Logging:
    """How runs are recorded: files in each run's directory, or live to a viewer on this machine."""
    live: str | None = None

    def target(self, out: Path | None) -> Target | None:
        if self.live:
            return Target.new(live=self.live)
        return None if out is None else Target.new(dir=out)


FILES = Logging()


def live(address: str | None = DEFAULT_LIVE) -> Logging:
    """Live logging, once a viewer is listening at the address."""
    address = loopback_address(address or DEFAULT_LIVE)
    if not viewer_listening(address):
        raise ValueError(f"no viewer listening on {address}: start one with `python -m hil view --live {address}`")
    return Logging(address)
