"""Definitions every report uses, written once.

Spin: the car has spun when its sideslip at the CG exceeded SPIN_SIDESLIP_DEG while it was moving. Beyond about
20 deg the rear axle is far past its force peak on any road, the yaw moment the front tyres can make no longer
grows with steering, and a driver cannot bring the car back (the beta-method phase plane's stable region of a
passenger car lies within about +-10 to 15 deg).
Moving: faster than MOVING_SPEED_MPS; below it sideslip is undefined in practice (at standstill any velocity
direction reads as a sideslip up to 180 deg), so peak sideslip and the spin test ignore those samples.
Rollover: the body rolled beyond ROLLOVER_ROLL_DEG. Past the static stability angle atan(t / 2 h) (about 55 deg for
the sedan, 47 deg for the SUV) gravity alone completes the roll, and the model (tyres, suspension on a flat road)
is not valid beyond it: the plant ends the run there.
"""
from __future__ import annotations

import math

SPIN_SIDESLIP_DEG = 20.0
SPIN_SIDESLIP_RAD = math.radians(SPIN_SIDESLIP_DEG)
MOVING_SPEED_MPS = 3.0
ROLLOVER_ROLL_DEG = 60.0
ROLLOVER_ROLL_RAD = math.radians(ROLLOVER_ROLL_DEG)
