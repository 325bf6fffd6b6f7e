"""Road friction, estimated online from the friction the tyres use: a bank of hypotheses mu_k on a fixed grid,
each scored every cycle by how well the vehicle's response fits the tyres' nonlinear characteristic at that
friction; the estimate is held within the set of hypotheses the evidence has not excluded.

Nothing measures the road's friction; it shows only in how the tyres respond as they approach their limit. The
tyre data (ecu.tyres) give each axle's lateral force against its kinematic slip angle (load transfer, compliance
and roll steer included) and each wheel's longitudinal force against its slip, at any friction: TMeasy's peak and
sliding forces and slips scale with mu, its initial slope does not, so far from the limit every mu gives the same
response and nothing is learnt; the evidence grows as the tyres near their peak. Per cycle and hypothesis:

- the friction in use: the acceleration against the tyres' peak coefficients (an ellipse over the longitudinal and
  lateral ones) beyond mu_k is impossible, and so is an axle force beyond the axle's capacity at mu_k;
- the yaw response against the single-track model, free of the sideslip: the axle forces from the lateral and the
  yaw acceleration, F_f = (l_r m a_y + I_z r' - M_b)/(L cos delta), F_r = (l_f m a_y - I_z r' + M_b)/L, each
  need a kinematic slip angle at mu_k (the axle's loads from a_x), and their difference is what the kinematics
  measure: delta - L r/v = alpha_f - alpha_r. A response with more understeer than the model is the front beyond
  its peak, which mu_k explains only if the front is near its capacity there and its kinematic slip angle (with
  the sideslip estimate) beyond its peak slip; more oversteer likewise the rear;
- each axle with the sideslip estimate: its kinematic slip angle (front delta - beta - l_f r/v, rear
  -beta + l_r r/v) against the slip its force needs at mu_k; more slip is the axle beyond its peak (as above);
- a braked wheel gives up lateral force to its brake force: on a friction ellipse per wheel at mu_k (the brake
  forces from the modelled wheel pressures, scaled down to the measured deceleration where they exceed it), each
  axle's lateral characteristic is taken at the friction its wheels leave for cornering, mu_k times their share
  of lateral capacity kept. Without it a wheel the ESP brakes, which gives up lateral force, reads as an axle
  beyond its peak at a lower friction (a dry road taken for 0.7-0.8 for seconds);
- braking: the wheels' slips give the tyre force sum at mu_k, with the loads the decelerations transfer; less
  force than that is less grip (one-sided: with every wheel braked the reference speed may hide slip, and the
  deceleration bounds the friction from below anyway).

Misfits are scored against tolerances for the model's and the signals' errors (absolute, relative, the force
errors amplified where the curve bends, the tyres' relaxation and the roll's lag in transients, the sideslip
estimate's own uncertainty); within a tolerance a misfit costs little, beyond it quadratically, then linearly
(Huber). Evidence that the tyres are further from their limit than mu_k says (for a higher friction) counts only
near a steady state (small yaw acceleration and sideslip) and with a wider tolerance: an estimate too high is what
drives a car on ice into a spin. No lateral evidence at low speed, beyond 8 deg of sideslip, with a lost sideslip
estimate, or when no hypothesis fits at all (the response is outside the model). A cycle's scores count for
dt / correlation_s (the misfit is correlated, not white); the accumulated log likelihoods fade with memory_s and no
hypothesis falls more than max_deficit behind the best.

The estimate: hypotheses more than exclude_nats behind the best are excluded. An estimate in the excluded part
moves at once to the most likely remaining hypothesis (the prior's weight included; a parabola through the best
three); while the evidence narrows it down (confidence >= track_confidence) it follows that one; otherwise it
stands and returns to the prior with decay_s, as far as the remaining set allows. The prior is 1.0 (a dry road:
the reference is then the driver's until the tyres say otherwise). The confidence is one less the remaining set's
width over the grid's. A tyre beyond its peak fits best the hypotheses at which it is at its capacity, so on a
saturated tyre the estimate follows the friction in use from just above: never far above the truth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import G, kmh_to_mps
from typedtoml import bounds

from .tyres import Axles, curve
from .vehicle_model import VehicleModel


def _f(default, doc: str, **b):
    return field(default=default, metadata=bounds(doc=doc, **b))


@dataclass(frozen=True)
class FrictionTuning:
    # the bank and the estimate
    prior: float = _f(1.0, "friction assumed without evidence (a dry road)", gt=0.1, le=1.2)
    prior_spread: float = _f(0.3, "standard deviation of the prior over the hypotheses", gt=0)
    grid: tuple[float, ...] = _f((0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1,
                                  1.2), "the hypotheses, ascending", gt=0)
    correlation_s: float = _f(0.06, "the misfit's correlation time: a cycle's score counts dt / this, s", gt=0)
    memory_s: float = _f(8.0, "the evidence fades with this time constant, s", gt=0)
    max_deficit: float = _f(12.0, "no hypothesis falls further behind the best (log likelihood)", gt=0)
    exclude_nats: float = _f(3.0, "a hypothesis this far behind the best (log likelihood) is excluded", gt=0)
    track_confidence: float = _f(0.7, "from this confidence the estimate follows the most likely hypothesis",
                                 ge=0, le=1)
    track_s: float = _f(0.2, "... with this time constant, s", gt=0)
    decay_s: float = _f(10.0, "an estimate the evidence allows returns to the prior with this time constant, s",
                        gt=0)
    # scoring
    inner_weight: float = _f(0.2, "weight of a misfit within its tolerance", ge=0, le=1)
    huber: float = _f(2.0, "misfits beyond this many tolerances (past the first) score linearly", gt=0)
    capacity_tolerance: float = _f(0.03, "utilisation beyond 1 by this counts one tolerance", gt=0)
    sliding_utilisation: float = _f(0.85, "a tyre beyond its peak still uses this much of its friction", gt=0,
                                    le=1)
    brake_share_max: float = _f(0.9, "a brake force counts as at most this share of its wheel's longitudinal"
                                     " capacity (a tyre braked to its limit still pulls sideways)", ge=0, lt=1)
    skip_utilisation: float = _f(1.5, "a hypothesis the vehicle uses more than this of is only scored by that",
                                 gt=1)
    saturation_utilisation: float = _f(0.9, "beyond this share of the estimate the tyres count as saturated",
                                       gt=0, le=1)
    # when there is evidence
    min_speed_kmh: float = _f(15.0, "no evidence below this speed", ge=0)
    lat_min_speed_kmh: float = _f(40.0, "no lateral evidence below this speed (large angles, L r/v)", ge=0)
    lat_min_accel_mps2: float = _f(0.5, "no lateral evidence below this |a_y|", ge=0)
    lat_max_sideslip_deg: float = _f(8.0, "no lateral evidence beyond this |beta| (a car spinning out), deg",
                                     gt=0)
    lat_max_beta_error_deg: float = _f(1.5, "no lateral evidence while the sideslip estimate is less sure than"
                                            " this, deg", gt=0)
    model_valid: float = _f(8.0, "when even the best hypothesis misfits by more (score), the cycle's lateral"
                                 " evidence is dropped", gt=0)
    steady_yaw_accel_radps2: float = _f(1.0, "evidence for more friction only below this |r'|", gt=0)
    steady_sideslip_deg: float = _f(4.0, "... and this |beta|, deg", gt=0)
    long_min_slip: float = _f(0.01, "no braking evidence while every wheel slips less", ge=0)
    long_min_decel_mps2: float = _f(1.0, "... or the car decelerates less", ge=0)
    # tolerances: the yaw response
    lat_error_deg: float = _f(0.05, "absolute tolerance of delta - L r/v, deg", gt=0)
    lat_error_relative: float = _f(0.05, "... relative to the model's", ge=0)
    lat_relaxation_s: float = _f(0.06, "... and its rate times this (tyre relaxation, roll lag), s", ge=0)
    force_error_common: float = _f(0.01, "relative error of both axle forces (a_y at the CG, its roll"
                                         " correction)", ge=0)
    force_error_split: float = _f(0.01, "relative error of their split", ge=0)
    yaw_accel_error: float = _f(0.2, "relative error of the yaw acceleration (its filter's lag)", ge=0)
    roll_lag_s: float = _f(0.05, "the roll lags the lateral acceleration by about this, s", ge=0)
    # tolerances: an axle's slip angle with the sideslip estimate
    slip_error_deg: float = _f(0.1, "tolerance of an axle's kinematic slip beyond what its force needs, on top"
                                    " of the sideslip estimate's uncertainty, deg", gt=0)
    slip_error_relative: float = _f(0.08, "... relative to the slip the force needs", ge=0)
    slip_error_less_deg: float = _f(1.0, "... widened by this short of it, deg", gt=0)
    # tolerances: braking
    long_error_g: float = _f(0.03, "absolute tolerance of the braking force sum, in m g", gt=0)
    long_error_relative: float = _f(0.08, "... relative to the model's", ge=0)
    # filters
    yaw_accel_filter_s: float = _f(0.03, "yaw acceleration's filter when none is given, s", gt=0)
    rate_filter_s: float = _f(0.05, "filter of the rates of delta - L r/v and of a_y, s", gt=0)

    def validate(self) -> None:
        if list(self.grid) != sorted(set(self.grid)) or len(self.grid) < 3:
            raise ValueError("grid: the hypotheses must be at least three, ascending, distinct")


@dataclass(frozen=True)
class FrictionInputs:
    dt: float
    speed: float                    # m/s, estimated
    yaw_rate: float                 # rad/s, measured
    lat_accel: float                # m/s^2 at the CG, roll-corrected (the Estimator's lat_accel_mps2)
    long_accel: float               # m/s^2, measured
    road_wheel: float               # front road-wheel angle incl. the AFS command, rad
    beta: float                     # sideslip estimate, rad
    wheel_slip: tuple[float, float, float, float]     # longitudinal, positive braking, own wheel-plane velocity
    braking: bool                   # any brake pressure applied
    yaw_accel: float | None = None  # rad/s^2, filtered, if known (else from the yaw rate)
    beta_error: float = 0.0         # the sideslip estimate's uncertainty, rad (the Estimator's beta_error_rad)
    brake_moment: float = 0.0       # yaw moment of the ESP's brakes, N m (positive left)
    brake_force: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)     # each wheel's from its modelled
                                    # pressure, N


@dataclass(frozen=True)
class FrictionEstimate:
    mu: float
    confidence: float               # 0 .. 1
    utilisation: float              # |a| / (mu g)
    saturated: bool                 # the tyres are at their limit now
    lat_misfit: float = 0.0         # the best hypothesis' lateral misfit, in tolerances (beyond 0: more
                                    # understeer than the model gives)


def wheel_slips(vm: VehicleModel, wheel_speed, speed: float, beta: float, yaw_rate: float,
                road_wheel: float) -> tuple[float, float, float, float]:
    """Each wheel's longitudinal slip, positive braking: (v_w - omega r)/v_w with v_w the wheel centre's velocity
    in its own plane (the body's velocity at the wheel, v (cos beta, sin beta) + r x (x_w, y_w), turned by the
    front wheels' steer), floored at 1 m/s."""
    vx, vy = speed * math.cos(beta), speed * math.sin(beta)
    out = []
    for i, (w, y) in enumerate(zip(wheel_speed, vm.wheel_y_m)):
        x = vm.lf_m if i < 2 else -vm.lr_m
        ux, uy = vx - yaw_rate * y, vy + yaw_rate * x
        d = road_wheel if i < 2 else 0.0
        vw = max(ux * math.cos(d) + uy * math.sin(d), 1.0)
        out.append((vw - w) / vw)
    return tuple(out)


def huber(e: float, k: float) -> float:
    a = abs(e)
    return 0.5 * a * a if a <= k else k * (a - 0.5 * k)


class FrictionEstimator:
    def __init__(self, vm: VehicleModel, tuning: FrictionTuning):
        self.vm, self.t = vm, tuning
        self.axles = Axles.of(vm)
        self.grid = tuple(tuning.grid)
        self.log_prior = tuple(-0.5 * ((m - tuning.prior) / tuning.prior_spread) ** 2 for m in self.grid)
        self.reset()

    def reset(self) -> None:
        """Back to the prior: no evidence."""
        self.loglik = [0.0] * len(self.grid)
        self.yaw_rate_prev: float | None = None
        self.yaw_accel = 0.0
        self.d_prev: float | None = None
        self.d_rate = 0.0
        self.ay_prev: float | None = None
        self.ay_rate = 0.0
        self.mu = self.t.prior
        self.confidence = 0.0

    # --- evidence -------------------------------------------------------------------------------------------------
    def _yaw_accel(self, x: FrictionInputs) -> float:
        if x.yaw_accel is not None:
            return x.yaw_accel
        if self.yaw_rate_prev is not None:
            raw = (x.yaw_rate - self.yaw_rate_prev) / x.dt
            self.yaw_accel += x.dt / (self.t.yaw_accel_filter_s + x.dt) * (raw - self.yaw_accel)
        self.yaw_rate_prev = x.yaw_rate
        return self.yaw_accel

    def _lateral(self, x: FrictionInputs, v: float, r_dot: float, ax_: float, used: float,
                 scores: list[float]) -> float:
        """Adds each hypothesis' lateral score; returns the misfit of the current estimate, in tolerances."""
        vm, t, ax = self.vm, self.t, self.axles
        d = x.road_wheel - vm.wheelbase_m * x.yaw_rate / v
        if self.d_prev is not None:
            raw = (d - self.d_prev) / x.dt
            self.d_rate += x.dt / (t.rate_filter_s + x.dt) * (raw - self.d_rate)
        self.d_prev = d
        ay = x.lat_accel
        if self.ay_prev is not None:
            raw = (ay - self.ay_prev) / x.dt
            self.ay_rate += x.dt / (t.rate_filter_s + x.dt) * (raw - self.ay_rate)
        self.ay_prev = ay
        if (abs(ay) < t.lat_min_accel_mps2 or v < kmh_to_mps(t.lat_min_speed_kmh)
                or abs(x.beta) + x.beta_error > math.radians(t.lat_max_sideslip_deg)
                or x.beta_error > math.radians(t.lat_max_beta_error_deg)):
            return 0.0          # too little to learn from, outside the single-track model, or its sideslip lost
        m, iz, wb = vm.mass_kg, vm.yaw_inertia_kgm2, vm.wheelbase_m
        # the front tyres' own lateral force: the vehicle's lateral share over the cosine of their steer
        ff = (vm.lr_m * m * ay + iz * r_dot - x.brake_moment) / wb / max(math.cos(x.road_wheel), 0.5)
        fr = (vm.lf_m * m * ay - iz * r_dot + x.brake_moment) / wb
        # each axle's load over its static one: braking (a_x < 0) loads the front
        shift = -m * ax_ * vm.cg_height_m / wb
        fz0f, fz0r = vm.static_wheel_load_n
        load_f = max(1.0 + shift / (2 * fz0f), 0.2)
        load_r = max(1.0 - shift / (2 * fz0r), 0.2)
        # the split's uncertainty in transients: the yaw acceleration's filter lag, the roll's lag behind a_y
        dyn = (iz * abs(r_dot) * t.yaw_accel_error + m * abs(self.ay_rate) * t.roll_lag_s * vm.cg_height_m) / wb
        split_f = t.force_error_split + dyn / max(abs(ff), 1.0)
        split_r = t.force_error_split + dyn / max(abs(fr), 1.0)
        tol0 = math.radians(t.lat_error_deg) + t.lat_relaxation_s * abs(self.d_rate)
        sf, sr = math.copysign(1.0, ff), math.copysign(1.0, fr)
        # the axles' kinematic slip angles with the sideslip estimate: an axle beyond its peak must show it
        kin_f = sf * (x.road_wheel - x.beta - vm.lf_m * x.yaw_rate / v)
        kin_r = sr * (-x.beta + vm.lr_m * x.yaw_rate / v)
        tol_a = math.radians(t.slip_error_deg) + x.beta_error
        # evidence that the tyres are further from their limit than a hypothesis says (for a higher friction)
        # counts only near a steady state: the model's transients and large angles are its weakest part
        steady = abs(r_dot) < t.steady_yaw_accel_radps2 and abs(x.beta) < math.radians(t.steady_sideslip_deg)
        best, misfit = math.inf, 0.0
        linear = None
        fits = [0.0] * len(self.grid)
        caps = [0.0] * len(self.grid)
        front, rear = ax.front.at(ay, load_f), ax.rear.at(ay, load_r)
        # a braked wheel gives up lateral capacity to its brake force: each axle's characteristic is taken at the
        # friction its wheels leave for cornering (the initial slope stays, the peak drops)
        wheels = self._wheels(x, ax_, ay) if any(x.brake_force) else None
        shares_f = self._shares(wheels[:2]) if wheels else None
        shares_r = self._shares(wheels[2:]) if wheels else None
        for k in range(len(self.grid) - 1, -1, -1):
            mu = self.grid[k]
            if used > t.skip_utilisation * mu:
                caps[k] = self._capacity(used / mu)     # far beyond this friction's capacity: nothing else matters
                continue
            rf = shares_f[k] if shares_f else 1.0
            rr = shares_r[k] if shares_r else 1.0
            af, uf, sens_f = front.slip(ff, mu * rf)
            ar, ur, sens_r = rear.slip(fr, mu * rr)
            pred = af - ar
            if linear is None:
                linear = pred                   # the highest friction: the least nonlinear response
            # what the force errors move: a common one (the lateral acceleration) and their split (the yaw
            # acceleration, the front's drive and steer), amplified where the curves bend
            tol = (tol0 + t.lat_error_relative * abs(pred) + t.force_error_common * abs(sens_f - sens_r)
                   + split_f * sens_f + split_r * sens_r)
            e = (d - pred) / tol
            peak_f = front.peak(mu * rf)
            peak_r = rear.peak(mu * rr)
            slide_f = self._short(t.sliding_utilisation - uf, t.capacity_tolerance) + self._short(peak_f - kin_f, tol_a)
            slide_r = self._short(t.sliding_utilisation - ur, t.capacity_tolerance) + self._short(peak_r - kin_r, tol_a)
            # the yaw response (beta-free): more understeer than the model is the front beyond its peak, if it
            # can be; more oversteer the rear
            s = self._loss(e)
            if not steady and (d - pred) * (pred - linear) < 0.0:
                s = 0.0                         # the car is more linear than this hypothesis: not now
            if e * sf > 1.0:
                s = min(s, slide_f)
            if -e * sr > 1.0:
                s = min(s, slide_r)
            # each axle on its own, with the sideslip estimate: its kinematic slip against the slip its force
            # needs at mu_k
            s += self._axle(kin_f, sf * af, sens_f * (t.force_error_common + split_f), tol_a, slide_f, steady)
            s += self._axle(kin_r, sr * ar, sens_r * (t.force_error_common + split_r), tol_a, slide_r, steady)
            fits[k] = s
            caps[k] = self._capacity(max(uf / (1.0 + split_f), ur / (1.0 + split_r)))
            if s < best:
                best, misfit = s, e * sf
        if best > t.model_valid:
            fits = [0.0] * len(fits)            # no hypothesis explains the response: outside the model's domain
        for k in range(len(scores)):
            scores[k] += fits[k] + caps[k]
        return misfit

    def _wheels(self, x: FrictionInputs, ax_: float, ay: float) -> list[tuple]:
        """Each wheel's brake force with its peak lateral and longitudinal forces at friction 1, at its load (the
        accelerations' load transfers)."""
        axl = self.axles
        # the tyres pass on no more than the deceleration shows (a wheel spinning down, the forces' build-up)
        total = sum(x.brake_force)
        scale = min(1.0, max(-self.vm.mass_kg * ax_, 0.0) / total) if total > 0.0 else 0.0
        out = []
        for i, (fb, fz) in enumerate(zip(x.brake_force, self._loads(ax_, ay))):
            fz = max(fz, 50.0)
            fb *= scale
            lat, lon = (axl.front.curve, axl.long_front) if i < 2 else (axl.rear.curve, axl.long_rear)
            out.append((fb, lat.peak_force(fz), lon.peak_force(fz)))
        return out

    def _loads(self, ax_: float, ay: float) -> tuple[float, float, float, float]:
        """Each wheel's load (fl, fr, rl, rr) under the accelerations' transfers: braking (a_x < 0) loads the
        front, a left turn (a_y > 0) the right wheels."""
        vm = self.vm
        shift = -vm.mass_kg * ax_ * vm.cg_height_m / (2 * vm.wheelbase_m)
        fz0f, fz0r = vm.static_wheel_load_n
        lat_f, lat_r = vm.lat_load_transfer_front_kg * ay, vm.lat_load_transfer_rear_kg * ay
        return fz0f + shift - lat_f, fz0f + shift + lat_f, fz0r - shift - lat_r, fz0r - shift + lat_r

    def _shares(self, pair: list[tuple]) -> list[float] | None:
        """Per hypothesis, the share of the axle's lateral capacity its two wheels keep beside their brake forces:
        a friction ellipse per wheel, each wheel's capacities weighted by its lateral one; a brake force counts as
        at most brake_share_max of the wheel's longitudinal capacity (a tyre braked to its limit still pulls
        sideways: TMeasy's force follows the slip's direction). None: neither wheel is braked."""
        if not any(fb > 0.0 for fb, _, _ in pair):
            return None
        most = self.t.brake_share_max
        total = 0.0
        for _, fy, _ in pair:
            total += fy
        out = []
        for mu in self.grid:
            keep = 0.0
            for fb, fy, fx in pair:
                if fb > 0.0:
                    u = min(fb / (mu * fx), most)
                    keep += fy * math.sqrt(1.0 - u * u)
                else:
                    keep += fy
            out.append(keep / total)
        return out

    def _axle(self, kin: float, need: float, force_tol: float, slip_tol: float, slide: float,
              steady: bool) -> float:
        """One axle: its kinematic slip angle `kin` against the slip `need` its force needs at a hypothesis (both
        signed along the force). More slip than needed is the axle beyond its peak (`slide`: what that costs at
        this hypothesis); less is evidence for more friction, counted only near a steady state and with the
        wider tolerance (the sideslip estimate errs towards the linear rear axle's when its friction is too high,
        so less slip than the truth is its likelier error)."""
        t = self.t
        e = (kin - need) / (slip_tol + t.slip_error_relative * abs(need) + force_tol)
        if e > 1.0:
            return min(self._loss(e), slide)
        if e < -1.0 and not steady:
            return 0.0
        return self._loss(e * slip_tol / (math.radians(t.slip_error_less_deg) + slip_tol))

    def _loss(self, e: float) -> float:
        """Robust and tolerant: a misfit within one tolerance costs little (the model's own error: the best fit is
        preferred, weakly), beyond it quadratically, then linearly (Huber)."""
        a = abs(e)
        if a <= 1.0:
            return 0.5 * self.t.inner_weight * a * a
        return 0.5 * self.t.inner_weight + huber(a - 1.0, self.t.huber)

    def _short(self, shortfall: float, tolerance: float) -> float:
        """One-sided: the cost of falling short of a bound by `shortfall` (nothing when beyond it)."""
        return self._loss(shortfall / tolerance) if shortfall > 0.0 else 0.0

    def _capacity(self, u: float) -> float:
        """A force beyond the capacity at a hypothesis: impossible, beyond the model's tolerance steeply so."""
        e = (u - 1.0) / self.t.capacity_tolerance
        return 0.0 if e <= 1.0 else self._loss(e) + (e - 1.0)

    def long_accel(self, measured: float) -> float:
        """The longitudinal acceleration from the accelerometer's reading, less the gravity its body's pitch adds
        (braking pitches the nose down, so the reading overstates the deceleration by g sin(pitch))."""
        return measured / (1.0 + G * self.vm.pitch_gradient_radpmps2)

    def _longitudinal(self, x: FrictionInputs, ax_: float, scores: list[float]) -> None:
        """Braking only: the brake forces dwarf the drag the ECU does not know (driving, they do not)."""
        vm, t, ax = self.vm, self.t, self.axles
        if not x.braking or max(x.wheel_slip) < t.long_min_slip or -ax_ < t.long_min_decel_mps2:
            return
        m = vm.mass_kg
        curves = (ax.long_front, ax.long_front, ax.long_rear, ax.long_rear)
        params = [c.at(max(fz, 50.0)) for c, fz in zip(curves, self._loads(ax_, x.lat_accel))]
        measured = -m * ax_                               # braking force sum, positive braking
        tol0 = t.long_error_g * m * G
        for k, mu in enumerate(self.grid):
            pred = 0.0
            for s, (df0, fm, sm, fs, ss) in zip(x.wheel_slip, params):
                pred += curve(s, df0, mu * fm, mu * sm, mu * fs, mu * ss)
            e = (measured - pred) / (tol0 + t.long_error_relative * abs(pred))
            # one-sided: less force than the slip gives at mu_k is less grip; more could as well be slip the
            # reference speed hides (every wheel braked, none to measure the speed by), which the vehicle's
            # deceleration bounds anyway
            scores[k] += self._loss(min(e, 0.0))

    # --- the estimate -------------------------------------------------------------------------------------------
    def update(self, x: FrictionInputs) -> FrictionEstimate:
        t = self.t
        r_dot = self._yaw_accel(x)
        v = x.speed
        ax_ = self.long_accel(x.long_accel)
        a = math.hypot(x.lat_accel, ax_)
        used = self.friction_used(x.lat_accel, ax_)
        scores = [0.0] * len(self.grid)
        misfit = 0.0
        if v > kmh_to_mps(t.min_speed_kmh):
            misfit = self._lateral(x, v, r_dot, ax_, used, scores)
            self._longitudinal(x, ax_, scores)
            # the friction in use bounds every hypothesis from below, whatever the direction
            for k, mu in enumerate(self.grid):
                scores[k] += self._capacity(used / mu)
        else:
            self.d_prev = self.ay_prev = None
        w = x.dt / t.correlation_s
        fade = math.exp(-x.dt / t.memory_s)
        ll = [fade * (l - w * s) for l, s in zip(self.loglik, scores)]
        top = max(ll)
        self.loglik = [max(l - top, -t.max_deficit) for l in ll]
        # the consistent set: every hypothesis the evidence has not excluded
        keep = [l >= -t.exclude_nats for l in self.loglik]
        lo_k = keep.index(True)
        hi_k = len(keep) - 1 - keep[::-1].index(True)
        lo, hi = self.grid[lo_k], self.grid[hi_k]
        self.confidence = 1.0 - (hi - lo) / (self.grid[-1] - self.grid[0])
        if not lo <= self.mu <= hi or self.confidence >= t.track_confidence:
            # excluded, or the evidence narrows it down: the most likely consistent hypothesis (the prior's
            # weight included), at once if excluded
            post = [lp + l if kk else -math.inf for lp, l, kk in zip(self.log_prior, self.loglik, keep)]
            mode = min(max(self._mode(post), lo), hi)
            if lo <= self.mu <= hi:
                mode = self.mu + (mode - self.mu) * (1.0 - math.exp(-x.dt / t.track_s))
            self.mu = mode
        else:
            # not excluded, little evidence: it stands, returning slowly to the prior as far as that allows
            self.mu += (t.prior - self.mu) * (1.0 - math.exp(-x.dt / t.decay_s))
            self.mu = min(max(self.mu, lo), hi)
        util = a / (self.mu * G)
        sat = used / self.mu >= t.saturation_utilisation or misfit > 2 * t.huber
        return FrictionEstimate(self.mu, self.confidence, util, sat, misfit)

    def friction_used(self, lat_accel: float, long_accel: float) -> float:
        """The friction the vehicle uses, as a share of friction 1: its acceleration against the tyres' peak
        coefficients in each direction (the lower axle's), combined on an ellipse."""
        vm = self.vm
        py = min(vm.tyre_lat_front_peak, vm.tyre_lat_rear_peak)
        px = min(vm.tyre_long_front_peak, vm.tyre_long_rear_peak)
        return math.hypot(lat_accel / py, long_accel / px) / G

    def _mode(self, post: list[float]) -> float:
        g = self.grid
        k = max(range(len(post)), key=post.__getitem__)
        if 0 < k < len(g) - 1 and post[k - 1] > -math.inf and post[k + 1] > -math.inf:
            # parabola through the best three (on an uneven grid)
            x0, x1, x2 = g[k - 1], g[k], g[k + 1]
            y0, y1, y2 = post[k - 1], post[k], post[k + 1]
            d0, d2 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
            curv = (d2 - d0) / (x2 - x0)
            if curv < 0.0:
                xv = 0.5 * (x0 + x1) - d0 / (2.0 * curv)        # the vertex of y = curv x^2 + b x + c
                return min(max(xv, x0), x2)
        return g[k]
