"""Split friction while braking (ecu.split): the compensation band of the reference, what counts as split friction,
and the closed loop against the issue's target (heading, lateral deviation, stopping distance against the ideal for
the mean friction), from the plant's truth."""
import math

import pytest

from ecu.calibration import load_tuning
from ecu.split import SplitMoment, SplitTuning, equivalent_steer, intended_steer
from hil.calibrate import vehicle_model
from hil.runner import resolve, run_one
from plant_sim.params import load_vehicle

VM = vehicle_model(load_vehicle("sedan"))
T = SplitTuning(braked_stiffness=1.0, min_braked_stiffness=0.25)
M = 4000.0                                  # N m, positive: the brakes turn the car left (ISO 8855)


def test_the_band_is_the_spread_of_the_equivalent_steer_over_the_stiffness_range():
    nominal, widest = equivalent_steer(VM, M, 1.0), equivalent_steer(VM, M, 0.25)
    assert widest == pytest.approx(4.0 * nominal)
    band = widest - nominal
    # the driver countersteers (against the moment: negative); the reference already holds the nominal compensation
    for extra in (0.0, 0.5 * band, band):
        assert intended_steer(VM, -extra, M, T) == 0.0          # within the band: compensation, no wish to turn
    assert intended_steer(VM, -(band + 0.01), M, T) == pytest.approx(-0.01)     # beyond it: the rest is a wish
    assert intended_steer(VM, 0.02, M, T) == 0.02               # towards the moment: the driver's as it is


def test_without_a_split_moment_or_a_band_the_steer_is_the_drivers():
    assert intended_steer(VM, -0.05, 0.0, T) == -0.05
    assert intended_steer(VM, -0.05, M, SplitTuning(braked_stiffness=0.7, min_braked_stiffness=0.7)) == -0.05


def test_a_band_below_nothing_is_refused():
    with pytest.raises(ValueError, match="min_braked_stiffness"):
        SplitTuning(braked_stiffness=0.5, min_braked_stiffness=0.6)


def test_only_the_drivers_braking_is_split_friction():
    """An ESP intervention alone also brakes one side under ABS: that moment is the controller's own."""
    args = (2000.0, True, 0.5, 0.01)
    esp_only, pedal = SplitMoment(T), SplitMoment(T)
    for _ in range(300):                    # 3 s: 20 filter time constants
        esp_only.update(*args, driver_brakes=False)
        pedal.update(*args, driver_brakes=True)
    assert esp_only.moment == 0.0 and pedal.moment == pytest.approx(2000.0, rel=1e-3)


def test_the_default_tuning_has_a_band():
    t = load_tuning("default").split
    assert 0.0 < t.min_braked_stiffness < t.braked_stiffness


# Measured on the default tuning: `esp` without a steering actuator stops in 1.33 (sedan) and 1.39 (SUV) times the
# ideal distance (the car yaws towards the dry side, the ESP takes pressure off the dry wheels, and only the
# driver's lagging countersteer helps).
NOT_MET = {("esp", "sedan"), ("esp", "suv")}


@pytest.mark.parametrize("mode,vehicle", [
    pytest.param(m, v, id=f"{m}-{v}",
                 marks=[pytest.mark.xfail(strict=True, reason="see NOT_MET")] if (m, v) in NOT_MET else [])
    for m in ("afs", "esp", "parallel", "integrated", "allocation") for v in ("sedan", "suv")])
def test_split_mu_braking_from_100_kmh_meets_the_target(mode, vehicle):
    b = run_one(resolve("split_mu_braking", vehicle, mode), auth=False).report["braking"]
    assert b["heading_change_deg"] <= 10.0, b
    assert b["lateral_deviation_m"] <= 1.0, b
    assert math.isfinite(b["stopping_distance_ratio"]) and b["stopping_distance_ratio"] <= 1.3, b
