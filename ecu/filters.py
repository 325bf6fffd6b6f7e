"""The first-order lag the ECU's signals share (the reference's understeer lag, the plausibility monitor's
low-passes): backward Euler, started at its first input."""
from __future__ import annotations


def lag(previous: float | None, target: float, dt: float, tau: float) -> float:
    """A first-order lag's next value (the target itself to start, or with no lag)."""
    return target if previous is None else previous + dt / (tau + dt) * (target - previous)
