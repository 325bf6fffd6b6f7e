"""The ESP's pressure requests: rate-limited per second (the ECU's period does not change the ramp), within the
pressure limit, and the allocator's wheel and moment arithmetic (|M| = F t/2, F = p gain / r)."""
import numpy as np
import pytest

from common.wheels import FL, FR, RL, RR
from ecu.calibration import load_tuning
from ecu.esp import BrakeAllocator, braked_wheel
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle

DEMAND_PA = 100e5


@pytest.fixture(scope="module")
def vm():
    return vehicle_model(load_vehicle("sedan"))


def trace(vm, dt: float, duration_s: float = 0.2):
    b = BrakeAllocator(load_tuning().esp, vm)
    n = int(round(duration_s / dt))
    return np.arange(1, n + 1) * dt, np.array([b.update([DEMAND_PA, 0.0, 0.0, 0.0], dt)[0] for _ in range(n)])


def test_the_request_ramps_at_its_rate_whatever_the_period(vm):
    rate = load_tuning().esp.rate_barps * 1e5
    t10, p10 = trace(vm, 0.01)
    t5, p5 = trace(vm, 0.005)
    rising = p10 < DEMAND_PA
    assert p10[rising] == pytest.approx(rate * t10[rising], rel=1e-9)
    assert np.interp(t10, t5, p5) == pytest.approx(p10, rel=1e-9, abs=1.0)
    assert p10[-1] == DEMAND_PA


def test_the_request_never_passes_the_limit(vm):
    b = BrakeAllocator(load_tuning().esp, vm)
    for _ in range(100):
        p = b.update([10 * b.pmax] * 4, 0.01)
    assert p == [b.pmax] * 4


@pytest.mark.parametrize("moment, oversteer, wheel", [(-1000.0, True, FR), (1000.0, True, FL),
                                                      (1000.0, False, RL), (-1000.0, False, RR)])
def test_the_wheel_on_the_side_of_the_moment(moment, oversteer, wheel):
    assert braked_wheel(moment, oversteer) == wheel


def test_the_demand_gives_back_its_moment(vm):
    b = BrakeAllocator(load_tuning().esp, vm)
    for m, over in ((-1500.0, True), (800.0, False)):
        assert b.moment_of(b.demand(m, over)) == pytest.approx(m, rel=1e-12)
    for i in range(4):                       # gain: brake force per pascal, F = p k / r
        k = vm.brake_gain_front_nmpbar if i < 2 else vm.brake_gain_rear_nmpbar
        assert b.gain(i) * 1e5 == pytest.approx(k / vm.wheel_radius_m)
