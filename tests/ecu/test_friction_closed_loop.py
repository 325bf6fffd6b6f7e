"""The road friction target with the controllers acting: the ECU's own estimate (its core, in closed loop in this
process) against the plant's truth, scored as in test_friction.py (within 0.15 of the road's friction within 1 s of
the first use of more than half of it, and never more than 0.15 above it while the tyres are saturated).

test_friction.py holds the estimator to the target in mode `none`, where nothing but the driver acts. Here the
modes brake single wheels; the estimator takes each braked wheel's lateral capacity off on a friction ellipse
(ecu.friction), without which a wheel the ESP brakes reads as a lower friction. The target is missed in the cases
marked below, each with its measured figure: braking in a steady turn, on 0.6 the estimate stays at the prior for
about 2.2-2.6 s at three quarters of the friction (in mode `none` too: the tyres' curve tells the frictions apart
only near the limit; there the hypotheses' yaw responses differ by less than 0.1 deg and each axle's slip angle by
about 0.5 deg, the sideslip estimate's own uncertainty, so the evidence gathers at about 1.3 nats/s), and on a dry
road with the controllers acting the braking's onset shows more understeer than the model, which the hypotheses
with a saturated rear explain (a dry road taken for 0.7-0.8 for about 3 s); and on a dry road the SUV's lane
change with allocation and its sine with dwell with integrated, whose estimate stands just below 0.85 (0.15 under
the truth, the safe side) for 1.1-1.5 s. Strict: a case that starts to pass fails here until its mark is removed."""
from __future__ import annotations

from itertools import product

import numpy as np
import pytest

from estimation_support import BAND, friction_score, record

# the manoeuvres, each with its settings and the modes it is run in
MANOEUVRES = {"brake_in_turn": ({}, ("none", "esp", "integrated", "allocation"), (1.0, 0.6)),
              "iso3888_2": ({"speed.initial_kmh": 60.0, "duration_s": 7.0}, ("esp", "integrated", "allocation"),
                            (1.0, 0.6)),
              "fmvss126_swd": ({"steering.amplitude_deg": 120.0}, ("esp", "integrated", "allocation"), (1.0,))}
# (scenario, vehicle, friction, mode): the measured miss; every other case meets the target
MISSES = {
    ("brake_in_turn", "sedan", 1.0, "integrated"): "latency 2.94 s",
    ("brake_in_turn", "sedan", 1.0, "allocation"): "latency 3.12 s",
    ("brake_in_turn", "sedan", 0.6, "none"): "latency 2.48 s",
    ("brake_in_turn", "sedan", 0.6, "esp"): "latency 2.48 s",
    ("brake_in_turn", "sedan", 0.6, "integrated"): "latency 2.23 s",
    ("brake_in_turn", "sedan", 0.6, "allocation"): "latency 2.23 s",
    ("brake_in_turn", "suv", 1.0, "esp"): "latency 2.79 s",
    ("brake_in_turn", "suv", 1.0, "integrated"): "latency 2.92 s",
    ("brake_in_turn", "suv", 1.0, "allocation"): "latency 2.93 s",
    ("brake_in_turn", "suv", 0.6, "none"): "latency 2.61 s",
    ("brake_in_turn", "suv", 0.6, "esp"): "latency 2.61 s",
    ("brake_in_turn", "suv", 0.6, "integrated"): "latency 2.54 s",
    ("brake_in_turn", "suv", 0.6, "allocation"): "latency 2.55 s",
    ("fmvss126_swd", "suv", 1.0, "integrated"): "latency 1.08 s",
    ("fmvss126_swd", "suv", 1.0, "allocation"): "latency 1.78 s",
}


def params():
    for scenario, (_, modes, frictions) in MANOEUVRES.items():
        for vehicle, mu, mode in product(("sedan", "suv"), frictions, modes):
            miss = MISSES.get((scenario, vehicle, mu, mode))
            marks = [pytest.mark.xfail(strict=True, reason=f"target missed: {miss}")] if miss else []
            yield pytest.param(scenario, vehicle, mu, mode, marks=marks, id=f"{scenario}-{vehicle}-{mu}-{mode}")


@pytest.mark.parametrize("scenario, vehicle, mu, mode", list(params()))
def test_friction_target_with_the_controllers_acting(scenario, vehicle, mu, mode):
    seen = []                   # the core's estimate before each step: the last step's
    rec = record(scenario, vehicle, {"road.mu": mu, **MANOEUVRES[scenario][0]}, mode=mode,
                 hook=lambda k, inputs, core: seen.append(core.mu))
    est = np.array(seen[1:] + [seen[-1]])
    score = friction_score(rec, est)
    assert score.latency_s, "the manoeuvre must use more than half the friction to test anything"
    assert score.worst_latency <= 1.0, score
    assert not score.over_saturated > BAND, score              # nan (never saturated) passes
    assert score.under_used <= BAND, score
