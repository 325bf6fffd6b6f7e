"""The brake controller's base layer: ABS, for the driver's pedal and the ESP's requests alike.

Each wheel's request is what the driver's master cylinder gives plus what the ESP adds. ABS keeps each braked wheel
near the slip where its tyre's force peaks. A wheel whose slip (ecu.wheels, from its own velocity in the wheel
plane) passes the target by a margin gets a pressure cap, a PI controller on its slip velocity (v_wheel - w r,
the slip times the wheel's plane speed): the wheel's spin obeys J w' = F r - k p, so the slip velocity changes
at r (k p - r F) / J whatever the speed, and one pair of gains holds at 100 km/h and at 10. The integral starts
from the wheel's estimated pressure (ecu.hydraulics), not from the request, which runs ahead of it while the
pressure builds. ABS ends once the request has stayed below the cap for a while. The target follows the friction
estimate, since a tyre's peak slip scales with the road's friction (TMeasy: s^M is proportional to mu).

A rule a production ABS has on top (REFERENCE: yaw-moment build-up attenuation): on split friction, from the
moment either wheel of an axle goes into ABS, the other may exceed its pressure only by a lead that grows at a
limited rate (front: slowly enough for the driver to counter-steer; rear: 0 is select-low, rear lateral grip
first), on top of whatever difference the ESP asks for on purpose.
Below a minimum speed ABS lets the wheels follow the request (the end of a stop).
"""
from __future__ import annotations

import math

from dataclasses import dataclass, field

from common.units import bar_to_pa, kmh_to_mps
from common.wheels import FL, FR, RL, RR
from typedtoml import bounds


@dataclass(frozen=True)
class AbsTuning:
    target_slip: float = field(default=0.12, metadata=bounds(gt=0, lt=0.5, doc="slip to hold on a dry road"))
    min_target_slip: float = field(default=0.04, metadata=bounds(gt=0, lt=0.5, doc="on the slipperiest road"))
    on_margin: float = field(default=0.04, metadata=bounds(ge=0, lt=0.5, doc="ABS engages at the target plus this"))
    k_i_barps_per_mps: float = field(default=25.0, metadata=bounds(gt=0, doc="integral gain: bar/s per m/s of slip"
                                                                             " velocity beyond the target"))
    k_p_bar_per_mps: float = field(default=6.0, metadata=bounds(ge=0, doc="proportional gain: bar per m/s"))
    release_s: float = field(default=0.3, metadata=bounds(ge=0, doc="ABS ends after the request stayed below the"
                                                                    " cap this long, s"))
    min_speed_kmh: float = field(default=6.0, metadata=bounds(ge=0, doc="no ABS below this speed"))
    min_request_bar: float = field(default=2.0, metadata=bounds(ge=0, doc="no ABS on a lighter request"))
    yaw_build_barps: float = field(default=150.0, metadata=bounds(ge=0, doc="split friction: the grippier front"
                                                                           " wheel's lead grows at most this fast"))
    rear_lead_barps: float = field(default=0.0, metadata=bounds(ge=0, doc="the same for the rear wheels while"
                                                                          " the car runs straight (0: select-low)"))
    rear_max_lead_bar: float = field(default=1000.0, metadata=bounds(ge=0, doc="and the rear lead stops growing"
                                                                              " here, bar"))


class AbsController:
    def __init__(self, tuning: AbsTuning, pmax: float):
        self.t, self.pmax = tuning, pmax
        self.reset()

    def reset(self) -> None:
        self.active = [False] * 4
        self.cap = [self.pmax] * 4
        self.integral = [0.0] * 4        # the PI controller's integral, Pa
        self.below = [0.0] * 4
        self.lead = [None, None]        # per axle, split friction: how far the other wheel may lead, Pa

    def target(self, mu: float) -> float:
        t = self.t
        return max(t.min_target_slip, min(t.target_slip, t.target_slip * mu))

    def update(self, request: list[float], slip: tuple[float, ...], plane_speed: tuple[float, ...],
               pressure: list[float], speed: float, mu: float, dt: float, intended=(0.0,) * 4,
               straight: bool = False) -> list[float]:
        """The wheels' pressures (Pa) after ABS, from the requests (driver + ESP, Pa), the wheels' slips and
        plane speeds (ecu.wheels), their estimated pressures (ecu.hydraulics) and the ESP's part of the requests
        (`intended`, the differences it asks for on purpose). `straight`: the car runs straight (split friction,
        not a turn's unloaded inner wheel), so the rear's grippier wheel may lead; else the rear is select-low."""
        t = self.t
        lam = self.target(mu)
        slow = speed < kmh_to_mps(t.min_speed_kmh)
        for i in range(4):
            req = request[i]
            if slow or req < bar_to_pa(t.min_request_bar):
                self._end(i)
                continue
            if not self.active[i] and slip[i] > lam + t.on_margin:
                self.active[i], self.below[i] = True, 0.0
                self.integral[i] = min(pressure[i], req)
            if not self.active[i]:
                continue
            e = (slip[i] - lam) * max(plane_speed[i], 1.0)          # slip velocity beyond the target, m/s
            self.integral[i] = min(max(self.integral[i] - bar_to_pa(t.k_i_barps_per_mps) * e * dt, 0.0), req)
            self.cap[i] = min(max(self.integral[i] - bar_to_pa(t.k_p_bar_per_mps) * e, 0.0), self.pmax)
            self.below[i] = self.below[i] + dt if req < self.cap[i] else 0.0
            if self.below[i] > t.release_s:
                self._end(i)
        out = [min(request[i], self.cap[i]) if self.active[i] else request[i] for i in range(4)]
        self._lead(0, FL, FR, t.yaw_build_barps, out, intended, dt)
        self._lead(1, RL, RR, t.rear_lead_barps if straight else 0.0, out, intended, dt,
                   bar_to_pa(t.rear_max_lead_bar) if straight else 0.0)
        return out

    def _end(self, i: int) -> None:
        self.active[i], self.cap[i], self.below[i] = False, self.pmax, 0.0

    def _lead(self, axle: int, a: int, b: int, rate_barps: float, p: list[float], intended, dt: float,
              most: float = math.inf) -> None:
        """Split friction on one axle: while either wheel is in ABS, the other leads it by at most a lead that
        grows at `rate_barps` from the start, plus the difference the ESP asks for."""
        if not (self.active[a] or self.active[b]):
            self.lead[axle] = None
            return
        self.lead[axle] = 0.0 if self.lead[axle] is None else min(self.lead[axle] + bar_to_pa(rate_barps) * dt, most)
        low, high = (a, b) if p[a] <= p[b] else (b, a)
        p[high] = min(p[high], p[low] + self.lead[axle] + max(intended[high] - intended[low], 0.0))
