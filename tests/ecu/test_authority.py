"""The upper layer's view of the tyres against theory: the authority is the slope of Rill's characteristic (checked
against its numerical derivative), 1 in the linear range and 0 at the peak, whose slip scales with friction; the
loads balance the weight and carry the rigid body's load transfer; the lateral forces give m a_y and I_z r'; past
the peak the standalone AFS stops countersteering."""
import math

import pytest

from common.units import G
from ecu.authority import AuthorityTuning, authority, braking_reserve, lateral_forces, wheel_loads
from ecu.calibration import load_tuning
from ecu.core import EcuCore
from ecu.modes.base import Situation
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle

T = AuthorityTuning()


def rill(sigma, k):
    """F/F^M at sigma = s/s^M (REFERENCE: TMeasy's generalised characteristic up to the peak)."""
    return k * sigma / (1 + sigma * (sigma + k - 2))


@pytest.mark.parametrize("sigma", [0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99])
def test_the_authority_is_the_characteristics_slope_relative_to_its_initial_one(sigma):
    k, h = T.curve_factor, 1e-6
    slope = (rill(sigma + h, k) - rill(max(sigma - h, 0.0), k)) / (sigma + h - max(sigma - h, 0.0)) / k
    alpha = sigma * math.radians(T.front_peak_slip_deg)
    assert authority(alpha, 1.0, T) == pytest.approx(slope, rel=1e-5, abs=1e-6)
    assert authority(-alpha, 1.0, T) == authority(alpha, 1.0, T)


def test_no_authority_at_or_beyond_the_peak_and_the_peak_scales_with_friction():
    peak = math.radians(T.front_peak_slip_deg)
    assert authority(0.0, 1.0, T) == 1.0
    assert authority(peak, 1.0, T) == 0.0 and authority(2 * peak, 1.0, T) == 0.0
    assert authority(0.3 * peak * 0.5, 0.3, T) == pytest.approx(authority(0.5 * peak, 1.0, T))
    a = [authority(x * peak / 20, 1.0, T) for x in range(21)]
    assert all(x >= y for x, y in zip(a, a[1:]))


@pytest.fixture(scope="module")
def vm():
    return vehicle_model(load_vehicle("suv"))


@pytest.mark.parametrize("ax, ay", [(0.0, 0.0), (-6.0, 0.0), (0.0, 5.0), (-3.0, -4.0)])
def test_the_loads_balance_the_weight_and_carry_the_load_transfer(vm, ax, ay):
    fz = wheel_loads(vm, ax, ay)
    m, h, L = vm.mass_kg, vm.cg_height_m, vm.wheelbase_m
    assert sum(fz) == pytest.approx(m * G)
    assert fz[0] + fz[1] == pytest.approx(m * G * vm.lr_m / L - m * ax * h / L)      # braking loads the front
    # the roll moment of the lateral force is taken by the left-right load difference
    roll = (fz[1] - fz[0]) * vm.track_front_m / 2 + (fz[3] - fz[2]) * vm.track_rear_m / 2
    assert roll == pytest.approx(m * ay * h)


def test_the_lateral_forces_give_the_accelerations(vm):
    fz = wheel_loads(vm, 0.0, 6.0)
    fy = lateral_forces(vm, 6.0, 1.5, fz)
    assert sum(fy) == pytest.approx(vm.mass_kg * 6.0)
    assert vm.lf_m * (fy[0] + fy[1]) - vm.lr_m * (fy[2] + fy[3]) == pytest.approx(vm.yaw_inertia_kgm2 * 1.5)
    reserve = braking_reserve(vm, 1.0, T, fz, fy)
    for r, z, y in zip(reserve, fz, fy):
        assert r * r + y * y == pytest.approx(z * z)                # the friction circle at mu 1
    assert braking_reserve(vm, 0.1, T, fz, fy) == (0.0,) * 4        # ice: the lateral forces use it all


@pytest.mark.parametrize("sigma", [1.5, 2.5, 4.0])
def test_beyond_the_peak_a_step_back_towards_it_raises_the_force(sigma):
    """Why the standalone AFS stops at the peak: past it the characteristic falls, so a countersteer that takes the
    slip angle back towards the peak (not through it) raises the force it means to lower."""
    k = T.curve_factor
    assert rill(sigma - 0.4, k) > rill(sigma, k)


def sliding_rear(alpha_f: float, mu: float = 0.3):
    """A car yawing right beyond its reference at friction `mu`, the rear out (sideslip 8 deg): every law asks a
    countersteer (a positive AFS angle); its front axle at slip angle alpha_f."""
    return Situation(dt=0.01, speed=22.0, yaw_rate=-0.30, ref_yaw_rate=-0.15, yaw_error=-0.15, yaw_error_rate=0.0,
                     beta=math.radians(8.0), beta_rate=0.1, oversteer=True, road_wheel_driver=0.0, slow=False,
                     mu=mu, front_slip=alpha_f, authority=authority(alpha_f, mu, T), lat_accel=-2.5,
                     beta_excess=math.radians(8.0), beta_bound=math.radians(4.0))


@pytest.mark.parametrize("mode", ["afs", "parallel"])
def test_the_standalone_afs_countersteers_only_while_the_front_has_authority(vm, mode):
    peak = math.radians(T.front_peak_slip_deg) * 0.3
    within = EcuCore(mode, vm, load_tuning()).mode.step(sliding_rear(-0.5 * peak))
    assert within.afs_on and within.afs_target > 0.0
    beyond = EcuCore(mode, vm, load_tuning()).mode.step(sliding_rear(-2.0 * peak))
    assert beyond.afs_target is None                        # the law fades out
