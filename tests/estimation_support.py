"""Recorded plant data for the ECU's estimators: a closed loop in this process (the plant and the ECU exchanging
frames through the DBC codec, as hil.inproc runs it), keeping per ECU cycle what the ECU decoded (its Inputs), the
pressures its brakes held, its AFS command and the plant's truth at the instant the sensors were read. The
estimators under test are then fed exactly what the ECU would have had."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ecu.core import EcuCore
from ecu.frames import EcuFrames
from ecu.signals import Inputs
from ecu.vehicle_model import VehicleModel
from hil.calibrate import vehicle_model
from hil.runner import resolve
from plant_sim.frames import PlantFrames
from plant_sim.sensors import SensorCluster
from plant_sim.signals import truth_columns
from plant_sim.simulate import Run

WHEELS = ("fl", "fr", "rl", "rr")


@dataclass
class Recording:
    name: str
    vm: VehicleModel
    dt: float
    inputs: list[Inputs] = field(default_factory=list)
    pressures: list[tuple[float, ...]] = field(default_factory=list)    # ESP pressures held before each cycle, Pa
    afs: list[float] = field(default_factory=list)                      # AFS command before each cycle, rad
    truth: dict = field(default_factory=dict)                           # truth columns at each cycle
    implausible: list[str] = field(default_factory=list)                # the sensors the core found implausible

    @property
    def t(self) -> np.ndarray:
        return self.truth["time_s"]

    def true_mu(self) -> np.ndarray:
        return np.mean([self.truth[f"mu_{w}"] for w in WHEELS], axis=0)


def record(scenario: str, vehicle: str, sets: dict | None = None, mode: str = "none",
           hook=None) -> Recording:
    """Run `scenario` on `vehicle` closed loop with the ECU in `mode`; `hook(k, inputs, core)`, if given, may
    return replacement Inputs for cycle k (a sensor fault injected on the wire's far side)."""
    setup = resolve(scenario, vehicle, mode, sets=sets)
    vm = vehicle_model(setup.vehicle)
    tu = setup.tuning
    run = Run(setup.scenario, setup.vehicle)
    every = int(round(tu.period_s / run.h))
    sensors = SensorCluster.for_run(run)
    plant, ecu = PlantFrames(), EcuFrames(mode)
    core = EcuCore(mode, vm, tu)
    rec = Recording(f"{scenario}/{vehicle}/{sets}", vm, tu.period_s)
    while not run.done:
        t = run.t
        for fid, data in plant.sensor_frames(sensors.read(run.x, run.u, tu.period_s, t), t):
            ecu.feed(fid, data, t)
        inp = ecu.inputs(t)
        if hook is not None:
            inp = hook(len(rec.inputs), inp, core) or inp
        rec.pressures.append(tuple(getattr(core.brakes, "pressure", (0.0,) * 4)))
        rec.afs.append(float(getattr(core.afs, "command", 0.0)))
        rec.inputs.append(inp)
        out = core.step(inp)
        for fid, data in core_frames(ecu, out, t):
            plant.feed(fid, data, t)
        plant.apply_requests(run.u, t)
        run.advance(every)
    rec.implausible = list(core.implausible)
    cols = truth_columns(run.rec)
    per = int(round(tu.period_s / run.rec.dt))
    idx = np.arange(0, len(cols["time_s"]), per)[:len(rec.inputs)]
    rec.truth = {k: v[idx] for k, v in cols.items()}
    rec.inputs = rec.inputs[:len(idx)]
    rec.pressures, rec.afs = rec.pressures[:len(idx)], rec.afs[:len(idx)]
    return rec


def core_frames(ecu: EcuFrames, out, t: float):
    return ecu.command_frames(out, t)


def angle(deg: float) -> float:
    return math.radians(deg)


# --- feeding the ECU's estimators --------------------------------------------------------------------------

def wheel_slips(vm: VehicleModel, inp: Inputs, speed: float, beta: float, road_wheel: float) -> tuple:
    """Each wheel's longitudinal slip (positive braking) against its own velocity in the wheel plane, from the
    speed and sideslip estimates and the yaw rate (what the ECU can compute)."""
    from ecu.friction import wheel_slips as slips
    return slips(vm, inp.wheel_speed, speed, beta, inp.yaw_rate, road_wheel)


@dataclass
class Replayed:
    """What the ECU's estimators made of a recording, per cycle."""
    speed: np.ndarray
    beta: np.ndarray
    lat_accel: np.ndarray
    mu: np.ndarray
    confidence: np.ndarray
    saturated: np.ndarray
    us_estimator: float = 0.0          # mean compute time per cycle, microseconds
    us_friction: float = 0.0


def replay(rec: Recording, friction_tuning=None, estimation=None, use_friction_in_estimator: bool = True) -> Replayed:
    """Runs the Estimator and the FrictionEstimator over a recording, as the core would: the friction estimate
    of the previous cycle goes to the sideslip estimator."""
    import time
    from common.units import bar_to_pa
    from ecu.estimation import Estimation, Estimator
    from ecu.friction import FrictionEstimator, FrictionInputs, FrictionTuning
    vm = rec.vm
    est = Estimator(vm, estimation or Estimation())
    fe = FrictionEstimator(vm, friction_tuning or FrictionTuning())
    out = {k: [] for k in ("speed", "beta", "lat_accel", "mu", "confidence", "saturated")}
    t_est = t_fr = 0.0
    mu = fe.t.prior
    for inp, p, afs in zip(rec.inputs, rec.pressures, rec.afs):
        braked = tuple(x > bar_to_pa(2.0) for x in p)
        t0 = time.perf_counter()
        e = est.update(inp, rec.dt, 0.0, braked, mu) if use_friction_in_estimator else \
            est.update(inp, rec.dt, 0.0, braked)
        t1 = time.perf_counter()
        delta = inp.handwheel / vm.steering_ratio + afs
        x = FrictionInputs(rec.dt, e.speed_mps, inp.yaw_rate, e.lat_accel_mps2, inp.long_accel, delta, e.beta_rad,
                           wheel_slips(vm, inp, e.speed_mps, e.beta_rad, delta),
                           inp.master_pressure > bar_to_pa(2.0) or any(braked), e.yaw_accel_radps2,
                           e.beta_error_rad)
        f = fe.update(x)
        t2 = time.perf_counter()
        t_est += t1 - t0
        t_fr += t2 - t1
        mu = f.mu
        for k, v in (("speed", e.speed_mps), ("beta", e.beta_rad), ("lat_accel", e.lat_accel_mps2), ("mu", f.mu),
                     ("confidence", f.confidence), ("saturated", f.saturated)):
            out[k].append(v)
    n = max(len(rec.inputs), 1)
    return Replayed(**{k: np.array(v) for k, v in out.items()}, us_estimator=t_est / n * 1e6,
                    us_friction=t_fr / n * 1e6)


# --- the friction target -------------------------------------------------------------------------------------

G = 9.81
BAND = 0.15                 # within this of the truth
MOVING_MPS = 5.0


@dataclass
class FrictionScore:
    latency_s: list            # per stretch of constant true friction that the manoeuvre used beyond half: the
                               # time from its first use beyond half until the estimate stays within BAND
    over_saturated: float      # largest estimate - truth while the tyres were saturated (after GRACE_S)
    under_used: float          # largest truth - estimate after the latency, while in use

    @property
    def worst_latency(self) -> float:
        return max(self.latency_s) if self.latency_s else 0.0


GRACE_S = 0.25              # the tyres show their limit only once they reach it


def true_saturation(rec: Recording) -> np.ndarray:
    """The tyres at their limit, from the plant's truth: an axle's tyre forces beyond 0.95 of what its loads
    carry at the road's friction (the tyres' peak coefficient), a wheel locked or spinning beyond its peak slip,
    or the vehicle's acceleration beyond 0.9 mu g."""
    tr = rec.truth
    vm = rec.vm
    peak = min(vm.tyre_lat_front_peak, vm.tyre_lat_rear_peak)
    u = np.zeros(len(rec.t))
    for pair in (WHEELS[:2], WHEELS[2:]):
        force = sum(np.hypot(tr[f"fx_{w}_n"], tr[f"fy_{w}_n"]) for w in pair)
        cap = sum(tr[f"mu_{w}"] * tr[f"fz_{w}_n"] for w in pair) * peak
        u = np.maximum(u, force / np.maximum(cap, 1.0))
    slid = np.zeros(len(rec.t), dtype=bool)
    for w in WHEELS:
        peak_slip = vm.tyre_long_front_peak_slip if w[0] == "f" else vm.tyre_long_rear_peak_slip
        # the plant's slip_x is -(v_x - r omega)/(r |omega| + v_N): beyond -s/(1-s) at a braking slip s
        s_brake = 1.5 * peak_slip * tr[f"mu_{w}"]
        slid |= np.abs(tr[f"slip_x_{w}"]) > s_brake / (1.0 - np.minimum(s_brake, 0.9))
    a = np.hypot(tr["ax_mps2"], tr["ay_mps2"])
    return ((u > 0.95) | slid | (a > 0.9 * rec.true_mu() * G)) & (tr["speed_mps"] > MOVING_MPS)


def stretches(truth: np.ndarray, tol: float = 0.02, min_len: int = 50) -> list[tuple[int, int]]:
    """Index ranges [lo, hi) where the true friction stays within `tol` of its value at lo; short ones (a road
    step passing under the axles) are left out."""
    out, lo = [], 0
    for i in range(1, len(truth) + 1):
        if i == len(truth) or abs(truth[i] - truth[lo]) > tol:
            if i - lo >= min_len:
                out.append((lo, i))
            lo = i
    return out


def friction_score(rec: Recording, mu_est: np.ndarray) -> FrictionScore:
    t, truth = rec.t, rec.true_mu()
    a = np.hypot(rec.truth["ax_mps2"], rec.truth["ay_mps2"])
    moving = rec.truth["speed_mps"] > MOVING_MPS
    used = moving & (a > 0.5 * truth * G)
    sat = true_saturation(rec)
    err = mu_est - truth
    latency, under, over = [], 0.0, float("nan")
    for lo, hi in stretches(truth):
        idx = np.arange(lo, hi)
        u = idx[used[idx]]
        if len(u):
            t0 = t[u[0]]
            after = idx[(t[idx] >= t0) & (idx <= u[-1])]
            bad = after[np.abs(err[after]) > BAND]
            t_in = (t[bad[-1]] + rec.dt - t0) if len(bad) else 0.0
            latency.append(float(t_in))
            settled = after[t[after] >= t0 + t_in]
            if len(settled):
                under = max(under, float(-err[settled].min()))
        s = idx[sat[idx]]
        if len(s):
            ok = s[t[s] >= t[s[0]] + GRACE_S]
            if len(ok):
                worst = float(err[ok].max())
                over = worst if not over == over else max(over, worst)
    return FrictionScore(latency, over, under)


# --- the sideslip target -------------------------------------------------------------------------------------

def utilisation(rec: Recording) -> np.ndarray:
    """|a| / (mu g) from the plant's truth, the friction under the car."""
    return np.hypot(rec.truth["ax_mps2"], rec.truth["ay_mps2"]) / (rec.true_mu() * G)


def sideslip_errors(rec: Recording, beta_est: np.ndarray, limit: float) -> np.ndarray:
    """|estimate - truth| (deg) over the samples the car moves at before its utilisation first exceeds `limit`
    (a range's error is what the estimate does while the manoeuvre stays inside it)."""
    u = utilisation(rec)
    moving = rec.truth["speed_mps"] > MOVING_MPS
    beyond = np.where(u > limit)[0]
    end = beyond[0] if len(beyond) else len(u)
    keep = moving.copy()
    keep[end:] = False
    return np.degrees(np.abs(beta_est - rec.truth["sideslip_rad"]))[keep]


def lateral_demand(vehicle: str, speed_kmh: float, lat_accel: float) -> float:
    """The road-wheel angle (deg) that the linear single-track model says gives `lat_accel` at this speed."""
    from plant_sim.params import load_vehicle
    vm = vehicle_model(load_vehicle(vehicle))
    v = speed_kmh / 3.6
    return math.degrees(lat_accel * (vm.wheelbase_m + vm.understeer_gradient_s2pm * v * v) / (v * v))


# --- plausibility ----------------------------------------------------------------------------------------------

def monitor(rec: Recording, tuning=None, estimation=None) -> list:
    """The plausibility monitor over a recording, fed as the core would (the Estimator's speed, the wheels the
    brakes hold); the faults of each cycle."""
    from common.units import bar_to_pa
    from ecu.estimation import Estimation, Estimator
    from ecu.plausibility import PlausibilityMonitor, PlausibilityTuning
    est = Estimator(rec.vm, estimation or Estimation())
    mon = PlausibilityMonitor(rec.vm, tuning or PlausibilityTuning())
    out = []
    for inp, p in zip(rec.inputs, rec.pressures):
        braked = tuple(x > bar_to_pa(2.0) for x in p)
        speed = est.update(inp, rec.dt, 0.0, braked).speed_mps if not inp.invalid else math.nan
        out.append(mon.update(inp, speed, rec.dt, braked))
    return out
