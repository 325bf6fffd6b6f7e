"""The standalone AFS law's sideslip-rate term against its own loop: the sideslip rate answers a steer at once
(beta' = (F_yf + F_yr) / (m v) - r, F_yf moving by C_f per rad), so the term feeds back on itself with the gain
k C_f / (m v), positive feedback that grows as the speed falls. Bounded to a 6 dB margin, a mild lane change at
45 km/h no longer turns into a limit cycle of the AFS angle."""
import math

import pytest

from ecu.afs import AfsController
from ecu.calibration import load_tuning
from hil.calibrate import vehicle_model
from hil.runner import resolve, run_one
from plant_sim.params import load_vehicle

MIN_REVERSAL_DEG = 0.5       # a reversal of the command counts from this angle
UNBOUNDED = 1e9              # a loop-gain bound that never binds (the tuning takes finite numbers only)


@pytest.fixture(scope="module", params=["sedan", "suv"])
def vm(request):
    return vehicle_model(load_vehicle(request.param))


def loop_gain(afs: AfsController, vm, speed: float, authority: float = 1.0) -> float:
    """k a C_f / (m v): what the sideslip rate's answer to a steer feeds back through the term."""
    return afs.sideslip_rate_gain(speed, authority) * authority * vm.cornering_stiffness_front_npr / (
        vm.mass_kg * speed)


def test_the_sideslip_rate_loop_keeps_its_margin_at_every_speed_and_authority(vm):
    t = load_tuning().afs
    afs = AfsController(t, vm)
    for kmh in (20.0, 45.0, 60.0, 80.0, 100.0, 150.0, 250.0):
        v = kmh / 3.6
        for a in (1.0, 0.5, 0.1):
            assert loop_gain(afs, vm, v, a) <= t.sideslip_rate_loop_gain * (1 + 1e-12)
            assert afs.sideslip_rate_gain(v, a) <= t.k_beta_d_s
        # a front axle with less stiffness left feeds back less: the bound widens as 1 / a
        assert afs.sideslip_rate_gain(v, 0.5) >= afs.sideslip_rate_gain(v, 1.0)
    assert loop_gain(afs, vm, 45 / 3.6) == pytest.approx(t.sideslip_rate_loop_gain)     # it binds here
    # a front axle at its peak (no authority) does not answer a steer: nothing to bound
    assert afs.sideslip_rate_gain(45 / 3.6, 0.0) == t.k_beta_d_s
    # where the tuning's own gain keeps the margin, the bound leaves it alone
    fast = 2.0 * t.k_beta_d_s * vm.cornering_stiffness_front_npr / (vm.mass_kg * t.sideslip_rate_loop_gain)
    assert afs.sideslip_rate_gain(fast) == t.k_beta_d_s


def test_the_bound_is_what_the_law_applies(vm):
    afs = AfsController(load_tuning().afs, vm)
    v, beta_rate = 12.5, 0.05
    assert afs.law(0.0, 0.0, 0.0, beta_rate, v) == pytest.approx(afs.sideslip_rate_gain(v) * beta_rate)
    unbounded = AfsController(load_tuning(overrides={"afs.sideslip_rate_loop_gain": UNBOUNDED}).afs, vm)
    assert unbounded.sideslip_rate_gain(v) == load_tuning().afs.k_beta_d_s


def reversals(rows) -> int:
    cmd = [r["afs_cmd_rad"] for r in rows]
    return sum(1 for j in range(2, len(cmd)) if (cmd[j] - cmd[j - 1]) * (cmd[j - 1] - cmd[j - 2]) < 0
               and abs(cmd[j - 1]) > math.radians(MIN_REVERSAL_DEG))


def lane_change(loop_gain_bound: float):
    sets = {"road.mu": 0.6, "speed.initial_kmh": 45.0, "ecu.afs.sideslip_rate_loop_gain": loop_gain_bound}
    return run_one(resolve("iso3888_2", "sedan", "afs", sets=sets), auth=False)


def test_a_mild_lane_change_at_45_kmh_has_no_afs_limit_cycle():
    """ISO 3888-2 at 45 km/h on friction 0.6, a lane change the uncontrolled car gets through: without the bound
    the AFS angle reverses at its rate limit for seconds after the course (measured: 35 reversals), with it the
    angle settles, and the yaw-rate error the oscillation added goes with it."""
    bounded = lane_change(load_tuning().afs.sideslip_rate_loop_gain)
    free = lane_change(UNBOUNDED)
    assert reversals(bounded.ecu) <= 6
    assert reversals(free.ecu) >= 3 * max(reversals(bounded.ecu), 5)
    yaw = [r.report["kpi"]["yaw_rate_rms_error_dps"] for r in (bounded, free)]
    assert yaw[0] < yaw[1]
