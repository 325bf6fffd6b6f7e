"""The reference quantities against the linear single-track model they come from: the steady-state sideslip of a
turn against the model's own steady state, solved from its two equations; and what the steering modes' sideslip
trigger (eq. 21) does with it: it counts from the steady sideslip, not from zero; and the yaw-rate error, whose
understeer is judged against the reference through the car's lag."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ecu.calibration import load_tuning
from ecu.core import EcuCore
from ecu.modes.base import Situation
from ecu.filters import lag
from ecu.reference import steady_sideslip, yaw_error
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle


@pytest.fixture(scope="module")
def vm():
    return vehicle_model(load_vehicle("sedan"))


def single_track_steady(vm, v: float, delta: float) -> tuple[float, float]:
    """REFERENCE: the linear single-track model's steady state (beta' = r' = 0) for a front steer delta:
    m v (beta' + r) = -c_f (beta + l_f r / v - delta) - c_r (beta - l_r r / v),
    I_z r' = -l_f c_f (beta + l_f r / v - delta) + l_r c_r (beta - l_r r / v)."""
    cf, cr, lf, lr, m = (vm.cornering_stiffness_front_npr, vm.cornering_stiffness_rear_npr, vm.lf_m, vm.lr_m,
                         vm.mass_kg)
    a = np.array([[cf + cr, m * v + (cf * lf - cr * lr) / v],
                  [lf * cf - lr * cr, (lf * lf * cf + lr * lr * cr) / v]])
    beta, r = np.linalg.solve(a, np.array([cf * delta, lf * cf * delta]))
    return float(beta), float(r)


@pytest.mark.parametrize("v", [8.0, 15.0, 22.0, 30.0, 40.0])
@pytest.mark.parametrize("delta_deg", [-2.0, 0.5, 1.5])
def test_steady_sideslip_is_the_single_track_steady_state(vm, v, delta_deg):
    beta, r = single_track_steady(vm, v, math.radians(delta_deg))
    assert steady_sideslip(vm, v, v * r) == pytest.approx(beta, rel=1e-9, abs=1e-12)    # a_y = v r when steady


def test_steady_sideslip_changes_sign_at_the_tangent_speed(vm):
    v_t = math.sqrt(vm.lr_m * vm.wheelbase_m * vm.cornering_stiffness_rear_npr / (vm.mass_kg * vm.lf_m))
    assert steady_sideslip(vm, 0.9 * v_t, 3.0) > 0.0 > steady_sideslip(vm, 1.1 * v_t, 3.0)


def situation(vm, beta: float, beta_rate: float, v: float = 25.0, a_y: float = 6.0) -> Situation:
    """A steady left turn with the yaw rate on the reference: only eq. 21 can trigger."""
    r = a_y / v
    return Situation(dt=0.01, speed=v, yaw_rate=r, ref_yaw_rate=r, yaw_error=0.0, yaw_error_rate=0.0, beta=beta,
                     beta_rate=beta_rate, oversteer=False, road_wheel_driver=0.02, slow=False, lat_accel=a_y,
                     beta_excess=beta - steady_sideslip(vm, v, a_y))


@pytest.mark.parametrize("mode", ["afs", "parallel", "integrated", "allocation"])
def test_the_steering_modes_look_past_the_steady_sideslip(vm, mode):
    natural = steady_sideslip(vm, 25.0, 6.0)
    threshold = math.radians(load_tuning().afs.activation.sideslip_deg)
    within = natural - 0.9 * threshold              # beyond eq. 21's threshold as a raw sideslip, and growing
    assert within < -threshold
    calm = EcuCore(mode, vm, load_tuning()).mode.step(situation(vm, within, -0.01))
    assert not calm.afs_on and calm.afs_target is None
    sliding = EcuCore(mode, vm, load_tuning()).mode.step(situation(vm, natural - 1.5 * threshold, -0.01))
    assert sliding.afs_on


@pytest.mark.parametrize("r, r_d, r_lagged, want", [
    (0.30, 0.20, 0.10, 0.10),         # beyond the static reference: oversteer, against it
    (-0.30, -0.20, -0.10, -0.10),     # ... turning right
    (0.10, 0.30, 0.20, -0.10),        # short of it, and of the lagged one: understeer against the lagged
    (0.10, 0.30, 0.05, 0.0),          # short of the static one, ahead of the lagged one: the car's lag, no error
    (0.10, 0.30, 0.40, -0.20),        # the lagged one beyond the static one: never more than against the static
    (0.0, 0.20, 0.20, -0.20),         # steady (lagged = static): the static error
    (-0.05, 0.20, 0.10, -0.25),       # turning the other way: not short of the reference, against the static
])
def test_understeer_is_judged_against_the_lagged_reference(r, r_d, r_lagged, want):
    assert yaw_error(r, r_d, r_lagged) == pytest.approx(want, abs=1e-12)


def test_the_lag_is_first_order():
    """REFERENCE: x' = (u - x) / tau, backward Euler: after n steps of a unit step, 1 - (tau / (tau + dt))^n."""
    x, dt, tau = None, 0.01, 0.1
    x = lag(x, 0.0, dt, tau)
    for _ in range(10):
        x = lag(x, 1.0, dt, tau)
    assert x == pytest.approx(1.0 - (tau / (tau + dt)) ** 10, rel=1e-12)
    assert lag(0.3, 1.0, dt, 0.0) == 1.0                                  # no lag


def understeering(vm, beta: float, v: float = 22.0, a_y: float = 5.0) -> Situation:
    """A left turn at the limit, the car yawing 0.04 rad/s short of the reference, the sideslip its own."""
    r = a_y / v
    return Situation(dt=0.01, speed=v, yaw_rate=r, ref_yaw_rate=r + 0.04, yaw_error=-0.04, yaw_error_rate=0.0,
                     beta=beta, beta_rate=-0.01, oversteer=False, road_wheel_driver=0.05, slow=False, lat_accel=a_y,
                     beta_excess=beta - steady_sideslip(vm, v, a_y), mu=0.6, beta_bound=0.2)


@pytest.mark.parametrize("mode", ["afs", "esp", "parallel", "integrated", "allocation"])
def test_an_understeering_car_is_never_turned_out_of_its_turn(vm, mode):
    """The SUV's step steer at friction 0.59: at -1.4 deg of its own sideslip the laws' sideslip terms outweigh the
    understeer's yaw term; the correction they add up to would brake the outer rear wheel or countersteer."""
    s = understeering(vm, math.radians(-1.4))
    core = EcuCore(mode, vm, load_tuning())
    d = core.mode.step(s)
    assert s.understeer
    assert (d.afs_target or 0.0) >= 0.0                           # no countersteer
    assert d.moment >= 0.0 and d.moment_total >= 0.0             # no moment out of the turn
    if any(d.esp_demand):
        assert core.brakes.moment_of(d.esp_demand, core.brakes.forces_of(d.esp_demand)) >= 0.0


@pytest.mark.parametrize("mode", ["esp", "parallel", "integrated", "allocation"])
def test_a_sliding_rear_is_corrected_even_while_the_car_understeers(vm, mode):
    """The same turn with the sideslip growing (0.05 rad/s) or the yaw rate changing (a transient): the sideslip
    terms keep their say (in a sine with dwell's dwell the rear slides while the front still understeers)."""
    for change in ({"beta_rate": -0.05}, {"yaw_accel": 1.0}):
        s = dataclasses.replace(understeering(vm, math.radians(-6.0)), **change)      # beyond the ESP's 4.8 deg
        d = EcuCore(mode, vm, load_tuning()).mode.step(s)
        assert d.moment_total < 0.0 or d.moment < 0.0, (mode, change)
