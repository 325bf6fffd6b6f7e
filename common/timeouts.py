"""Start-up timeouts that scale with the machine: HIL_TIMEOUT_SCALE (default 1) multiplies every wait for a process
to start, so a slow host (an emulated VM runs about 10x slower) or a loaded one does not fail a run that would have
started. The loop's own timing (deadlines, E2E timeouts, hang detection) is not scaled: it is what is measured."""
from __future__ import annotations

import math
import os

ENV = "HIL_TIMEOUT_SCALE"


def timeout_scale() -> float:
    text = os.environ.get(ENV, "1")
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 1.0 <= value < math.inf:
        raise ValueError(f"{ENV}={text!r}: expected a factor of at least 1")
    return value


def start_timeout(seconds: float) -> float:
    """`seconds` of waiting for a process to start, on this machine."""
    return seconds * timeout_scale()
