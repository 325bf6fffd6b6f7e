"""The Estimator's sideslip against the plant's truth (its `sideslip_rad` column): within 1 deg in the linear range
and within 2 deg up to 0.8 mu g, on every friction, both vehicles, for steady cornering and transients. A range's
error is taken over the samples before the manoeuvre first leaves it (|a| / (mu g) beyond 0.5 or 0.8, from the
truth), the car moving; the manoeuvres are scaled to each friction (the linear single-track model's steer for
0.45 and 0.75 mu g). The estimator runs as the core would: fed what the ECU decoded, with the friction
estimator's estimate of the previous cycle (and, to show the prior alone suffices in range, without it)."""
from __future__ import annotations

import pytest

from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle

from estimation_support import G, lateral_demand, record, replay, sideslip_errors

LEVELS = {"linear": (0.45, 0.5, 1.0), "to 0.8 mu g": (0.75, 0.8, 2.0)}      # demand, range, allowed error (deg)


def manoeuvres(vehicle: str, mu: float, level: float) -> list[tuple[str, dict]]:
    a = level * mu * G
    ratio = vehicle_model(load_vehicle(vehicle)).steering_ratio
    return [("iso7401_step", {"steering.target_lat_accel_mps2": a, "duration_s": 4.0}),
            ("fmvss126_swd", {"steering.amplitude_deg": lateral_demand(vehicle, 80, a) * ratio}),
            ("paper_sine", {"steering.road_wheel_amplitude_deg": lateral_demand(vehicle, 100, a),
                            "duration_s": 5.0}),
            ("ramp_steer", {"steering.rate_dps": 8.0, "steering.amplitude_deg": 200.0, "steering.max_deg": 200.0,
                            "duration_s": 14.0}),
            ("brake_in_turn", {"steering.target_lat_accel_mps2": 0.6 * a, "brake.pressure_bar": 30.0 * mu,
                               "speed.release_s": 2.5, "brake.start_s": 2.5, "duration_s": 5.0})]


CASES = [(v, mu, name, scenario, sets) for v in ("sedan", "suv") for mu in (1.0, 0.6, 0.3)
         for name, (level, _, _) in LEVELS.items() for scenario, sets in manoeuvres(v, mu, level)
         if not (name == "linear" and scenario == "ramp_steer")]       # the ramp passes through both ranges


@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}-{c[1]}-{c[2].replace(' ', '')}-{c[3]}" for c in CASES])
def test_sideslip_within_its_target_against_the_plant(case):
    vehicle, mu, name, scenario, sets = case
    rec = record(scenario, vehicle, {"road.mu": mu, **sets})
    ranges = [LEVELS[name]] if scenario != "ramp_steer" else list(LEVELS.values())
    for with_friction in (True, False):
        est = replay(rec, use_friction_in_estimator=with_friction)
        for _, limit, allowed in ranges:
            errors = sideslip_errors(rec, est.beta, limit)
            assert len(errors) > 100, "the manoeuvre must stay in its range for a while"
            assert errors.max() <= allowed, (with_friction, limit, errors.max())
