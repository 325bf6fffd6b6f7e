"""Traction control: a spinning wheel is braked (its pressure grows while it spins beyond the threshold, within the
limit), a rolling one is not, and nothing brakes while the driver does; in the plant, the SUV's unloaded inner rear
wheel no longer spins up in the slowly increasing steer."""
import pytest

from common.units import bar_to_pa
from ecu.traction import TractionControl, TractionTuning
from hil.runner import resolve, run_one

T = TractionTuning()


def test_a_spinning_wheel_is_braked_and_a_rolling_one_is_not():
    tc = TractionControl(T)
    for _ in range(100):
        p = tc.update((0.0, 0.0, -0.5, 0.0), (20.0,) * 4, 20.0, False, 0.01)
    assert p[0] == p[1] == p[3] == 0.0
    assert p[2] == pytest.approx(bar_to_pa(T.max_pressure_bar))
    assert tc.update((0.0, 0.0, -0.5, 0.0), (20.0,) * 4, 20.0, True, 0.01) == [0.0] * 4


def test_the_suvs_inner_rear_wheel_does_not_spin_up():
    esp = run_one(resolve("fmvss126_sis", "suv", "esp"))
    none = run_one(resolve("fmvss126_sis", "suv", "none")).truth
    assert none["wheel_speed_rl_mps"].max() > 3 * none["speed_mps"].max()          # it does without control
    assert esp.truth["wheel_speed_rl_mps"].max() < 0.5 * none["wheel_speed_rl_mps"].max()
    assert not any(r["fault_range"] for r in esp.ecu)
