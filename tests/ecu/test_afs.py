"""The standalone AFS law's sideslip term takes only the sideslip beyond the linear car's steady one (as its eq. 21
trigger does): a stable turn's own sideslip, positive at low speed (kinematic), is no call to steer. Before, the
term steered further into every low-speed turn, and with the sideslip-rate term the AFS angle ran a limit cycle
at its rate limit on a mild lane change."""
import dataclasses
import math

import pytest

from ecu.afs import AfsController
from ecu.calibration import load_tuning
from ecu.esp import BrakeAllocator
from ecu.modes import mode_class
from ecu.modes.base import Situation
from ecu.reference import steady_sideslip
from hil.calibrate import vehicle_model
from hil.runner import resolve, run_one
from plant_sim.params import load_vehicle

MIN_REVERSAL_DEG = 0.5       # a reversal of the command counts from this angle


def test_a_stable_turns_own_sideslip_is_no_call_to_steer():
    """A steady left turn at 40 km/h, 4 m/s^2, exactly on the reference, with the linear car's steady sideslip
    (positive at this speed) beyond eq. 21's threshold: the law sees no sideslip beyond the steady one and the
    command stays at zero; the same sideslip beyond the steady one (a sliding rear) is countersteered."""
    vm = vehicle_model(load_vehicle("sedan"))
    tuning = load_tuning()
    mode = mode_class("afs")(tuning, vm, AfsController(tuning.afs, vm), BrakeAllocator(tuning.esp, vm))
    v, ay = 40 / 3.6, 4.0
    beta = steady_sideslip(vm, v, ay)
    assert beta > math.radians(tuning.afs.activation.sideslip_deg)
    s = Situation(dt=0.01, speed=v, yaw_rate=ay / v, ref_yaw_rate=ay / v, yaw_error=0.0, yaw_error_rate=0.0,
                  beta=beta, beta_rate=0.0, oversteer=False, road_wheel_driver=0.05, slow=False, lat_accel=ay,
                  beta_excess=0.0)
    assert mode.step(s).afs_target in (None, 0.0)
    sliding = mode.step(dataclasses.replace(s, beta_excess=beta, beta_rate=0.05))
    assert sliding.afs_target == pytest.approx(tuning.afs.k_beta * beta + tuning.afs.k_beta_d_s * 0.05)


def reversals(rows) -> int:
    cmd = [r["afs_cmd_rad"] for r in rows]
    return sum(1 for j in range(2, len(cmd)) if (cmd[j] - cmd[j - 1]) * (cmd[j - 1] - cmd[j - 2]) < 0
               and abs(cmd[j - 1]) > math.radians(MIN_REVERSAL_DEG))


def test_a_mild_lane_change_at_45_kmh_has_no_afs_limit_cycle():
    """ISO 3888-2 at 45 km/h on friction 0.6, which the uncontrolled car gets through: before, the AFS angle
    reversed at its rate limit for seconds after the course (measured: 35 reversals of more than 0.5 deg); now 3."""
    run = run_one(resolve("iso3888_2", "sedan", "afs", sets={"road.mu": 0.6, "speed.initial_kmh": 45.0}),
                  auth=False)
    assert reversals(run.ecu) <= 6


@pytest.mark.parametrize("vehicle", ["sedan", "suv"])
def test_a_low_speed_lane_change_with_the_afs_keeps_the_yaw_error_of_no_control(vehicle):
    """ISO 3888-2 at 43 km/h on friction 0.84, a case of none of the campaigns: `afs` and `parallel` within the
    target's 1.1x `none`'s yaw-rate RMS error (measured before: 1.3-2.0x)."""
    sets = {"road.mu": 0.84, "speed.initial_kmh": 43.0}
    yaw = {m: run_one(resolve("iso3888_2", vehicle, m, sets=sets), auth=False).report["kpi"]["yaw_rate_rms_error_dps"]
           for m in ("none", "afs", "parallel")}
    for m in ("afs", "parallel"):
        assert yaw[m] <= 1.1 * yaw["none"], (m, yaw)
