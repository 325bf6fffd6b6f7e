"""Process faults the harness injects: `--inject ACTION:PROCESS@T`, T in seconds of plant time (as the bus
carries it in PLANT_SimTime), so the same fault lands at the same point in real time and in lock-step.

    kill:ecu@1.0      SIGKILL (no clean-up: the hard case)
    term:ecu@1.0      SIGTERM (a clean stop)
    stop:ecu@1.0      SIGSTOP: the process hangs (the harness must notice)
    restart:ecu@2.0   a new ECU process takes over (after a kill or term)

A restart's ECU is started with the others and stands by, set up (imports, bus, codec) but not stepping, until T:
its first cycle then follows T by one sensor sample, whatever the host's load does to a Python start-up (seconds
on a loaded machine). It starts as a rebooted ECU does: without the state, counters or latched faults of the one
it replaces, and without the frames that came before T.
"""
from __future__ import annotations

import math

import signal
from dataclasses import dataclass

ACTIONS = {"kill": signal.SIGKILL, "term": signal.SIGTERM, "stop": signal.SIGSTOP, "restart": None}
TARGETS = ("plant", "ecu")


@dataclass
class Injection:
    action: str
    target: str
    at_s: float
    done: bool = False

    def __str__(self) -> str:
        return f"{self.action}:{self.target}@{self.at_s:g}"


def parse_injection(text: str) -> Injection:
    head, sep, at = text.partition("@")
    action, _, target = head.partition(":")
    try:
        at_s = float(at)
    except ValueError:
        at_s = -1.0
    if not sep or action not in ACTIONS or target not in TARGETS or not 0.0 <= at_s < math.inf or (
            action == "restart" and target != "ecu"):
        raise ValueError(f"--inject {text!r}: expected ACTION:PROCESS@SECONDS with ACTION one of"
                         f" {', '.join(ACTIONS)} and PROCESS plant or ecu (restart: ecu only)")
    return Injection(action, target, at_s)
