"""The brake allocator's slip limiter acts per second, not per cycle: the ECU's period does not change it."""
import numpy as np
import pytest

from ecu.calibration import load_tuning
from ecu.esp import BrakeAllocator
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle

SLIP, SLIP_FROM_S, DEMAND_PA = 0.14, 0.06, 100e5


def pressure_trace(dt: float, duration_s: float = 0.15):
    """Front-left request under a constant demand; from SLIP_FROM_S the wheel slips beyond the limit."""
    tuning = load_tuning()
    b = BrakeAllocator(tuning.esp, vehicle_model(load_vehicle("sedan")))
    t, p = [], []
    for k in range(int(round(duration_s / dt))):
        slip = [SLIP if k * dt >= SLIP_FROM_S - 1e-12 else 0.0, 0.0, 0.0, 0.0]
        p.append(b.update([DEMAND_PA, 0.0, 0.0, 0.0], slip, dt)[0])
        t.append((k + 1) * dt)
    return np.array(t), np.array(p), tuning.esp


def test_the_pressure_cut_is_a_rate_whatever_the_period():
    t10, p10, esp = pressure_trace(0.01)
    t5, p5, _ = pressure_trace(0.005)
    cut_rate = esp.slip_gain_barps * 1e5 * (SLIP - esp.slip_limit)           # Pa/s, below the request rate limit
    assert cut_rate < esp.rate_barps * 1e5
    falling = (t10 > SLIP_FROM_S + 0.02) & (p10 > 0)
    slope = np.diff(p10[falling]) / 0.01
    assert slope == pytest.approx(-cut_rate, rel=1e-9)                      # the cut, per second
    assert np.max(np.abs(np.interp(t10, t5, p5) - p10)) <= 0.5 * cut_rate * 0.01 + 1.0   # the same at half period
