"""Beyond the paper: one upper-layer demand (a corrective yaw moment with its sideslip term), and each cycle a
constrained optimal allocation of it over the AFS angle and the four brake forces.

Weighted least squares with box constraints (control allocation: Johansen and Fossen, Automatica 2013; Tjonnas and
Johansen, IEEE TCST 2010), in units of yaw moment: actuator j gives u_j N m,

    minimise  w (M - sum u_j)^2 + sum r_j u_j^2    subject to  lo_j <= u_j <= hi_j

- the AFS: u = a l_f C_f delta_c with a the front axle's authority (ecu.authority), bounded by the angle limit and
  by what the rate limit reaches this cycle; no authority, no moment;
- each wheel: u = y_i df_i for a change df_i of its brake force (a left wheel's braking turns the car left): more
  force up to what its friction circle has left beside its lateral force (estimated loads and friction) and the
  pressure limit or ABS's cap allow, where more force turns the car the demand's way; less force, down to none of
  the driver's, where less does (the valves take pressure off: on split friction the dry side gives). Nothing
  works against the demand; more force goes under oversteer only to the front wheels (braking the rear takes rear
  lateral grip), under understeer only to the rear ones (the front's grip is spent);
- the weights r_j rank the actuators by what a newton-metre of theirs costs (the AFS's is cheap, the brakes' costs
  speed); the solution gives each free actuator a share proportional to 1 / r_j, and an actuator at its bound hands
  the rest to the others (solved exactly: a scalar piecewise-linear equation, no iteration).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from common.units import PA_PER_BAR
from common.wheels import is_front
from typedtoml import bounds

from ..activation import Activation, Activator, triggers
from ..authority import braking_reserve, lateral_forces, wheel_loads
from ..esp import moment_law
from .base import Demand, Mode, Situation, into_turn


@dataclass(frozen=True)
class AllocationTuning:
    activation: Activation
    k_yaw_nmps: float = field(metadata=bounds(ge=0, doc="demand: N m per rad/s of yaw-rate error"))
    k_yaw_d_nms2: float = field(metadata=bounds(ge=0))
    k_beta_nmprad: float = field(metadata=bounds(ge=0))
    k_beta_d_nms: float = field(metadata=bounds(ge=0))
    cost_afs: float = field(default=1.0, metadata=bounds(gt=0, doc="weight of a N m by the AFS"))
    cost_front_brake: float = field(default=3.0, metadata=bounds(gt=0, doc="of a N m by a front brake"))
    cost_rear_brake: float = field(default=3.0, metadata=bounds(gt=0, doc="of a N m by a rear brake"))
    tracking_weight: float = field(default=1000.0, metadata=bounds(gt=0, doc="w: of the demand's shortfall"))


def allocate(m: float, lo: list[float], hi: list[float], r: list[float], w: float) -> list[float]:
    """min w (m - sum u)^2 + sum r_j u_j^2 over lo <= u <= hi, exactly. The optimality conditions give
    u_j = clamp(lam / r_j, lo_j, hi_j) with lam = w (m - sum u): one equation in lam, increasing and piecewise
    linear between the breakpoints r_j lo_j, r_j hi_j; find its segment, solve it there."""
    def total(lam: float) -> float:
        return sum(min(max(lam / rj, a), b) for rj, a, b in zip(r, lo, hi))

    def residual(lam: float) -> float:
        return lam / w + total(lam) - m

    points = sorted({rj * a for rj, a in zip(r, lo)} | {rj * b for rj, b in zip(r, hi)})
    below, above = None, None
    for p in points:
        if residual(p) >= 0.0:
            above = p
            break
        below = p
    probe = (above - 1.0 if below is None else below + 1.0 if above is None else 0.5 * (below + above))
    free = [rj * a < probe < rj * b for rj, a, b in zip(r, lo, hi)]
    fixed = sum(min(max(probe / rj, a), b) for rj, a, b, f in zip(r, lo, hi, free) if not f)
    lam = (m - fixed) / (1.0 / w + sum(1.0 / rj for rj, f in zip(r, free) if f))
    if above is not None:
        lam = min(lam, above)               # rounding never carries it past its segment
    if below is not None:
        lam = max(lam, below)
    return [min(max(lam / rj, a), b) for rj, a, b in zip(r, lo, hi)]


class Allocation(Mode):
    name = "allocation"

    def __init__(self, *args):
        super().__init__(*args)
        self.act = Activator(self.tuning.allocation.activation)

    def reset(self) -> None:
        self.act.reset()

    def step(self, s: Situation) -> Demand:
        t, vm = self.tuning.allocation, self.vm
        trig = triggers(t.activation, s.yaw_error, s.ref_yaw_rate, s.beta_excess, s.beta_rate)   # as the AFS's
        if not (self.act.update(trig, s.dt) and not s.slow):
            return Demand(s.split_steer or None, afs_authority=s.authority)
        m = into_turn(moment_law(t.k_yaw_nmps, t.k_yaw_d_nms2, t.k_beta_nmprad, t.k_beta_d_nms, s.yaw_error,
                                 s.yaw_error_rate, s.beta, s.beta_rate), s, self.tuning.reference)
        gain = vm.lf_m * vm.cornering_stiffness_front_npr * s.authority        # N m per rad of AFS angle now
        a_lo, a_hi = self.afs.reach(s.dt)                                       # the angles this cycle allows
        a_lo, a_hi = a_lo - s.split_steer, a_hi - s.split_steer                 # on the split-friction feed-forward
        if gain > 0 and (a_hi <= 0 if m > 0 else a_lo >= 0):
            # the AFS is still on the other side: it comes back as fast as it can, the brakes wait (never against)
            return Demand((a_hi if m > 0 else a_lo) + s.split_steer, afs_on=True, afs_authority=s.authority,
                          moment_total=m, moment_afs=gain * (a_hi if m > 0 else a_lo), front_slip_est=s.front_slip)
        lo, hi = ([gain * max(a_lo, 0.0)], [gain * a_hi]) if m > 0 else ([gain * a_lo], [gain * min(a_hi, 0.0)])
        r = [t.cost_afs]
        loads = wheel_loads(vm, s.long_accel, s.lat_accel)
        reserve = braking_reserve(vm, s.mu, self.tuning.authority, loads,
                                  lateral_forces(vm, s.lat_accel, s.yaw_accel, loads))
        for i in range(4):
            y, k = vm.wheel_y_m[i], self.brakes.gain(i)                  # m; N of brake force per Pa
            pedal = k * s.base_pressure[i]
            # the friction circle bounds a rear wheel (its lateral grip holds the car); a front wheel braked under
            # oversteer gives its lateral force up on purpose, and ABS keeps it from locking
            limit = k * min(self.brakes.pmax, s.abs_cap[i])
            up = max((limit if is_front(i) else min(reserve[i], limit)) - pedal, 0.0)
            if y * m > 0:           # more force here helps: only where the axle rule allows it
                room = up if (is_front(i) if s.oversteer else not is_front(i)) else 0.0
            else:                   # less force here helps: at most what the driver's pedal gives it
                room = pedal
            lo.append(min(abs(y) * room * (1 if m > 0 else -1), 0.0))
            hi.append(max(abs(y) * room * (1 if m > 0 else -1), 0.0))
            r.append(t.cost_front_brake if is_front(i) else t.cost_rear_brake)
        u = allocate(m, lo, hi, r, t.tracking_weight)
        afs_target = u[0] / gain + s.split_steer if gain > 0 else (s.split_steer or None)
        demand = [u[1 + i] / vm.wheel_y_m[i] / self.brakes.gain(i) for i in range(4)]
        return Demand(afs_target, demand, sum(u[1:]), afs_target is not None, any(p != 0.0 for p in demand),
                      afs_authority=s.authority, moment_total=m, moment_afs=u[0], front_slip_est=s.front_slip)
