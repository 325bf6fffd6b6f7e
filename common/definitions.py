"""Definitions every report uses, written once."""
from __future__ import annotations

import math

SPIN_SIDESLIP_DEG = 30.0            # a run whose peak sideslip exceeds this has spun
SPIN_SIDESLIP_RAD = math.radians(SPIN_SIDESLIP_DEG)
