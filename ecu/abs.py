"""The brake controller's base layer: ABS, for the driver's pedal and the ESP's requests alike.

Each wheel's request is what the driver's master cylinder gives plus what the ESP adds. ABS keeps each braked wheel
near the slip where its tyre's force peaks: a wheel whose slip (ecu.wheels, from its own velocity in the wheel
plane) passes the target by a margin gets a pressure cap, which falls while the slip is above the target (the
outlet valve dumps) and rises again while it is below (the inlet valve re-applies), and which ends once the
request has stayed below it for a while. The target follows the friction estimate, since a tyre's peak slip
scales with the road's friction (TMeasy: s^M is proportional to mu).

Two rules a production ABS has on top (REFERENCE: yaw-moment build-up attenuation):
- split friction: the front wheel on the grippier side may exceed the other front wheel's pressure only by a margin
  that grows at a limited rate from the moment the other went into ABS, so the yaw moment builds slowly enough for
  the driver to counter-steer;
- the rear axle selects low: once either rear wheel is in ABS, both get the lower cap (rear lateral grip first).
Below a minimum speed ABS lets the wheels follow the request (the end of a stop).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from common.units import bar_to_pa, kmh_to_mps
from common.wheels import FL, FR, RL, RR
from typedtoml import bounds


@dataclass(frozen=True)
class AbsTuning:
    target_slip: float = field(default=0.12, metadata=bounds(gt=0, lt=0.5, doc="slip to hold on a dry road"))
    min_target_slip: float = field(default=0.04, metadata=bounds(gt=0, lt=0.5, doc="on the slipperiest road"))
    on_margin: float = field(default=0.04, metadata=bounds(ge=0, lt=0.5, doc="ABS engages at the target plus this"))
    dump_barps_per_slip: float = field(default=15000.0, metadata=bounds(gt=0, doc="cap fall rate per unit slip"
                                                                                  " above the target, bar/s"))
    build_barps_per_slip: float = field(default=3000.0, metadata=bounds(gt=0, doc="cap rise rate per unit slip"
                                                                                  " below the target, bar/s"))
    max_build_barps: float = field(default=250.0, metadata=bounds(gt=0, doc="cap rise rate limit, bar/s"))
    engage_dump_bar: float = field(default=10.0, metadata=bounds(ge=0, doc="the cap starts this far below the"
                                                                          " request, bar"))
    release_s: float = field(default=0.3, metadata=bounds(ge=0, doc="ABS ends after the request stayed below the"
                                                                    " cap this long, s"))
    min_speed_kmh: float = field(default=6.0, metadata=bounds(ge=0, doc="no ABS below this speed"))
    min_request_bar: float = field(default=2.0, metadata=bounds(ge=0, doc="no ABS on a lighter request"))
    yaw_build_barps: float = field(default=150.0, metadata=bounds(gt=0, doc="split friction: the grippier front"
                                                                           " wheel's lead grows at most this fast"))
    rear_select_low: bool = True


class AbsController:
    def __init__(self, tuning: AbsTuning, pmax: float):
        self.t, self.pmax = tuning, pmax
        self.reset()

    def reset(self) -> None:
        self.active = [False] * 4
        self.cap = [self.pmax] * 4
        self.below = [0.0] * 4
        self.front_lead = None          # split friction: how far the other front wheel may lead, Pa

    def target(self, mu: float) -> float:
        t = self.t
        return max(t.min_target_slip, min(t.target_slip, t.target_slip * mu))

    def update(self, request: list[float], slip: tuple[float, ...], speed: float, mu: float,
               dt: float) -> list[float]:
        """The wheels' pressures (Pa) after ABS, from the requests (driver + ESP, Pa)."""
        t = self.t
        lam = self.target(mu)
        slow = speed < kmh_to_mps(t.min_speed_kmh)
        for i in range(4):
            req = request[i]
            if slow or req < bar_to_pa(t.min_request_bar):
                self._end(i)
                continue
            if not self.active[i] and slip[i] > lam + t.on_margin:
                self.active[i] = True
                self.cap[i] = max(req - bar_to_pa(t.engage_dump_bar), 0.0)
                self.below[i] = 0.0
            if not self.active[i]:
                continue
            e = slip[i] - lam
            rate = -bar_to_pa(t.dump_barps_per_slip) * e if e > 0 else min(
                bar_to_pa(t.build_barps_per_slip) * -e, bar_to_pa(t.max_build_barps))
            self.cap[i] = min(max(self.cap[i] + rate * dt, 0.0), self.pmax)
            self.below[i] = self.below[i] + dt if req < self.cap[i] else 0.0
            if self.below[i] > t.release_s:
                self._end(i)
        if t.rear_select_low and (self.active[RL] or self.active[RR]):
            low = min(self._limit(RL, request), self._limit(RR, request))
            for i in (RL, RR):
                self.active[i], self.cap[i] = True, low
        out = [min(request[i], self.cap[i]) if self.active[i] else request[i] for i in range(4)]
        return self._yaw_build(out, dt)

    def _limit(self, i: int, request: list[float]) -> float:
        return self.cap[i] if self.active[i] else request[i]

    def _end(self, i: int) -> None:
        self.active[i], self.cap[i], self.below[i] = False, self.pmax, 0.0

    def _yaw_build(self, p: list[float], dt: float) -> list[float]:
        """Split friction: while exactly one front wheel is in ABS, the other's pressure leads it by at most a lead
        that grows at `yaw_build_barps` from the start."""
        if self.active[FL] == self.active[FR]:
            self.front_lead = None
            return p
        low, high = (FL, FR) if self.active[FL] else (FR, FL)
        self.front_lead = 0.0 if self.front_lead is None else self.front_lead + bar_to_pa(self.t.yaw_build_barps) * dt
        p[high] = min(p[high], p[low] + self.front_lead)
        return p
