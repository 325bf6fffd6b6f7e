"""What the ECU makes of its tyre data: TMeasy's generalised characteristic (G. Rill) per axle and direction, and
each axle's lateral characteristic as the kinematics of the single-track model see it.

A tyre characteristic comes from the vehicle model at the axle's static wheel load and reference friction 1.0,
with its load dependence (force coefficients F/F_z and slips linear in the load). The road's friction mu scales
the peak and sliding forces and slips, not the initial slope, as in the plant: F(s; mu) = mu F(s/mu; 1), so the
curve's shape is the same on every road once force and slip are divided by mu.

An axle's lateral force F needs the kinematic slip angle alpha (front: delta - beta - l_f r/v, rear:
-beta + l_r r/v) that `LateralAxle.slip` gives: both wheels at their loads under lateral load transfer, each
steered by its compliance (per N of its own force) and both by roll steer, so that the two tyres share the
force where their kinematic slip is the same. The pre-peak inverse of TMeasy's curve is closed form (a quadratic);
the axle's force against its kinematic slip (each wheel's force solving F = f(alpha -/+ c F)) is solved once per
vehicle, at friction 1, into a table of alpha/mu over the axle's utilisation and the load transfer (mu-free by
the scaling above: compliance steer c F = mu c (F/mu) too), and read by interpolation. Small slip angles: tan(alpha) ~ alpha (1.2 % at the peak of the stiffest tyre here).
"""
from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .vehicle_model import AXLES, VehicleModel

MIN_LOAD_SHARE = 0.05           # a wheel keeps at least this share of its static load in the table


def curve(s: float, df0: float, fm: float, sm: float, fs: float, ss: float) -> float:
    """TMeasy's generalised characteristic F(s), odd in s: slope df0 at 0, peak fm at sm, sliding fs beyond ss."""
    a = abs(s)
    if a <= sm:
        sig = a / sm
        f = df0 * a / (1.0 + sig * (sig + df0 * sm / fm - 2.0))
    elif a < ss:
        sig = (a - sm) / (ss - sm)
        f = fm - (fm - fs) * sig * sig * (3.0 - 2.0 * sig)
    else:
        f = fs
    return f if s >= 0.0 else -f


def slip_for(f: float, df0: float, fm: float, sm: float) -> float:
    """The slip below the peak at which the characteristic gives force f (odd in f; fm and beyond: sm).
    F (1 + sigma^2 + (k - 2) sigma) = df0 s with sigma = s/sm, k = df0 sm/fm: a quadratic in s."""
    a = abs(f)
    if a >= fm:
        s = sm
    elif a == 0.0:
        return 0.0
    else:
        b = df0 - a * (df0 * sm / fm - 2.0) / sm        # minus the linear coefficient
        disc = max(b * b - 4.0 * a * a / (sm * sm), 0.0)
        s = 2.0 * a / (b + math.sqrt(disc))             # the smaller root, without cancellation
    return s if f >= 0.0 else -s


@dataclass(frozen=True)
class TyreCurve:
    """One direction of one axle's tyre at reference friction 1.0: coefficients at the static load fz0 and
    their gradients per N."""
    fz0: float
    slope: float
    peak: float
    peak_slip: float
    sliding: float
    sliding_slip: float
    slope_pn: float = 0.0
    peak_pn: float = 0.0
    peak_slip_pn: float = 0.0
    sliding_pn: float = 0.0
    sliding_slip_pn: float = 0.0

    @classmethod
    def of(cls, vm: VehicleModel, direction: str, axle: str) -> "TyreCurve":
        t = vm.tyre(direction, axle)
        return cls(vm.static_wheel_load_n[AXLES.index(axle)], t["slope"], t["peak"], t["peak_slip"], t["sliding"],
                   t["sliding_slip"], *(t[n + "_pkn"] / 1e3 for n in ("slope", "peak", "peak_slip", "sliding",
                                                                        "sliding_slip")))

    def at(self, fz: float, mu: float = 1.0) -> tuple[float, float, float, float, float]:
        """(dF0, F^M, s^M, F^S, s^S) at load fz (N) and friction mu; forces in N."""
        d = fz - self.fz0
        df0 = (self.slope + self.slope_pn * d) * fz
        fm = max(self.peak + self.peak_pn * d, 1e-3) * fz
        sm = max(self.peak_slip + self.peak_slip_pn * d, 1e-3)
        fs = min(max(self.sliding + self.sliding_pn * d, 1e-3) * fz, fm)
        ss = max(self.sliding_slip + self.sliding_slip_pn * d, 1.001 * sm)
        df0 = max(df0, 2.0 * fm / sm)                   # TMeasy's condition, as the plant enforces it
        return df0, mu * fm, mu * sm, mu * fs, mu * ss

    def force(self, s: float, fz: float, mu: float = 1.0) -> float:
        return curve(s, *self.at(fz, mu))

    def peak_force(self, fz: float, mu: float = 1.0) -> float:
        return self.at(fz, mu)[1]


class LateralAxle:
    """An axle's lateral force against its kinematic slip angle, with load transfer, compliance and roll steer.

    `sign` is +1 for the front (its compliance and roll steer turn the wheels out of the turn: the tyres see less
    slip than the kinematics) and -1 for the rear (turned into the turn: more)."""

    # utilisation, dense at both ends (the initial slope, the peak)
    U_GRID = (0.0, 1e-4, 1e-3) + tuple(math.sin(math.pi * k / 56) ** 2 for k in range(1, 28)) + (0.999,)
    W_GRID = tuple(k / 10 for k in range(10))                                      # load transfer / static load

    def __init__(self, curve_: TyreCurve, load_transfer_kg: float, compliance_radpn: float,
                 roll_steer_radpmps2: float, sign: float):
        self.curve, self.chi, self.c, self.e, self.sign = curve_, load_transfer_kg, compliance_radpn, \
            roll_steer_radpmps2, sign
        self.fz0 = curve_.fz0
        self._cap, self._table = _axle_table(curve_, load_transfer_kg, compliance_radpn, sign)

    @classmethod
    def of(cls, vm: VehicleModel, axle: str) -> "LateralAxle":
        front = axle == "front"
        return cls(TyreCurve.of(vm, "lat", axle),
                   vm.lat_load_transfer_front_kg if front else vm.lat_load_transfer_rear_kg,
                   vm.compliance_steer_front_radpn if front else vm.compliance_steer_rear_radpn,
                   vm.roll_steer_front_radpmps2 if front else vm.roll_steer_rear_radpmps2,
                   1.0 if front else -1.0)

    # --- the table, at friction 1 -----------------------------------------------------------------------------
    def _loads(self, w: float) -> tuple[float, float]:
        lo = max(self.fz0 - w, MIN_LOAD_SHARE * self.fz0)
        return lo, 2.0 * self.fz0 - lo

    # --- use ----------------------------------------------------------------------------------------------------
    def capacity(self, lat_accel: float, mu: float, load: float = 1.0) -> float:
        """The axle's largest lateral force at this lateral acceleration (its load transfer) and friction, N;
        `load` is the axle's load over its static load (longitudinal load transfer)."""
        w, k = self._w_index(lat_accel, load)
        return mu * load * (self._cap[k] + (self._cap[k + 1] - self._cap[k]) * w)

    def _w_index(self, lat_accel: float, load: float = 1.0) -> tuple[float, int]:
        top = self.W_GRID[-1]
        x = min(self.chi * abs(lat_accel) / (self.fz0 * load), top) / top * (len(self.W_GRID) - 1)
        k = min(int(x), len(self.W_GRID) - 2)
        return x - k, k

    def slip(self, force: float, lat_accel: float, mu: float, load: float = 1.0) -> tuple[float, float]:
        """(kinematic slip angle, utilisation) for the axle's lateral force `force` (N) at lateral acceleration
        `lat_accel` (m/s^2, at the CG) and friction mu. A force at or beyond the axle's capacity gives the slip of
        its peak and a utilisation of 1 or more. `load`: the axle's load over its static load; a tyre's force at a
        given slip grows about in proportion to its load (its slope and peak do), so the axle is taken as the
        static one carrying force / load."""
        alpha, u, _ = self.slip_sensitivity(force, lat_accel, mu, load)
        return alpha, u

    def slip_sensitivity(self, force: float, lat_accel: float, mu: float,
                         load: float = 1.0) -> tuple[float, float, float]:
        """`slip`'s (alpha, utilisation) and F dalpha/dF, the slip a relative force error moves, rad: the tyre
        part of the slip only (compliance and roll steer are linear)."""
        w, k = self._w_index(lat_accel, load)
        cap = mu * load * (self._cap[k] + (self._cap[k + 1] - self._cap[k]) * w)
        u = abs(force) / cap
        grid = self.U_GRID
        if u >= grid[-1]:
            j, t = len(grid) - 2, 1.0
        else:
            j = bisect_right(grid, u) - 1
            t = (u - grid[j]) / (grid[j + 1] - grid[j])
        row0, row1 = self._table[k], self._table[k + 1]
        a0 = row0[j] + (row0[j + 1] - row0[j]) * t
        a1 = row1[j] + (row1[j + 1] - row1[j]) * t
        alpha = mu * (a0 + (a1 - a0) * w)
        alpha = alpha if force >= 0.0 else -alpha
        alpha += self.sign * self.c * force * (1.0 - 1.0 / load) / 2         # the compliance takes the whole force
        dg = grid[j + 1] - grid[j]
        slope = ((row0[j + 1] - row0[j]) * (1.0 - w) + (row1[j + 1] - row1[j]) * w) / dg
        return alpha + self.sign * self.e * lat_accel, u, mu * min(u, 1.0) * slope

    def peak_slip(self, lat_accel: float, mu: float, load: float = 1.0) -> float:
        """The kinematic slip angle at which the axle reaches its capacity (for a positive force), rad."""
        w, k = self._w_index(lat_accel, load)
        a0, a1 = self._table[k][-1], self._table[k + 1][-1]
        return mu * (a0 + (a1 - a0) * w) + self.sign * self.e * lat_accel

    def at(self, lat_accel: float, load: float = 1.0) -> "AxleAt":
        """The axle at one lateral acceleration and load, for many frictions (its table row interpolated once)."""
        w, k = self._w_index(lat_accel, load)
        row0, row1 = self._table[k], self._table[k + 1]
        row = [a + (b - a) * w for a, b in zip(row0, row1)]
        cap = load * (self._cap[k] + (self._cap[k + 1] - self._cap[k]) * w)
        return AxleAt(row, cap, self.sign * self.e * lat_accel, self.sign * self.c * (1.0 - 1.0 / load) / 2)

    def force(self, alpha: float, lat_accel: float, mu: float, load: float = 1.0) -> float:
        """The inverse: the lateral force (N) at kinematic slip angle alpha, up to the capacity (the slip beyond
        the peak is not resolved: the capacity is returned). The extra compliance of a loaded axle is left out."""
        a = alpha - self.sign * self.e * lat_accel
        w, k = self._w_index(lat_accel, load)
        row0, row1 = self._table[k], self._table[k + 1]
        target = abs(a) / mu
        grid = self.U_GRID
        prev = 0.0
        u = grid[-1]
        for j in range(1, len(grid)):
            val = row0[j] + (row1[j] - row0[j]) * w
            if val >= target:
                u = grid[j - 1] + (grid[j] - grid[j - 1]) * (target - prev) / max(val - prev, 1e-12)
                break
            prev = val
        cap = mu * load * (self._cap[k] + (self._cap[k + 1] - self._cap[k]) * w)
        f = u * cap
        return f if a >= 0.0 else -f


class AxleAt:
    """`LateralAxle.slip_sensitivity` and `peak_slip` at one lateral acceleration and load (LateralAxle.at)."""
    __slots__ = ("row", "cap", "steer", "comp")
    grid = LateralAxle.U_GRID
    last = len(LateralAxle.U_GRID) - 2

    def __init__(self, row: list, cap: float, steer: float, comp: float):
        self.row, self.cap, self.steer, self.comp = row, cap, steer, comp

    def slip(self, force: float, mu: float) -> tuple[float, float, float]:
        """(kinematic slip angle, utilisation, F dalpha/dF) for `force` at friction mu."""
        grid, row = self.grid, self.row
        u = abs(force) / (mu * self.cap)
        if u >= grid[-1]:
            j, t = self.last, 1.0
        else:
            j = bisect_right(grid, u) - 1
            t = (u - grid[j]) / (grid[j + 1] - grid[j])
        step = row[j + 1] - row[j]
        alpha = mu * (row[j] + step * t)
        if force < 0.0:
            alpha = -alpha
        return alpha + self.comp * force + self.steer, u, mu * (u if u < 1.0 else 1.0) * step / (grid[j + 1] - grid[j])

    def peak(self, mu: float) -> float:
        return mu * self.row[-1] + self.steer


def _curve_array(s: np.ndarray, df0: float, fm: float, sm: float, fs: float, ss: float) -> np.ndarray:
    """`curve` for an array of slips (s >= 0)."""
    sig = s / sm
    pre = df0 * s / (1.0 + sig * (sig + df0 * sm / fm - 2.0))
    x = np.clip((s - sm) / (ss - sm), 0.0, 1.0)
    post = fm - (fm - fs) * x * x * (3.0 - 2.0 * x)
    return np.where(s <= sm, pre, post)


def _curve_slope_array(s: np.ndarray, df0: float, fm: float, sm: float, fs: float, ss: float) -> np.ndarray:
    h = 1e-6
    return (_curve_array(s + h, df0, fm, sm, fs, ss) - _curve_array(np.maximum(s - h, 0.0), df0, fm, sm, fs, ss)) \
        / (s + h - np.maximum(s - h, 0.0))


@lru_cache(maxsize=64)
def _axle_table(tyre: TyreCurve, chi: float, c: float, sign: float) -> tuple[list, list]:
    """Per load-transfer row (W_GRID): the axle's capacity at friction 1 and the kinematic slip angle at each
    utilisation of U_GRID. Each wheel's force at a kinematic slip alpha solves F = f(alpha - sign c F) (Newton);
    the axle's force is their sum, which rises to its largest value (the capacity: a light wheel past its peak
    loses force while the heavy one still gains) and is inverted along that rising branch."""
    fz0 = tyre.fz0
    caps, table = [], []
    for w in LateralAxle.W_GRID:
        lo = max(fz0 - w * fz0, MIN_LOAD_SHARE * fz0)
        loads = (lo, 2.0 * fz0 - lo)
        params = [tyre.at(fz) for fz in loads]
        top = max(p[2] for p in params) * 2.0 + c * sum(p[1] for p in params)
        alpha = top * np.linspace(0.0, 1.0, 1601) ** 2          # fine at small slips, whatever the peak's
        total = np.zeros_like(alpha)
        for p in params:
            f = _curve_array(alpha, *p)
            for _ in range(8):
                slip = np.maximum(alpha - sign * c * f, 0.0)
                g = f - _curve_array(slip, *p)
                f = f - g / (1.0 + sign * c * _curve_slope_array(slip, *p))
            total += f
        k = int(np.argmax(total))
        rising = np.maximum.accumulate(total[:k + 1])
        cap = float(total[k])
        caps.append(cap)
        table.append([float(np.interp(u * cap, rising, alpha[:k + 1])) for u in LateralAxle.U_GRID])
    return caps, table


@dataclass(frozen=True)
class Axles:
    """Both axles' lateral characteristics and each axle's longitudinal tyre curve, built once per vehicle."""
    front: LateralAxle
    rear: LateralAxle
    long_front: TyreCurve
    long_rear: TyreCurve

    @classmethod
    def of(cls, vm: VehicleModel) -> "Axles":
        return cls(LateralAxle.of(vm, "front"), LateralAxle.of(vm, "rear"), TyreCurve.of(vm, "long", "front"),
                   TyreCurve.of(vm, "long", "rear"))
