"""What the upper layer knows of the tyres' reserve: the front axle's slip angle and its lateral authority, and each
wheel's load and remaining longitudinal force in its friction circle.

Authority: the front axle's remaining lateral stiffness, relative to its linear one, from Rill's characteristic
F(s) = k sigma / (1 + sigma (sigma + k - 2)) (in units of the peak force, sigma = s / s^M, k = dF0 s^M / F^M): its
slope dF/dsigma / k = (1 - sigma^2) / (1 + sigma (sigma + k - 2))^2 is 1 in the linear range and 0 at the peak. The
peak slip scales with the road's friction (s^M is proportional to mu), so on ice the front axle loses its authority
at a fifth of the dry slip angle. This replaces the paper's fade with the sideslip, which switched the steering off
exactly while the car slid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from common.units import G
from common.wheels import is_front
from typedtoml import bounds

from .vehicle_model import VehicleModel


@dataclass(frozen=True)
class AuthorityTuning:
    front_peak_slip_deg: float = field(default=9.0, metadata=bounds(gt=0, lt=30, doc="front axle's slip angle at its"
                                                                               " force peak on a dry road, deg"))
    curve_factor: float = field(default=3.5, metadata=bounds(ge=2, doc="k = dF0 s^M / F^M of the tyres' lateral"
                                                                       " characteristic"))
    peak_friction: float = field(default=1.0, metadata=bounds(gt=0, doc="a tyre's peak force over its load at the"
                                                                        " road's friction (per unit mu)"))


def front_slip_angle(front_steer: float, beta: float, yaw_rate: float, speed: float, vm: VehicleModel) -> float:
    """alpha_f = delta - beta - l_f r / v (the single-track model's, REFERENCE)."""
    return front_steer - beta - vm.lf_m * yaw_rate / max(speed, 1.0)


def authority(alpha_f: float, mu: float, t: AuthorityTuning) -> float:
    """The front axle's lateral stiffness left at slip angle alpha_f on a road of friction mu, 0..1."""
    sigma = abs(alpha_f) / (math.radians(t.front_peak_slip_deg) * max(mu, 0.05))
    if sigma >= 1.0:
        return 0.0
    k = t.curve_factor
    return (1.0 - sigma * sigma) / (1.0 + sigma * (sigma + k - 2.0)) ** 2


def wheel_loads(vm: VehicleModel, ax: float, ay: float) -> tuple[float, float, float, float]:
    """Static loads plus the longitudinal and lateral load transfer (rigid body, lateral split by the axle
    loads), N, never below zero."""
    m, h, L = vm.mass_kg, vm.cg_height_m, vm.wheelbase_m
    front, rear = m * G * vm.lr_m / L, m * G * vm.lf_m / L
    dx = m * ax * h / L                                  # braking (ax < 0) loads the front
    axle = (front - dx, front - dx, rear + dx, rear + dx)
    out = []
    for i in range(4):
        t = vm.track_front_m if is_front(i) else vm.track_rear_m
        share = (front if is_front(i) else rear) / (m * G)
        dy = m * ay * h / t * share                     # a left turn (ay > 0) loads the right wheels
        left = i % 2 == 0
        out.append(max(axle[i] / 2 + (-dy if left else dy), 0.0))
    return tuple(out)


def lateral_forces(vm: VehicleModel, ay: float, yaw_accel: float, loads: tuple[float, ...]) -> tuple[float, ...]:
    """Each wheel's lateral force from the single-track axle forces (F_yf = (l_r m a_y + I_z r')/L, F_yr =
    (l_f m a_y - I_z r')/L), split within an axle by the wheels' loads, N."""
    L = vm.wheelbase_m
    fyf = (vm.lr_m * vm.mass_kg * ay + vm.yaw_inertia_kgm2 * yaw_accel) / L
    fyr = (vm.lf_m * vm.mass_kg * ay - vm.yaw_inertia_kgm2 * yaw_accel) / L
    out = []
    for i in range(4):
        a, b = (0, 1) if is_front(i) else (2, 3)
        total = loads[a] + loads[b]
        out.append((fyf if is_front(i) else fyr) * (loads[i] / total if total > 0 else 0.5))
    return tuple(out)


def braking_reserve(vm: VehicleModel, mu: float, t: AuthorityTuning, loads, lateral) -> tuple[float, ...]:
    """Each wheel's longitudinal force left in its friction circle, N."""
    return tuple(math.sqrt(max((mu * t.peak_friction * fz) ** 2 - fy * fy, 0.0)) for fz, fy in zip(loads, lateral))
