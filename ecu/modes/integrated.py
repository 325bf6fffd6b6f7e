"""The hierarchical, integrated mode (the paper's): one yaw-moment demand given first to the AFS while the front
axle has lateral authority, the rest to the brakes; the two never command opposing moments."""
from __future__ import annotations

from dataclasses import dataclass, field

from typedtoml import bounds

from ..activation import Activation, Activator, triggers
from ..esp import moment_law
from .base import Demand, Mode, Situation, into_turn


@dataclass(frozen=True)
class IntegratedTuning:
    """Hierarchical coordination: one yaw-moment law (eqs. 20-21 activation), split by the front axle's
    authority."""
    activation: Activation
    k_yaw_nmps: float = field(metadata=bounds(ge=0, doc="moment law: N m per rad/s of yaw-rate error"))
    k_yaw_d_nms2: float = field(metadata=bounds(ge=0))
    k_beta_nmprad: float = field(metadata=bounds(ge=0))
    k_beta_d_nms: float = field(metadata=bounds(ge=0))
    authority_floor: float = field(default=0.3, metadata=bounds(gt=0, le=1, doc="authority assumed when the"
                                                                             " brakes hand back their excess"))


class Integrated(Mode):
    """The paper's hierarchy as it means it: one upper-layer demand, the corrective yaw moment of one law with its
    sideslip term, split between the AFS and the brakes by the front axle's authority a (its remaining lateral
    stiffness, ecu.authority). The AFS is asked for the angle that would give the whole demand at full authority,
    M / (l_f C_f); at authority a it gives a l_f C_f delta, within its angle and rate limits; the brakes take the
    rest, and give back to the AFS what they cannot deliver. The two never command opposing moments: while the AFS
    comes back from the other side, the brakes wait."""
    name = "integrated"

    def __init__(self, *args):
        super().__init__(*args)
        self.act = Activator(self.tuning.integrated.activation)

    def reset(self) -> None:
        self.act.reset()

    def step(self, s: Situation) -> Demand:
        t = self.tuning.integrated
        trig = triggers(t.activation, s.yaw_error, s.ref_yaw_rate, s.beta_excess, s.beta_rate)   # as the AFS's
        if not (self.act.update(trig, s.dt) and not s.slow):
            return Demand(s.split_steer or None, afs_authority=s.authority)
        vm = self.vm
        moment = into_turn(moment_law(t.k_yaw_nmps, t.k_yaw_d_nms2, t.k_beta_nmprad, t.k_beta_d_nms,
                                      s.yaw_error, s.yaw_error_rate, s.beta, s.beta_rate), s, self.tuning.reference)
        a = s.authority
        gain = vm.lf_m * vm.cornering_stiffness_front_npr          # N m per rad of front steer at full authority
        afs_target = moment / gain + s.split_steer                  # on the split-friction feed-forward
        delivered = self.afs.preview(afs_target, s.dt) - s.split_steer
        afs_moment = a * gain * delivered
        if afs_moment * moment < 0.0:                               # still on the other side: the brakes wait
            return Demand(afs_target, afs_on=True, afs_authority=a, moment_total=moment, moment_afs=afs_moment,
                          front_slip_est=s.front_slip)
        rest = moment - afs_moment
        if rest * moment < 0.0:                                     # the AFS gives more than asked (rate limit)
            rest = 0.0
        demand = self.brakes.demand(rest, s.oversteer, s.base_pressure, s.abs_cap)
        # what the brakes cannot deliver (pressure limit, or what ABS allows the wheel) goes back to the AFS
        excess = rest - self.brakes.capacity(rest, s.oversteer, s.base_pressure, s.abs_cap)
        if excess * rest > 0.0 and a > 0.0:
            afs_target += excess / (gain * max(a, t.authority_floor))
        return Demand(afs_target, demand, rest, True, any(p != 0.0 for p in demand), afs_authority=a,
                      moment_total=moment, moment_afs=afs_moment, front_slip_est=s.front_slip)
