"""Sensor plausibility across signals: each sensor is checked against what the others say, so that one bad
sensor is named, with a confirmation time per check and faults that latch until the ECU resets them.

The ESC's sensors are partly redundant through the vehicle's kinematics:

- the yaw rate three ways: the sensor r; the lateral acceleration over the speed, a_y/v (equal to r when the
  sideslip does not change: a steady state); the rear wheels' speed difference, (v_rr - v_rl) / t_r (rear wheels
  are not steered; valid while neither is braked or slips). The voting: the yaw-rate sensor disagreeing with both
  others while those two agree is its fault; the lateral accelerometer disagreeing with both others (in a steady
  state) while they agree is the accelerometer's. A car that slides moves a_y/v away from r but not the wheels'
  yaw rate, so a skid accuses no sensor (two of three agree, and the accelerometer's check waits for a steady
  state and its longer confirmation);
- the wheel speeds against each other: each one, taken to the CG (yaw rate, loaded rolling radius), against the
  median of the other three. A wheel much slower than the others while unbraked (nothing can lock it) is its
  sensor's fault; much faster for long while the car does not accelerate, too (a spinning wheel accelerates the
  car, or spins briefly). Locked and spinning wheels are otherwise plausible. A sensor whose reading does not
  move while the other wheels' speed changes by a lot is stuck;
- the longitudinal accelerometer against the speed's change: its (pitch-corrected) reading against the wheel
  speed's derivative, both low-passed, while nothing brakes and the wheels agree;
- the handwheel against the car's turning: the steady-state yaw rate its angle asks for (linear single-track, but
  no more than the slipperiest road allows: a front axle at its limit does not follow its angle) far
  from the yaw rate the car has, in a steady state at low lateral acceleration, or of the opposite sign, while the
  yaw sources agree (so it is not the yaw-rate sensor);
- the master-cylinder pressure against the deceleration: much pressure and no deceleration;
- each sensor's own quality bit (Inputs.invalid) or a value that is not a number: at once.

Each check's evidence counts up while it holds and down (at `decay` times the rate) while it does not; at its
confirmation time the fault latches. A check whose references are themselves faulty or invalid is not run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from common.units import G, bar_to_pa
from common.wheels import WHEELS
from typedtoml import bounds

from .filters import lag
from .signals import Inputs
from .vehicle_model import VehicleModel


def _f(default, doc: str, **b):
    return field(default=default, metadata=bounds(doc=doc, **b))


@dataclass(frozen=True)
class PlausibilityTuning:
    min_speed_kmh: float = _f(10.0, "no cross-checks below this speed", ge=0)
    filter_s: float = _f(0.05, "low-pass of the three yaw rates, s", gt=0)
    decay: float = _f(0.5, "evidence falls at this share of its rise while a check passes", ge=0)
    # the yaw rate
    yaw_tolerance_dps: float = _f(4.0, "yaw rates that agree within this (plus the relative part), deg/s", gt=0)
    yaw_tolerance_relative: float = _f(0.15, "... of the larger one", ge=0)
    yaw_confirm_s: float = _f(0.2, "a yaw-rate sensor that disagrees with both others confirms after this, s",
                              gt=0)
    single_widen: float = _f(1.5, "... and that tolerance widened by this", ge=1)
    yaw_single_confirm_s: float = _f(0.5, "... or with the wheels' when a_y/v cannot tell, after this, s", gt=0)
    steady_yaw_accel_radps2: float = _f(0.3, "a_y/v stands for the yaw rate only below this |r'|", gt=0)
    wheel_yaw_max_accel_mps2: float = _f(7.0, "the wheels' yaw rate only below this |a_y| (an inner wheel"
                                              " lifts)", gt=0)
    wheel_yaw_max_accel_driven_mps2: float = _f(3.0, "... below this when the rear axle is driven (its wheels'"
                                                     " slips differ in a turn), and not accelerating", gt=0)
    roll_lag_s: float = _f(0.08, "the rear's load transfer lags a_y by about this (the roll), s", gt=0)
    wheel_yaw_max_slip: float = _f(0.03, "... and while the rear wheels' mean is within this of the speed",
                                   gt=0)
    # the lateral accelerometer
    lat_tolerance_mps2: float = _f(0.6, "going straight, a_y - v r beyond this is the lateral accelerometer's,"
                                        " m/s^2", gt=0)
    lat_confirm_s: float = _f(1.0, "... after this, s", gt=0)
    straight_yaw_dps: float = _f(3.0, "going straight: both yaw rates below this, deg/s ...", gt=0)
    straight_handwheel_deg: float = _f(30.0, "... and the handwheel within this (at a ratio of 15), deg", gt=0)
    # the wheels
    wheel_slow_relative: float = _f(0.2, "an unbraked wheel slower than the others by this share ...", gt=0)
    wheel_slow_mps: float = _f(1.0, "... plus this is implausible, m/s", ge=0)
    wheel_slow_confirm_s: float = _f(0.3, "... after this, s", gt=0)
    wheel_fast_relative: float = _f(0.4, "a wheel faster than the others by this share ...", gt=0)
    wheel_fast_mps: float = _f(3.0, "... plus this while the car does not accelerate is implausible, m/s", ge=0)
    wheel_fast_confirm_s: float = _f(3.0, "... after this, s", gt=0)
    no_accel_mps2: float = _f(1.0, "the car does not accelerate: |a_x| below this, m/s^2", gt=0)
    wheel_max_yaw_dps: float = _f(30.0, "the wheels are checked only below this yaw rate (a spinning car's"
                                        " wheels roll backwards, read zero), deg/s", gt=0)
    wheel_min_speed_mps: float = _f(5.0, "... and above this speed, m/s", ge=0)
    wheel_max_accel_mps2: float = _f(6.0, "... and below this |a_y| (an inner wheel lifts), m/s^2", gt=0)
    stuck_change_mps: float = _f(1.0, "a wheel sensor whose reading stays while the others' change by this is"
                                      " stuck, m/s", gt=0)
    stuck_confirm_s: float = _f(0.1, "... after this, s", gt=0)
    stuck_max_accel_mps2: float = _f(3.0, "... checked below this |a_y| (a lifted wheel keeps its speed)", gt=0)
    brake_hold_s: float = _f(0.5, "a wheel counts as braked this long after its brake was released, s", ge=0)
    # the longitudinal accelerometer
    long_filter_s: float = _f(0.5, "low-pass of the accelerometer and the speed's derivative, s", gt=0)
    long_tolerance_mps2: float = _f(1.2, "they agree within this, m/s^2", gt=0)
    long_confirm_s: float = _f(1.0, "a longitudinal accelerometer that disagrees confirms after this, s", gt=0)
    long_min_speed_mps: float = _f(6.0, "... above this speed, m/s", ge=0)
    long_max_lat_mps2: float = _f(2.0, "... checked below this |a_y| (a sliding car's wheels are not its speed)",
                                  gt=0)
    wheel_spread_relative: float = _f(0.05, "the wheels agree: all within this share of each other", gt=0)
    # the handwheel
    handwheel_min_deg: float = _f(1.5, "road-wheel angle from which the handwheel must show in the yaw, deg",
                                  gt=0)
    handwheel_max_accel_mps2: float = _f(2.5, "... at a lateral acceleration below this, m/s^2", gt=0)
    handwheel_share: float = _f(0.25, "a car turning at less than this share of what the handwheel asks ...",
                                gt=0, lt=1)
    handwheel_confirm_s: float = _f(1.0, "... or the other way, confirms after this, s", gt=0)
    handwheel_min_friction: float = _f(0.1, "what the handwheel asks counts only up to the yaw rate this road"
                                            " friction allows, mu g / v (a front axle at its limit turns the car"
                                            " less than its angle asks, on ice by far)", gt=0)
    # the master cylinder
    pressure_min_bar: float = _f(15.0, "a master pressure above this ...", gt=0)
    pressure_decel_mps2: float = _f(1.0, "... with less deceleration than this is implausible, m/s^2", gt=0)
    pressure_confirm_s: float = _f(0.5, "... after this, s", gt=0)
    braking_bar: float = _f(2.0, "the driver brakes: master pressure above this, bar", ge=0)


@dataclass(frozen=True)
class SensorFaults:
    yaw_rate: bool = False
    lat_accel: bool = False
    long_accel: bool = False
    wheel_speed: tuple[bool, bool, bool, bool] = (False,) * 4
    handwheel: bool = False
    master_pressure: bool = False

    @property
    def any(self) -> bool:
        return any(self.wheel_speed) or any(getattr(self, name) for name in SENSORS)

    def names(self) -> list[str]:
        """The faulty sensors by their input field names (wheels as wheel_speed_fl ...)."""
        if not self.any:                            # every cycle of a healthy car: nothing to build
            return []
        out = [name for name in SENSORS if getattr(self, name)]
        out += [n for n, bad in zip(WHEEL_SENSORS, self.wheel_speed) if bad]
        return out


SENSORS = tuple(f.name for f in fields(SensorFaults) if f.name != "wheel_speed")   # in field order
WHEEL_SENSORS = tuple(f"wheel_speed_{w}" for w in WHEELS)
NO_FAULTS = SensorFaults()
SENSOR_BITS = (*SENSORS, *WHEEL_SENSORS)   # bit i of the logged `implausible` mask
ABS_NEEDS_NOT = frozenset({"yaw_rate", "lat_accel", "handwheel"})  # without these ABS still works; the others: passive


def sensor_mask(names: list[str]) -> int:
    return sum(1 << SENSOR_BITS.index(n) for n in names)


def abs_only(names: list[str]) -> bool:
    """The degraded mode a set of faulty sensors leaves: ABS alone (True) while the wheel speeds, the longitudinal
    acceleration and the master pressure are good; else passive (False): every wheel follows the pedal."""
    return all(n in ABS_NEEDS_NOT for n in names)


class Debounce:
    """Evidence that counts up at 1 per second while a check fails and down at `decay` while it passes; the fault
    latches when it reaches `confirm_s`."""
    __slots__ = ("level", "latched")

    def __init__(self):
        self.level, self.latched = 0.0, False

    def step(self, failing: bool | None, dt: float, confirm_s: float, decay: float) -> bool:
        if failing is None:                 # not checked this cycle: the evidence stands
            return self.latched
        self.level = self.level + dt if failing else max(self.level - decay * dt, 0.0)
        if self.level >= confirm_s:
            self.latched = True
        return self.latched


class PlausibilityMonitor:
    def __init__(self, vm: VehicleModel, tuning: PlausibilityTuning):
        self.vm, self.t = vm, tuning
        # each wheel's rolling radius per load and static load, for _at_cg
        self._shrink = (vm.rolling_radius_per_load_front_mpn,) * 2 + (vm.rolling_radius_per_load_rear_mpn,) * 2
        f0, r0 = vm.static_wheel_load_n
        self._static = (f0, f0, r0, r0)
        # what every cycle would compute again from the tuning and the vehicle
        self._tol = math.radians(tuning.yaw_tolerance_dps)
        self._min_speed = tuning.min_speed_kmh / 3.6
        self._braking_pa = bar_to_pa(tuning.braking_bar)
        self._pitch = 1.0 + G * vm.pitch_gradient_radpmps2
        self._roll = 1.0 + G * vm.roll_gradient_radpmps2
        self._wheel_max_yaw = math.radians(tuning.wheel_max_yaw_dps)
        self._stuck_max_yaw = math.radians(tuning.straight_yaw_dps) * 5
        self.reset()

    def reset(self) -> None:
        """Clears every fault and every check's evidence (the ECU's reset)."""
        self.checks = {name: Debounce() for name in ("yaw", "yaw_single", "lat", "long", "handwheel", "pressure")}
        self.wheel_checks = [{k: Debounce() for k in ("slow", "fast", "stuck")} for _ in WHEELS]
        self.invalid: set[str] = set()
        self.r_f = self.r_ay_f = self.r_ws_f = self.r_wss_f = None
        self.ay_lag = 0.0
        self.r_prev: float | None = None
        self.r_dot = 0.0
        self.ra_dot = 0.0
        self.ax_f = self.vdot_f = 0.0
        self.v_prev: float | None = None
        self.stuck_ref = [None] * 4          # (reading, the others' median) when the reading last changed
        self.since_driver = math.inf         # since the driver's brake / each wheel's brake was released, s
        self.since_wheel = [math.inf] * 4
        self.faults = SensorFaults()
        self.suspect = False                 # this cycle, the yaw rate disagrees with both others (not yet confirmed)

    # --- helpers ------------------------------------------------------------------------------------------------
    def _agree(self, a: float, b: float, widen: float = 1.0) -> bool:
        return abs(a - b) <= widen * (self._tol + self.t.yaw_tolerance_relative * max(abs(a), abs(b)))

    def _at_cg(self, inp: Inputs, r: float, ax: float, ay: float) -> list[float]:
        vm = self.vm
        return [w * (1.0 - k * (fz - s) / vm.wheel_radius_m) + r * y for w, k, fz, s, y in
                zip(inp.wheel_speed, self._shrink, vm.wheel_loads_n(ay, ax), self._static, vm.wheel_y_m)]

    # --- the cycle ------------------------------------------------------------------------------------------------
    def update(self, inp: Inputs, speed: float, dt: float, wheels_braked: tuple[bool, ...]) -> SensorFaults:
        t, vm, c = self.t, self.vm, self.checks
        # quality bits and numbers: at once, and a sensor without a value is no reference this cycle
        bad = set(inp.invalid)
        values = (inp.yaw_rate, inp.lat_accel, inp.long_accel, inp.handwheel, inp.master_pressure, *inp.wheel_speed)
        if not all(map(math.isfinite, values)):
            bad |= {k for k, v in zip(SENSOR_BITS, values) if not math.isfinite(v)}
        self.invalid |= bad
        known = self.faults
        out_of = bad | set(known.names())                 # not to be used as references

        moving = math.isfinite(speed) and speed > self._min_speed
        pressing = "master_pressure" not in out_of and inp.master_pressure > self._braking_pa
        # a brake acts a little after its command ends (the hydraulics' lag, the wheel's recovery)
        self.since_driver = 0.0 if pressing else self.since_driver + dt
        self.since_wheel = [0.0 if b else s_ + dt for b, s_ in zip(wheels_braked, self.since_wheel)]
        driver_brakes = self.since_driver <= t.brake_hold_s
        held = tuple(s_ <= t.brake_hold_s for s_ in self.since_wheel)
        braked = driver_brakes or any(held)
        r = inp.yaw_rate
        ax = inp.long_accel / self._pitch if "long_accel" not in out_of else 0.0
        if "lat_accel" not in out_of and "yaw_rate" not in out_of:
            if self.r_prev is not None:
                self.r_dot = lag(self.r_dot, (r - self.r_prev) / dt, dt, 0.05)
            ay = (inp.lat_accel - self.r_dot * vm.imu_x_m) / self._roll
        else:
            ay = inp.lat_accel / self._roll if "lat_accel" not in out_of else 0.0
        self.r_prev = r if "yaw_rate" not in out_of else None
        self.ay_lag = lag(self.ay_lag, ay, dt, t.roll_lag_s)

        wheels_ok = [n not in out_of for n in WHEEL_SENSORS]
        at_cg = self._at_cg(inp, r if "yaw_rate" not in out_of else 0.0, ax, ay) if all(
            map(math.isfinite, inp.wheel_speed)) else [math.nan] * 4

        yaw_fault = lat_fault = single = None
        self.suspect = False
        if moving and "yaw_rate" not in bad:
            v = speed
            r_ay = ay / v if "lat_accel" not in out_of else None
            undriven = vm.drive_front_share >= 0.99
            limit = t.wheel_yaw_max_accel_mps2 if undriven else t.wheel_yaw_max_accel_driven_mps2
            rear_ok = (wheels_ok[2] and wheels_ok[3] and not braked and abs(ay) < limit
                       and (undriven or abs(ax) < t.no_accel_mps2))
            if rear_ok:
                rear_mean = 0.5 * (inp.wheel_speed[2] + inp.wheel_speed[3])
                rear_ok = abs(rear_mean - v) <= t.wheel_yaw_max_slip * v
            r_ws = r_ws_s = None
            if rear_ok:
                # the outer rear wheel, loaded, rolls on a smaller radius and reads fast: its load from a_y through
                # the roll's lag (accurate in transients, independent of the yaw-rate sensor), or, independent of
                # the accelerometer too, from the wheels' own yaw rate (a_y = v r: exact in a steady state)
                raw = (inp.wheel_speed[3] - inp.wheel_speed[2]) / vm.track_rear_m
                gain = 2.0 * vm.rolling_radius_per_load_rear_mpn * vm.lat_load_transfer_rear_kg / (
                    vm.wheel_radius_m * vm.track_rear_m)
                r_ws = raw - gain * v * self.ay_lag
                r_ws_s = raw / (1.0 + gain * v * v)
                if r_ay is not None:
                    # the same vote on this cycle's values, unfiltered and unconfirmed: while it holds the ECU does
                    # not act on the yaw rate (a step of the sensor's offset would be braked on at once)
                    self.suspect = (self._agree(r_ay, r_ws_s) and self._agree(r_ws, r_ws_s) and not any(
                        self._agree(r, x) for x in (r_ay, r_ws, r_ws_s)))
            self.r_f = lag(self.r_f, r, dt, t.filter_s)
            ra_prev = self.r_ay_f
            self.r_ay_f = lag(self.r_ay_f, r_ay, dt, t.filter_s) if r_ay is not None else None
            self.r_ws_f = lag(self.r_ws_f, r_ws, dt, t.filter_s) if r_ws is not None else None
            self.r_wss_f = lag(self.r_wss_f, r_ws_s, dt, t.filter_s) if r_ws_s is not None else None
            # steady by the references (not by the sensor under test): a_y/v changing slowly
            if ra_prev is not None and self.r_ay_f is not None:
                self.ra_dot = lag(self.ra_dot, (self.r_ay_f - ra_prev) / dt, dt, t.filter_s)
            steady = abs(self.ra_dot) < t.steady_yaw_accel_radps2
            rf, ra, rw, rs = self.r_f, self.r_ay_f, self.r_ws_f, self.r_wss_f
            if rw is not None:
                if steady and ra is not None and self._agree(ra, rs) and self._agree(rw, rs):
                    # two against one: a_y/v and the wheels' (both forms: a sliding car's a_y/v leaves the
                    # wheels' yaw rate, and the steady form of it, which takes a_y = v r, with it)
                    yaw_fault = not self._agree(rf, rs) and not self._agree(rf, ra) and not self._agree(rf, rw)
                else:
                    # the wheels alone (in a transient: their form through the roll's lag), with a wider
                    # tolerance and a longer confirmation
                    single = not self._agree(rf, rw, t.single_widen)
                straight_ = abs(rs) < math.radians(t.straight_yaw_dps) and abs(inp.handwheel) < math.radians(
                    t.straight_handwheel_deg) * vm.steering_ratio / 15.0
                if straight_ and steady and self._agree(rf, rs) and "lat_accel" not in out_of:
                    # going straight (both yaw rates say so): a_y - v r is the sideslip's rate, zero here
                    lat_fault = abs(ay - v * 0.5 * (rf + rs)) > t.lat_tolerance_mps2
        else:
            self.r_f = self.r_ay_f = self.r_ws_f = self.r_wss_f = None
        self.checks["yaw"].step(yaw_fault, dt, t.yaw_confirm_s, t.decay)
        self.checks["yaw_single"].step(single, dt, t.yaw_single_confirm_s, t.decay)
        self.checks["lat"].step(lat_fault, dt, t.lat_confirm_s, t.decay)

        # the wheels against each other
        wheel_faults = []
        rolling = moving and (abs(r) < self._wheel_max_yaw and speed > t.wheel_min_speed_mps
                              and abs(ay) < t.wheel_max_accel_mps2)
        for i in range(4):
            checks = self.wheel_checks[i]
            slow = fast = stuck = None
            others = [at_cg[j] for j in range(4) if j != i and wheels_ok[j]] if rolling and wheels_ok[i] else ()
            if len(others) >= 2 and all(map(math.isfinite, others)):
                others.sort()
                ref = others[len(others) // 2] if len(others) % 2 else 0.5 * (others[0] + others[1])
                vi = at_cg[i]
                unbraked = not driver_brakes and not held[i]
                # the odd one out: slower than every other wheel (an engine brake slows a whole driven axle), or
                # faster than every other (a lifted wheel spins, but the others then still agree with each other)
                slow = unbraked and vi < others[0] * (1.0 - t.wheel_slow_relative) - t.wheel_slow_mps
                fast = (abs(ax) < t.no_accel_mps2
                        and vi > others[-1] * (1.0 + t.wheel_fast_relative) + t.wheel_fast_mps)
                reading = inp.wheel_speed[i]
                free = [at_cg[j] for j in range(4) if j != i and wheels_ok[j] and not held[j]]
                normal = (unbraked and not driver_brakes and len(free) >= 2 and abs(ay) < t.stuck_max_accel_mps2
                          and abs(r) < self._stuck_max_yaw)
                if normal:
                    # the reference is the other free wheels only while they agree with each other and the
                    # speed (none spinning or slipping)
                    free.sort()
                    ref = free[len(free) // 2] if len(free) % 2 else 0.5 * (free[0] + free[1])
                    spread = t.wheel_spread_relative * speed
                    normal = free[-1] - free[0] <= spread and abs(ref - speed) <= spread
                if not normal or self.stuck_ref[i] is None or reading != self.stuck_ref[i][0]:
                    self.stuck_ref[i] = (reading, ref)
                    stuck = False if normal else None
                else:
                    stuck = abs(ref - self.stuck_ref[i][1]) > t.stuck_change_mps
            else:
                self.stuck_ref[i] = None
            f = checks["slow"].step(slow, dt, t.wheel_slow_confirm_s, t.decay)
            f = checks["fast"].step(fast, dt, t.wheel_fast_confirm_s, t.decay) or f
            f = checks["stuck"].step(stuck, dt, t.stuck_confirm_s, t.decay) or f
            wheel_faults.append(f)

        # the longitudinal accelerometer against the speed's change
        long_fault = None
        finite = [w for w, ok in zip(at_cg, wheels_ok) if ok and math.isfinite(w)]
        if (self.v_prev is not None and moving and speed > t.long_min_speed_mps and "long_accel" not in bad
                and math.isfinite(inp.long_accel)):
            ax_m = inp.long_accel / self._pitch
            self.ax_f = lag(self.ax_f, ax_m, dt, t.long_filter_s)
            self.vdot_f = lag(self.vdot_f, (speed - self.v_prev) / dt, dt, t.long_filter_s)
            agree = (len(finite) >= 3 and max(finite) - min(finite) <= t.wheel_spread_relative * speed
                     and abs(sorted(finite)[len(finite) // 2] - speed) <= t.wheel_spread_relative * speed)
            straight_ = abs(ay) < t.long_max_lat_mps2 and abs(r) < math.radians(5 * t.straight_yaw_dps)
            if not braked and agree and straight_:
                long_fault = abs(self.ax_f - self.vdot_f) > t.long_tolerance_mps2
        self.v_prev = speed if moving else None
        self.checks["long"].step(long_fault, dt, t.long_confirm_s, t.decay)

        # the handwheel against the car's turning, when the yaw sources agree on it
        hw_fault = None
        if (moving and "handwheel" not in bad and "yaw_rate" not in out_of and self.r_f is not None
                and self.r_ws_f is not None and self._agree(self.r_f, self.r_ws_f) and abs(ay) < t.handwheel_max_accel_mps2
                and abs(self.r_dot) < t.steady_yaw_accel_radps2):
            delta = inp.handwheel / vm.steering_ratio
            v = speed
            r_ss = v * delta / (vm.wheelbase_m + vm.understeer_gradient_s2pm * v * v)
            asked = min(abs(r_ss), t.handwheel_min_friction * G / v)
            if abs(delta) > math.radians(t.handwheel_min_deg):
                hw_fault = self.r_f * r_ss < 0.0 or abs(self.r_f) < t.handwheel_share * asked
            else:
                hw_fault = False
        self.checks["handwheel"].step(hw_fault, dt, t.handwheel_confirm_s, t.decay)

        # the master cylinder against the deceleration
        p_fault = None
        rolling_wheels = max((w for w, ok in zip(inp.wheel_speed, wheels_ok) if ok and math.isfinite(w)),
                             default=0.0) > t.wheel_min_speed_mps
        if moving and rolling_wheels and "master_pressure" not in bad and math.isfinite(inp.master_pressure):
            if inp.master_pressure > bar_to_pa(t.pressure_min_bar):
                # whatever the heading (a braked car that spins decelerates sideways)
                p_fault = math.hypot(ax, ay) < t.pressure_decel_mps2
            else:
                p_fault = False
        self.checks["pressure"].step(p_fault, dt, t.pressure_confirm_s, t.decay)

        inv = self.invalid
        if not inv and not any(wheel_faults) and not any(d.latched for d in c.values()):
            self.faults = NO_FAULTS                     # a healthy car's cycle: nothing to build
            return self.faults
        self.faults = SensorFaults(
            yaw_rate="yaw_rate" in inv or c["yaw"].latched or c["yaw_single"].latched,
            lat_accel="lat_accel" in inv or c["lat"].latched,
            long_accel="long_accel" in inv or c["long"].latched,
            wheel_speed=tuple(n in inv or f for n, f in zip(WHEEL_SENSORS, wheel_faults)),
            handwheel="handwheel" in inv or c["handwheel"].latched,
            master_pressure="master_pressure" in inv or c["pressure"].latched)
        return self.faults
