"""The core's reduced modes after a sensor found implausible (ecu.plausibility): no intervention on a yaw rate in
doubt, ABS alone while the wheel speeds, the longitudinal acceleration and the master pressure are good, passive
otherwise; latched until the ECU restarts. Synthetic inputs; the closed loop is in tests/hil/test_sensor_faults.py."""
import dataclasses
import math

import pytest

from ecu.calibration import load_tuning
from ecu.core import EcuCore
from ecu.plausibility import SENSOR_BITS, abs_only, sensor_mask
from ecu.signals import Inputs
from hil.calibrate import write_for
from plant_sim.params import load_vehicle

V = 22.0


@pytest.fixture(scope="module")
def vm(tmp_path_factory):
    return write_for(load_vehicle("sedan"), tmp_path_factory.mktemp("vm") / "ecu_vehicle.toml")


def straight(t, k, yaw=0.0, master=0.0, wheels=(V,) * 4, ax=0.0):
    return Inputs(t, tuple(wheels), yaw, 0.0, ax, 0.0, master, k % 16)


def run(core, n, make, t0=0.0):
    outs = []
    for k in range(n):
        t = t0 + k * core.dt
        outs.append(core.step(make(t, k)))
    return outs


@pytest.mark.parametrize("mode", ["esp", "parallel", "integrated", "allocation"])
def test_a_yaw_offset_on_a_straight_road_is_flagged_and_never_braked_on(vm, mode):
    core = EcuCore(mode, vm, load_tuning())
    assert not any(o.faults.plausibility for o in run(core, 100, straight))
    outs = run(core, 100, lambda t, k: straight(t, k, yaw=math.radians(15.0)), t0=1.0)
    flagged = next(i for i, o in enumerate(outs) if o.faults.plausibility)
    assert flagged * core.dt <= 0.3
    assert all(max(o.commands.pressure_cmd) == 0.0 and abs(o.commands.afs_cmd) < math.radians(0.5) for o in outs)
    last = outs[-1]
    assert last.degraded and last.log.implausible == sensor_mask(["yaw_rate"]) == 1
    assert not last.faults.any                              # not a range fault: ABS goes on


def test_abs_goes_on_after_a_yaw_rate_fault(vm):
    core = EcuCore("integrated", vm, load_tuning())
    run(core, 100, straight)
    run(core, 50, lambda t, k: straight(t, k, yaw=math.radians(15.0)), t0=1.0)
    # the driver brakes hard and the front left wheel goes towards locking: ABS takes its pressure below the pedal's
    lock = (V * 0.6, V * 0.95, V * 0.95, V * 0.95)
    outs = run(core, 30, lambda t, k: straight(t, k, yaw=math.radians(15.0), master=120e5, wheels=lock, ax=-8.0),
               t0=1.5)
    assert all(o.faults.plausibility and o.degraded for o in outs)
    o = outs[-1]
    assert o.commands.pressure_ctl[0] == 1.0 and o.commands.pressure_cmd[0] < 120e5
    assert o.log.abs_active == 1.0


def test_a_dead_wheel_sensor_leaves_the_ecu_passive_and_latched(vm):
    core = EcuCore("esp", vm, load_tuning())
    run(core, 100, straight)
    dead = (V, V, 0.0, V)
    outs = run(core, 100, lambda t, k: straight(t, k, wheels=dead), t0=1.0)
    flagged = next(i for i, o in enumerate(outs) if o.faults.plausibility)
    assert flagged * core.dt <= 0.5
    after = outs[flagged:]
    assert all(o.degraded and o.commands.pressure_ctl == (0.0,) * 4 for o in after)
    assert after[-1].log.implausible == sensor_mask(["wheel_speed_rl"])
    # the sensor reads well again: the fault stays until the ECU restarts
    again = run(core, 50, straight, t0=2.0)
    assert all(o.faults.plausibility for o in again)
    assert not EcuCore("esp", vm, load_tuning()).step(straight(0.0, 0)).faults.plausibility


def test_which_sensors_leave_abs():
    assert abs_only(["yaw_rate", "lat_accel", "handwheel"]) and not abs_only(["yaw_rate", "wheel_speed_fl"])
    assert not abs_only(["long_accel"]) and not abs_only(["master_pressure"])
    assert sensor_mask(list(SENSOR_BITS)) == 2 ** len(SENSOR_BITS) - 1
