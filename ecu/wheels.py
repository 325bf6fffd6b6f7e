"""Wheel kinematics: each wheel's own velocity in its wheel plane, from the vehicle's estimated speed and sideslip,
the yaw rate and the wheel's steer angle, and its longitudinal slip against the wheel-speed sensor.

A wheel at (x_i, y_i) from the CG moves at v_i = (v cos beta - r y_i, v sin beta + r x_i); steered by delta_i its
plane's forward direction is (cos delta_i, sin delta_i), so v_long,i = v_x,i cos delta_i + v_y,i sin delta_i. The
slip is (v_long,i - w_i) / v_long,i, positive when the wheel turns slower than it travels (braking). Without the
steer and slip angles a front wheel of a car turning hard reads a slip of 0.2-0.6 that it does not have.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from common.wheels import is_front

from .vehicle_model import VehicleModel

MIN_SPEED_MPS = 1.0              # below this the slip's denominator is held: a slip at standstill means nothing


@dataclass(frozen=True)
class WheelMotion:
    plane_speed: tuple[float, float, float, float]      # v_long per wheel, m/s
    slip: tuple[float, float, float, float]             # longitudinal slip, positive braking


def wheel_x(vm: VehicleModel) -> tuple[float, float, float, float]:
    return tuple(vm.lf_m if is_front(i) else -vm.lr_m for i in range(4))


def wheel_motion(vm: VehicleModel, speed: float, beta: float, yaw_rate: float, front_steer: float,
                 wheel_speed: tuple[float, ...]) -> WheelMotion:
    """Each wheel's velocity in its plane and its slip; `front_steer` the road-wheel angle of the front wheels
    (the driver's through the ratio plus the AFS), rad."""
    vx, vy = speed * math.cos(beta), speed * math.sin(beta)
    plane, slip = [], []
    for i, (x, y, w) in enumerate(zip(wheel_x(vm), vm.wheel_y_m, wheel_speed)):
        d = front_steer if is_front(i) else 0.0
        v = (vx - yaw_rate * y) * math.cos(d) + (vy + yaw_rate * x) * math.sin(d)
        plane.append(v)
        slip.append((v - w) / max(v, MIN_SPEED_MPS))
    return WheelMotion(tuple(plane), tuple(slip))
