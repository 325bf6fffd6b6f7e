"""The hierarchical, integrated mode (the paper's): one yaw-moment demand given first to the AFS while the front
axle has lateral authority, the rest to the brakes; the two never command opposing moments."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from typedtoml import bounds

from ..activation import Activation, Activator, triggers
from ..esp import moment_law
from .base import Demand, Mode, Situation


@dataclass(frozen=True)
class IntegratedTuning:
    """Hierarchical coordination: a steering law weighted by the front axle's lateral authority and a yaw-moment
    law for the brakes weighted by the rest, as in eqs. 20-21 with separate steering and moment gains."""
    activation: Activation
    k_yaw_nmps: float = field(metadata=bounds(ge=0, doc="moment law: N m per rad/s of yaw-rate error"))
    k_yaw_d_nms2: float = field(metadata=bounds(ge=0))
    k_beta_nmprad: float = field(metadata=bounds(ge=0))
    k_beta_d_nms: float = field(metadata=bounds(ge=0))
    steer_k_yaw_s: float = field(metadata=bounds(ge=0, doc="steering law: rad per rad/s of yaw-rate error"))
    steer_k_yaw_d_s2: float = field(metadata=bounds(ge=0))
    steer_k_beta: float = field(metadata=bounds(ge=0))
    steer_k_beta_d_s: float = field(metadata=bounds(ge=0))
    authority_slip_start_deg: float = field(metadata=bounds(ge=0, doc="front slip angle where AFS authority"
                                                                       " starts to fade"))
    authority_slip_end_deg: float = field(metadata=bounds(gt=0, doc="... and is gone"))
    authority_beta_start_deg: float = field(metadata=bounds(ge=0, doc="sideslip where AFS authority fades"))
    authority_beta_end_deg: float = field(metadata=bounds(gt=0))
    authority_floor: float = field(default=0.3, metadata=bounds(gt=0, le=1, doc="authority assumed when the"
                                                                             " brakes hand back their excess"))

    def validate(self) -> None:
        if self.authority_slip_end_deg <= self.authority_slip_start_deg:
            raise ValueError("authority_slip_end_deg: must exceed authority_slip_start_deg")
        if self.authority_beta_end_deg <= self.authority_beta_start_deg:
            raise ValueError("authority_beta_end_deg: must exceed authority_beta_start_deg")


def authority(value: float, start: float, end: float) -> float:
    """1 below start, 0 beyond end, linear between."""
    return 1.0 - max(0.0, min(1.0, (abs(value) - start) / (end - start)))


class Integrated(Mode):
    """Eqs. 20-21 with the paper's separate steering and moment laws: the steering law is weighted by the front
    axle's authority, the moment law by what is left of it; the brakes also take what the steering cannot
    deliver, and give back to the steering what they cannot deliver."""
    name = "integrated"

    def __init__(self, *args):
        super().__init__(*args)
        self.act = Activator(self.tuning.integrated.activation)

    def reset(self) -> None:
        self.act.reset()

    def step(self, s: Situation) -> Demand:
        t = self.tuning.integrated
        trig = triggers(t.activation, s.yaw_error, s.ref_yaw_rate, s.beta, s.beta_rate)
        if not (self.act.update(trig, s.dt) and not s.slow):
            return Demand(afs_authority=1.0)
        vm, e_r, e_r_dot, beta, beta_rate = self.vm, s.yaw_error, s.yaw_error_rate, s.beta, s.beta_rate
        moment = moment_law(t.k_yaw_nmps, t.k_yaw_d_nms2, t.k_beta_nmprad, t.k_beta_d_nms,
                            e_r, e_r_dot, beta, beta_rate)
        steer = (-t.steer_k_yaw_s * e_r - t.steer_k_yaw_d_s2 * e_r_dot + t.steer_k_beta * beta
                 + t.steer_k_beta_d_s * beta_rate)
        # front axle authority (the paper's figure 4): it fades as the front slip angle and the sideslip grow
        alpha_f = s.road_wheel_driver + self.afs.command - beta - vm.lf_m * s.yaw_rate / max(s.speed, 1)
        a = (authority(alpha_f, math.radians(t.authority_slip_start_deg), math.radians(t.authority_slip_end_deg))
             * authority(beta, math.radians(t.authority_beta_start_deg), math.radians(t.authority_beta_end_deg)))
        gain = vm.lf_m * vm.cornering_stiffness_front_npr          # N m of yaw moment per rad of front steer
        afs_target = a * steer
        delivered = self.afs.preview(afs_target, s.dt)
        afs_moment = a * gain * delivered
        shortfall = a * gain * (afs_target - delivered)             # angle or rate limit: the brakes take it
        rest = (1.0 - a) * moment + shortfall
        if rest * afs_moment < 0.0 or (afs_moment == 0.0 and rest * moment < 0.0):
            rest = 0.0                                                # never against the steering
        demand = self.brakes.demand(rest, s.oversteer)
        # what the brakes cannot deliver (pressure limit, or the slip limiter's ceiling) goes back to the AFS
        excess = rest - self.brakes.capacity(rest, s.oversteer)
        if excess * rest > 0.0 and excess * afs_target >= 0.0:
            afs_target += excess / (gain * max(a, t.authority_floor))
        return Demand(afs_target, demand, rest, True, any(p > 0.0 for p in demand), afs_authority=a,
                      moment_total=moment, moment_afs=afs_moment, front_slip_est=alpha_f)
