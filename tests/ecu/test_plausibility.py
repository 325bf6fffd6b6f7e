"""ecu.plausibility: one bad sensor named, on synthetic inputs and on the plant's runs with faults injected on the
wire's far side (the decoded inputs changed from a moment on), and no false alarm on normal manoeuvres (closed
loop in this process, modes none and esp, locked and spinning wheels included). Targets: a yaw-rate offset of
15 deg/s on a straight road at 80 km/h flagged as `yaw_rate` within 300 ms; a dropout through the quality bits at
once; stuck, drifting and dead sensors detected."""
from __future__ import annotations

import dataclasses
import math

import pytest

from ecu.plausibility import PlausibilityMonitor, PlausibilityTuning, SensorFaults
from ecu.signals import Inputs
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle

from estimation_support import monitor, record

DT = 0.01
FAULT_AT_S = 2.0


@pytest.fixture(scope="module")
def vm():
    return vehicle_model(load_vehicle("sedan"))


def turning(vm, v: float, r: float, k: int = 0, **kw) -> Inputs:
    """Steady cornering: the wheels' speeds at yaw rate r (each on its loaded rolling radius), a_y = v r as the
    rolled accelerometer reads it, the handwheel the linear model needs."""
    from common.units import G
    ay = v * r
    f0, r0 = vm.static_wheel_load_n
    static = (f0, f0, r0, r0)
    shrink = (vm.rolling_radius_per_load_front_mpn,) * 2 + (vm.rolling_radius_per_load_rear_mpn,) * 2
    wheels = tuple((v - r * y) / (1.0 - k_ * (fz - s) / vm.wheel_radius_m)
                   for y, k_, fz, s in zip(vm.wheel_y_m, shrink, vm.wheel_loads_n(ay, 0.0), static))
    delta = r * (vm.wheelbase_m + vm.understeer_gradient_s2pm * v * v) / v
    x = dict(t=k * DT, wheel_speed=wheels, yaw_rate=r, lat_accel=ay * (1.0 + G * vm.roll_gradient_radpmps2),
             long_accel=0.0, handwheel=delta * vm.steering_ratio, master_pressure=0.0)
    x.update(kw)
    return Inputs(**x)


def run(mon, inputs, speed: float, braked=(False,) * 4) -> list[SensorFaults]:
    return [mon.update(inp, speed, DT, braked) for inp in inputs]


def first(faults: list[SensorFaults], name: str) -> float | None:
    for k, f in enumerate(faults):
        if name in f.names():
            return k * DT
    return None


# --- synthetic ------------------------------------------------------------------------------------------------

def test_healthy_sensors_raise_nothing_straight_and_turning(vm):
    mon = PlausibilityMonitor(vm, PlausibilityTuning())
    for r in (0.0, 0.1, -0.2):
        faults = run(mon, [turning(vm, 22.0, r, k) for k in range(300)], 22.0)
        assert not any(f.any for f in faults), r
    assert SensorFaults().names() == [] and not SensorFaults().any


def test_a_yaw_rate_offset_is_the_yaw_rate_sensors_fault(vm):
    mon = PlausibilityMonitor(vm, PlausibilityTuning())
    inputs = [turning(vm, 22.0, 0.0, k) for k in range(100)]
    inputs += [dataclasses.replace(turning(vm, 22.0, 0.0, k), yaw_rate=math.radians(15.0)) for k in range(100, 200)]
    faults = run(mon, inputs, 22.0)
    t = first(faults, "yaw_rate")
    assert t is not None and t - 1.0 <= 0.3
    assert faults[-1].names() == ["yaw_rate"]                 # and only it


def test_a_lateral_accelerometer_offset_is_its_own_fault_not_the_yaw_rates(vm):
    mon = PlausibilityMonitor(vm, PlausibilityTuning())
    inputs = [dataclasses.replace(turning(vm, 22.0, 0.0, k), lat_accel=2.0) for k in range(300)]
    faults = run(mon, inputs, 22.0)
    assert faults[-1].names() == ["lat_accel"]


def test_a_dead_wheel_sensor_and_a_locked_wheel(vm):
    """Zero from one wheel while nothing brakes: its sensor; while it is braked: a locked wheel, plausible."""
    dead = [dataclasses.replace(turning(vm, 22.0, 0.0, k), wheel_speed=(22.0, 22.0, 0.0, 22.0)) for k in range(100)]
    assert run(PlausibilityMonitor(vm, PlausibilityTuning()), dead, 22.0)[-1].names() == ["wheel_speed_rl"]
    locked = run(PlausibilityMonitor(vm, PlausibilityTuning()), dead, 22.0, braked=(False, False, True, False))
    assert not locked[-1].any


def test_quality_bits_flag_at_once_and_faults_latch_until_reset(vm):
    mon = PlausibilityMonitor(vm, PlausibilityTuning())
    inp = dataclasses.replace(turning(vm, 22.0, 0.0), yaw_rate=math.nan, invalid=frozenset({"yaw_rate"}))
    assert mon.update(inp, 22.0, DT, (False,) * 4).names() == ["yaw_rate"]
    assert mon.update(turning(vm, 22.0, 0.0, 1), 22.0, DT, (False,) * 4).yaw_rate      # latched
    mon.reset()
    assert not mon.update(turning(vm, 22.0, 0.0, 2), 22.0, DT, (False,) * 4).any


def test_master_pressure_without_deceleration(vm):
    mon = PlausibilityMonitor(vm, PlausibilityTuning())
    faults = run(mon, [dataclasses.replace(turning(vm, 22.0, 0.0, k), master_pressure=40e5) for k in range(100)], 22.0)
    assert first(faults, "master_pressure") == pytest.approx(0.5, abs=0.02)
    braking = [dataclasses.replace(turning(vm, 22.0, 0.0, k), master_pressure=40e5, long_accel=-5.0)
               for k in range(100)]
    assert not run(PlausibilityMonitor(vm, PlausibilityTuning()), braking, 22.0)[-1].any


def test_a_handwheel_that_the_car_does_not_follow(vm):
    mon = PlausibilityMonitor(vm, PlausibilityTuning())
    inputs = [dataclasses.replace(turning(vm, 22.0, 0.0, k), handwheel=math.radians(60.0)) for k in range(200)]
    assert run(mon, inputs, 22.0)[-1].names() == ["handwheel"]


def test_a_car_ploughing_on_ice_at_full_lock_accuses_no_handwheel(vm):
    """Friction 0.15 at 20 m/s: the car turns at what the road gives, mu g / v = 0.074 rad/s, a fifth of the
    0.4 rad/s the handwheel's 90 deg ask of the linear car. The yaw sources agree; nothing is faulty."""
    from common.units import G
    r = 0.15 * G / 20.0
    inputs = [dataclasses.replace(turning(vm, 20.0, r, k), handwheel=math.radians(90.0)) for k in range(300)]
    assert not any(f.any for f in run(PlausibilityMonitor(vm, PlausibilityTuning()), inputs, 20.0))


# --- the plant, faults injected -----------------------------------------------------------------------------------

def inject(field_name: str, change, wheel: int | None = None):
    """A hook for estimation_support.record: from FAULT_AT_S on, `change(value, seconds since)` replaces the
    field (a wheel's speed if `wheel` is given)."""
    def hook(k, inp, core):
        s = inp.t - FAULT_AT_S
        if s < 0:
            return None
        if wheel is None:
            return dataclasses.replace(inp, **{field_name: change(getattr(inp, field_name), s)})
        w = list(inp.wheel_speed)
        w[wheel] = change(w[wheel], s)
        return dataclasses.replace(inp, wheel_speed=tuple(w))
    return hook


def frozen():
    held = {}

    def change(value, s):
        return held.setdefault("v", value)
    return change


FAULTS = [
    # (name, scenario, sets, field, change, wheel, the sensor to be named, within seconds)
    ("yaw offset 15 deg/s, straight 80 km/h", "straight", {}, "yaw_rate",
     lambda v, s: v + math.radians(15.0), None, "yaw_rate", 0.3),
    # in a transient a_y/v is not the yaw rate: the wheels alone, while they are valid (the SUV's rear axle is
    # driven: only at small lateral accelerations, so later)
    ("yaw offset 15 deg/s in a sine", "paper_sine", {}, "yaw_rate",
     lambda v, s: v + math.radians(15.0), None, "yaw_rate", {"sedan": 1.5, "suv": 6.5}),
    ("yaw drifting 5 deg/s per s", "straight", {}, "yaw_rate",
     lambda v, s: v + math.radians(5.0) * s, None, "yaw_rate", 1.5),
    ("yaw stuck in a sine", "paper_sine", {}, "yaw_rate", frozen, None, "yaw_rate", {"sedan": 2.0, "suv": 6.5}),
    ("lateral accelerometer offset 2 m/s^2", "straight", {}, "lat_accel", lambda v, s: v + 2.0, None,
     "lat_accel", 1.3),
    ("longitudinal accelerometer offset 2 m/s^2", "straight", {}, "long_accel", lambda v, s: v + 2.0, None,
     "long_accel", 2.0),
    ("wheel speed dead (zero)", "straight", {}, "wheel_speed", lambda v, s: 0.0, 2, "wheel_speed_rl", 0.4),
    ("wheel speed drifting 10 % per s", "straight", {"duration_s": 6.0}, "wheel_speed",
     lambda v, s: v * max(1.0 - 0.1 * s, 0.0), 1, "wheel_speed_fr", 3.0),
    ("wheel speed stuck while coasting down", "straight", {"speed.mode": "coast", "duration_s": 8.0,
                                                           "speed.initial_kmh": 100.0},
     "wheel_speed", frozen, 0, "wheel_speed_fl", 4.5),
    ("handwheel offset 40 deg", "straight", {}, "handwheel", lambda v, s: v + math.radians(40.0), None,
     "handwheel", 1.5),
    ("master pressure offset 30 bar", "straight", {}, "master_pressure", lambda v, s: v + 30e5, None,
     "master_pressure", 0.7),
]


# Not met: a yaw-rate fault in the paper's sine (0.8 g, the car beyond its linear range). The sideslip estimate
# integrates the faulty yaw rate, the speed estimate turns the wheels' readings to the CG through it and drifts
# (33 m/s against 22 on the SUV), so the wheels' yaw rate is never valid against it. Taking the wheels' own speed
# instead finds these faults but then accuses a good sensor in spins on friction 0.3-0.6 (the rear wheels' speed
# difference is not the yaw rate at 35 deg of sideslip).
NOT_MET = {("yaw offset 15 deg/s in a sine", "suv"), ("yaw stuck in a sine", "sedan"), ("yaw stuck in a sine", "suv")}


@pytest.mark.parametrize("case,vehicle", [
    pytest.param(c, v, id=f"{c[0]}-{v}",
                 marks=[pytest.mark.xfail(strict=True, reason="see NOT_MET")] if (c[0], v) in NOT_MET else [])
    for c in FAULTS for v in ("sedan", "suv")])
def test_an_injected_sensor_fault_is_named(case, vehicle):
    name, scenario, sets, field_name, change, wheel, expect, within = case
    if change is frozen:
        change = frozen()                   # a fresh memory of the frozen value per run
    within = within[vehicle] if isinstance(within, dict) else within
    rec = record(scenario, vehicle, sets, hook=inject(field_name, change, wheel))
    faults = monitor(rec)
    before = [f for f, t in zip(faults, rec.t) if t < FAULT_AT_S]
    assert not any(f.any for f in before)
    at = next((t for f, t in zip(faults, rec.t) if f.any), None)
    assert at is not None, f"{name}: not detected"
    named = next(f for f in faults if f.any).names()
    assert named == [expect], named
    assert at - FAULT_AT_S <= within, at - FAULT_AT_S


def test_a_dropout_through_the_quality_bit_is_flagged_in_the_same_cycle():
    def hook(k, inp, core):
        if inp.t >= FAULT_AT_S:
            return dataclasses.replace(inp, lat_accel=math.nan, invalid=frozenset({"lat_accel"}))
    rec = record("straight", "sedan", {"duration_s": 3.0}, hook=hook)
    faults = monitor(rec)
    k = next(i for i, t in enumerate(rec.t) if t >= FAULT_AT_S)
    assert not faults[k - 1].any and faults[k].names() == ["lat_accel"]


# --- the plant, normal manoeuvres: no false alarm -------------------------------------------------------------

NORMAL = [("fmvss126_swd", {"steering.amplitude_deg": 270.0}, (1.0,)),
          ("fmvss126_swd", {"steering.amplitude_deg": 180.0}, (0.6, 0.3)),
          ("iso3888_2", {"speed.initial_kmh": 50.0}, (1.0, 0.3)),
          ("iso3888_2", {"speed.initial_kmh": 80.0}, (1.0, 0.6)),
          ("paper_sine", {}, (1.0, 0.3)),
          ("brake_in_turn", {}, (1.0, 0.6, 0.3)),
          ("split_mu_braking", {}, (1.0,)),
          ("split_mu_braking", {"road.patches": [], "brake.pressure_bar": 150.0}, (1.0, 0.3)),
          ("iso7401_step", {}, (1.0, 0.3)),
          # a front axle at its limit on a slippery road turns the car far less than the handwheel asks: at full
          # lock after the lane change's course, and in a sine with dwell at 0.25
          ("iso3888_2", {"speed.initial_kmh": 70.0}, (0.3,)),
          ("fmvss126_swd", {"steering.amplitude_deg": 204.0, "speed.initial_kmh": 70.0}, (0.25,))]
NORMAL_CASES = [(s, o, mu, v, mode) for s, o, mus in NORMAL for mu in mus for v in ("sedan", "suv")
                for mode in ("none", "esp")]


@pytest.mark.parametrize("case", NORMAL_CASES, ids=[f"{c[0]}-{c[3]}-{c[2]}-{c[4]}" for c in NORMAL_CASES])
def test_no_false_alarm_on_a_normal_manoeuvre(case):
    scenario, sets, mu, vehicle, mode = case
    rec = record(scenario, vehicle, {"road.mu": mu, **sets}, mode=mode)
    faults = monitor(rec)
    raised = next(((t, f.names()) for f, t in zip(faults, rec.t) if f.any), None)
    assert raised is None, raised
    assert rec.implausible == []                # nor in the core's own monitor, which the loop fed
