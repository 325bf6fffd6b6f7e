"""The modes without coordination: none (estimation only), the AFS alone, the ESP alone, and both in parallel,
each with exactly the gains, thresholds and limits it has alone (the paper's non-integrated baseline)."""
from __future__ import annotations

from ..activation import Activator, triggers
from ..esp import moment_law
from .base import Demand, Mode, Situation, into_turn


class NoControl(Mode):
    name = "none"
    actuates = False
    steers = False

    def step(self, s: Situation) -> Demand:
        return Demand()


class AfsAlone(Mode):
    name = "afs"

    def __init__(self, *args):
        super().__init__(*args)
        self.act = Activator(self.tuning.afs.activation)

    def reset(self) -> None:
        self.act.reset()

    def step(self, s: Situation) -> Demand:
        return afs_demand(self, self.act, s, Demand())


class EspAlone(Mode):
    name = "esp"
    steers = False

    def __init__(self, *args):
        super().__init__(*args)
        self.act = Activator(self.tuning.esp.activation)

    def reset(self) -> None:
        self.act.reset()

    def step(self, s: Situation) -> Demand:
        return esp_demand(self, self.act, s, Demand())


class Parallel(Mode):
    name = "parallel"

    def __init__(self, *args):
        super().__init__(*args)
        self.act_afs = Activator(self.tuning.afs.activation)
        self.act_esp = Activator(self.tuning.esp.activation)

    def reset(self) -> None:
        self.act_afs.reset()
        self.act_esp.reset()

    def step(self, s: Situation) -> Demand:
        return esp_demand(self, self.act_esp, s, afs_demand(self, self.act_afs, s, Demand()))


def afs_demand(mode: Mode, act: Activator, s: Situation, d: Demand) -> Demand:
    """The standalone AFS law, when its activation (eqs. 20-21, with its hold) says so. Eq. 21 and the law's
    sideslip term take the sideslip beyond the linear car's steady one: the 1 deg threshold is within what a stable
    car has in a steady turn near the limit, where a countersteer only takes the turn away (the ESP's 4.8 deg is
    beyond it and takes the sideslip itself), and at low speed a turn's own sideslip is positive (kinematic), so
    the term would steer further into every turn: at 0.81 rad per rad, with the sideslip-rate term, the ISO 3888-2
    lane change at 43-45 km/h left the AFS angle in a limit cycle at its rate limit, at 1.2-2.0x no control's
    yaw-rate error. Beyond the front axle's force peak (no authority left) a steer change moves the front force
    the other way than the law means: a countersteer that takes the slip angle back towards the peak raises the
    force that turns a sliding car, so there the law fades out (the split feed-forward stays)."""
    trig = triggers(mode.tuning.afs.activation, s.yaw_error, s.ref_yaw_rate, s.beta_excess, s.beta_rate)
    d.afs_on = act.update(trig, s.dt) and not s.slow
    if d.afs_on and s.authority > 0.0:
        law = mode.afs.law(s.yaw_error, s.yaw_error_rate, s.beta_excess, s.beta_rate)
        d.afs_target = into_turn(law, s, mode.tuning.reference) + s.split_steer
    elif s.split_steer != 0.0:
        d.afs_target = s.split_steer
    return d


def esp_demand(mode: Mode, act: Activator, s: Situation, d: Demand) -> Demand:
    """The standalone ESP moment law on one wheel, when its activation says so."""
    t = mode.tuning.esp
    trig = triggers(t.activation, s.yaw_error, s.ref_yaw_rate, s.beta, s.beta_rate)
    d.esp_on = act.update(trig, s.dt) and not s.slow
    if d.esp_on:
        d.moment = into_turn(moment_law(t.k_yaw_nmps, t.k_yaw_d_nms2, t.k_beta_nmprad, t.k_beta_d_nms, s.yaw_error,
                                        s.yaw_error_rate, s.beta, s.beta_rate), s, mode.tuning.reference)
        d.esp_demand = mode.brakes.demand(d.moment, s.oversteer, s.base_pressure, s.abs_cap)
    return d
