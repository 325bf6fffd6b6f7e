"""ABS on a quarter car whose tyre follows Rill's characteristic (peak slip proportional to friction, sliding at
80 % of the peak): under a panic pedal it stops shorter than the locked wheel and close to the ideal v^2/(2 mu g),
never locks above its cut-off speed; and its rules: a light request or a slow car is left alone, the rear axle
selects low, the grippier front wheel's lead on split friction grows at the build-up rate, and a difference the
ESP asks for on purpose passes."""
import math

import pytest

from common.units import G, bar_to_pa
from common.wheels import FL, FR, RL, RR
from ecu.abs import AbsController, AbsTuning

T = AbsTuning()
PMAX = bar_to_pa(180.0)
M, J, R, GAIN = 375.0, 1.0, 0.3, 18.0 / 1e5         # quarter car: kg, kg m^2, m, N m per Pa


def tyre(slip, mu, fz):
    """Longitudinal force, positive braking: Rill's curve up to the peak at s^M = 0.12 mu, then down to 0.8 of it
    at 4 s^M and flat."""
    sm, k = 0.12 * mu, 3.5
    sigma = abs(slip) / sm
    f = k * sigma / (1 + sigma * (sigma + k - 2)) if sigma < 1 else 1 - 0.2 * min((sigma - 1) / 3, 1)
    return math.copysign(mu * fz * f, slip)


def stop(mu, abs_on, v0=100 / 3.6, pedal_bar=150.0, dt=0.0005, ecu_dt=0.01):
    """Distance to 1 m/s, max slip above the cut-off speed; hydraulics follow the target at 1000 bar/s."""
    ctl = AbsController(T, PMAX)
    v, w, p, x, target, worst = v0, v0 / R, 0.0, 0.0, 0.0, 0.0
    fz, every, k = M * G, round(ecu_dt / dt), 0
    while v > 1.0:
        slip = (v - w * R) / v
        if k % every == 0:
            req = min(bar_to_pa(pedal_bar), bar_to_pa(1000.0) * k * dt)
            target = ctl.update([req] * 4, (slip,) * 4, (v,) * 4, [p] * 4, v, mu, ecu_dt)[0] if abs_on else req
        p += max(-bar_to_pa(1000.0) * dt, min(bar_to_pa(1000.0) * dt, target - p))
        f = tyre(slip, mu, fz)
        torque = min(GAIN * p, f * R + J * w / dt)               # a locked wheel stays at zero
        w = max(w + dt * (f * R - torque) / J, 0.0)
        v -= dt * f / M
        x += dt * v
        if v > 6 / 3.6 + 0.5:
            worst = max(worst, slip)
        k += 1
    return x, worst


@pytest.mark.parametrize("mu", [1.0, 0.6, 0.3])
def test_abs_stops_shorter_than_the_locked_wheel_and_near_the_ideal(mu):
    v0 = 100 / 3.6
    ideal, locked = v0 ** 2 / (2 * mu * G), v0 ** 2 / (2 * 0.8 * mu * G)
    x_abs, worst = stop(mu, True)
    x_lock, lock_slip = stop(mu, False)
    assert lock_slip > 0.9 and x_lock == pytest.approx(locked, rel=0.1)   # the model locks without ABS
    assert x_abs < 0.95 * x_lock
    assert x_abs < 1.15 * ideal
    assert worst < 0.5


def test_a_light_request_or_a_slow_car_is_left_alone():
    ctl = AbsController(T, PMAX)
    p = [bar_to_pa(100.0)] * 4
    assert ctl.update([bar_to_pa(1.0)] * 4, (0.9,) * 4, (20.0,) * 4, p, 20.0, 1.0, 0.01) == [bar_to_pa(1.0)] * 4
    assert ctl.update(p, (0.9,) * 4, (1.0,) * 4, p, 1.0, 1.0, 0.01) == p
    assert ctl.update(p, (0.02,) * 4, (20.0,) * 4, p, 20.0, 1.0, 0.01) == p


def test_the_rear_axle_selects_low_by_default():
    ctl = AbsController(T, PMAX)
    p = [bar_to_pa(100.0)] * 4
    out = ctl.update(p, (0.0, 0.0, 0.5, 0.0), (20.0,) * 4, p, 20.0, 1.0, 0.01)
    assert out[RL] < bar_to_pa(100.0) and out[RR] == out[RL] and out[FL] == out[FR] == bar_to_pa(100.0)


def test_on_split_friction_the_grippier_front_wheel_leads_at_the_build_up_rate():
    ctl = AbsController(T, PMAX)
    req = [bar_to_pa(150.0)] * 4
    for n in range(1, 50):
        out = ctl.update(req, (0.5, 0.02, 0.0, 0.0), (25.0,) * 4, req, 25.0, 1.0, 0.01)   # the left front on ice
        assert out[FR] - out[FL] <= bar_to_pa(T.yaw_build_barps) * 0.01 * (n - 1) + 1e-6
    assert out[FR] > out[FL] + bar_to_pa(50.0)                                # it does build
    assert ctl.target(0.2) == pytest.approx(max(T.min_target_slip, 0.2 * T.target_slip))


def test_a_difference_the_esp_asks_for_passes_the_build_up_limit():
    ctl = AbsController(T, PMAX)
    req = [bar_to_pa(40.0), bar_to_pa(100.0), bar_to_pa(40.0), bar_to_pa(40.0)]
    esp = (0.0, bar_to_pa(60.0), 0.0, 0.0)
    out = ctl.update(req, (0.5, 0.02, 0.0, 0.0), (25.0,) * 4, req, 25.0, 1.0, 0.01, esp)
    assert out[FR] == pytest.approx(out[FL] + bar_to_pa(60.0))
