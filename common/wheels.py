"""The wheel order every vector, frame, file and plot uses: front-left, front-right, rear-left, rear-right."""
from __future__ import annotations

WHEELS = ("fl", "fr", "rl", "rr")
N_WHEELS = len(WHEELS)
FL, FR, RL, RR = range(N_WHEELS)
FRONT = (True, True, False, False)
LEFT = (True, False, True, False)           # ISO 8855: y points left


def is_front(i: int) -> bool:
    return FRONT[i]


def side(i: int) -> float:
    """+1 for a left wheel, -1 for a right one (its lateral position's sign)."""
    return 1.0 if LEFT[i] else -1.0


def other_side(i: int) -> int:
    """The wheel on the same axle, other side."""
    return i + 1 if LEFT[i] else i - 1
