"""What every mode shares: the upper layer's view of the cycle it is given, what it hands the lower layers, and
the small interface each mode implements (the way openpilot's lateral controllers share one base class)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from ..afs import AfsController
from ..esp import BrakeAllocator
from ..vehicle_model import VehicleModel


@dataclass(frozen=True)
class Situation:
    """The cycle as the upper layer sees it, in SI units."""
    dt: float
    speed: float                 # estimated vehicle speed
    yaw_rate: float              # measured
    ref_yaw_rate: float          # desired, bounded by friction
    yaw_error: float             # measured minus desired
    yaw_error_rate: float
    beta: float                  # sideslip estimate
    beta_rate: float
    oversteer: bool
    road_wheel_driver: float     # the driver's road-wheel angle
    slow: bool                   # below the speed where control acts
    mu: float = 1.0              # the road's friction as estimated
    beta_bound: float = 0.0      # the sideslip bound at that friction
    front_slip: float = 0.0      # front axle slip angle, rad
    authority: float = 1.0       # the front axle's lateral authority, 0..1 (ecu.authority)
    lat_accel: float = 0.0       # at the CG, m/s^2
    long_accel: float = 0.0
    yaw_accel: float = 0.0       # rad/s^2
    master_pressure: float = 0.0  # the driver's, Pa
    abs_cap: tuple = (float("inf"),) * 4     # what ABS lets each wheel have, Pa
    base_pressure: tuple = (0.0,) * 4        # the driver's pressure as ABS lets it through, per wheel, Pa
    split_steer: float = 0.0     # the AFS feed-forward against a split-friction brake moment (ecu.split), rad
    beta_excess: float = 0.0     # the sideslip beyond the linear car's steady one at lat_accel (reference)

    @property
    def understeer(self) -> bool:
        """The car yaws less than the reference asks, and does not oversteer."""
        return not self.oversteer and self.ref_yaw_rate * self.yaw_error < 0.0


def into_turn(value: float, s: Situation, ref) -> float:
    """A correction (yaw moment, or AFS angle: positive turns left) as an understeering car in a steady turn may take
    it (`ref`: ecu.reference.Reference): none that turns it out of the turn it yaws too little for. Only the laws'
    sideslip terms can ask that while the car understeers, from the sideslip a stable car has in a turn near its
    limit; braking the outer wheel or countersteering for it takes yaw from a car that already lacks it. In a
    transient (the yaw rate changing, or the sideslip growing: the rear slides) they anticipate, and stay."""
    steady = abs(s.yaw_accel) < ref.steady_yaw_accel_radps2 and not (
        s.beta * s.beta_rate > 0.0 and abs(s.beta_rate) > ref.steady_sideslip_rate_radps)
    return 0.0 if s.understeer and steady and value * s.ref_yaw_rate < 0.0 else value


@dataclass
class Demand:
    """What a mode asks of the lower layers this cycle, and its own log quantities (ecu.signals.CycleLog)."""
    afs_target: float | None = None                      # None: the AFS fades out
    esp_demand: list[float] = field(default_factory=lambda: [0.0] * 4)      # wheel pressures, Pa
    moment: float = 0.0                                  # yaw moment given to the brakes, N m
    afs_on: bool = False
    esp_on: bool = False
    afs_authority: float = 0.0
    moment_total: float = 0.0
    moment_afs: float = 0.0
    front_slip_est: float = 0.0


class Mode:
    """A control mode: `reset()` forgets its state (the fault path calls it), `step(situation)` gives its demand.
    The lower-layer controllers (AFS, brakes) are shared with the core, which runs them after the mode."""
    name: ClassVar[str]
    actuates: ClassVar[bool] = True      # commands actuators (and so has ABS under its brakes)
    steers: ClassVar[bool] = True        # commands the AFS (and so compensates a split-friction moment)

    def __init__(self, tuning, vm: VehicleModel, afs: AfsController, brakes: BrakeAllocator):
        self.tuning, self.vm, self.afs, self.brakes = tuning, vm, afs, brakes

    def reset(self) -> None:
        """Nothing to forget by default."""

    def step(self, s: Situation) -> Demand:
        raise NotImplementedError
