"""Bad parameter and scenario files give one clear error naming the file and the key."""
import pytest

from plant_sim.params import TYRE_DIR, VEHICLE_DIR, load_vehicle
from plant_sim.scenario import SCENARIO_DIR, load_scenario
from config_support import edited, raises
from typedtoml import ConfigError


def test_missing_key(tmp_path):
    p = edited(VEHICLE_DIR / "sedan.toml", tmp_path, "mass_kg = 1550.0\n", "")
    raises(load_vehicle, p, "body.mass_kg", "missing key")


def test_negative_mass(tmp_path):
    p = edited(VEHICLE_DIR / "sedan.toml", tmp_path, "mass_kg = 1550.0", "mass_kg = -1550.0")
    raises(load_vehicle, p, "body.mass_kg", "greater than 0")


def test_unknown_key_and_wrong_type(tmp_path):
    p = edited(VEHICLE_DIR / "sedan.toml", tmp_path, "wheelbase_m = 2.78", "wheelbase_m = 2.78\nwheelbase = 3")
    raises(load_vehicle, p, "body.wheelbase", "unknown key")
    p = edited(VEHICLE_DIR / "sedan.toml", tmp_path, "wheelbase_m = 2.78", 'wheelbase_m = "long"')
    raises(load_vehicle, p, "body.wheelbase_m", "expected a number")


def test_tyre_slope_below_two_peak_over_slip(tmp_path):
    tyre = edited(TYRE_DIR / "tum_215_55r18.toml", tmp_path, "initial_slope_n = [80000.0, 152000.0]",
                  "initial_slope_n = [40000.0, 152000.0]", "bad_tyre.toml")
    veh = edited(VEHICLE_DIR / "sedan.toml", tmp_path, 'tyre = "tum_215_55r18"', 'tyre = "./bad_tyre.toml"')
    with pytest.raises(ConfigError) as e:
        load_vehicle(veh)
    msg = str(e.value)
    assert str(tyre) in msg and "'lateral.initial_slope_n'" in msg and "2 FM/sM" in msg


def test_unknown_tyre_names_the_vehicle_key(tmp_path):
    p = edited(VEHICLE_DIR / "sedan.toml", tmp_path, 'tyre = "tum_215_55r18"', 'tyre = "no_such_tyre"')
    raises(load_vehicle, p, "front.tyre", "no built-in tyre")


def test_cg_behind_rear_axle(tmp_path):
    p = edited(VEHICLE_DIR / "sedan.toml", tmp_path, "cg_to_front_axle_m = 1.20", "cg_to_front_axle_m = 3.0")
    raises(load_vehicle, p, "body.cg_to_front_axle_m", "below the wheelbase")


def test_bad_scenarios(tmp_path):
    src = SCENARIO_DIR / "fmvss126_swd.toml"
    p = edited(src, tmp_path, 'type = "sine_with_dwell"', 'type = "zigzag"')
    raises(load_scenario, p, "steering.type", "expected one of")
    p = edited(src, tmp_path, "amplitude_deg = 180.0", "amplitude_deg = -5.0")
    raises(load_scenario, p, "steering.amplitude_deg", "at least 0")
    p = edited(src, tmp_path, "amplitude_deg = 180.0\n", "")
    raises(load_scenario, p, "steering.amplitude_deg", "needs an amplitude")
    p = edited(src, tmp_path, "duration_s = 6.5\n", "")
    raises(load_scenario, p, "duration_s", "missing key")
    p = edited(SCENARIO_DIR / "split_mu_braking.toml", tmp_path, "mu = 0.2", "mu = 0.0")
    raises(load_scenario, p, "road.patches[0].mu", "greater than")
    p = edited(SCENARIO_DIR / "split_mu_braking.toml", tmp_path, 'type = "straight"', 'type = "oval"')
    raises(load_scenario, p, "course.type", "expected one of 'iso3888_2', 'straight'")


def test_not_toml(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("name = \n")
    with pytest.raises(ConfigError) as e:
        load_scenario(p)
    assert str(p) in str(e.value) and "not valid TOML" in str(e.value)


def test_every_builtin_file_loads():
    from typedtoml import builtin_names
    vehicles, scenarios = builtin_names(VEHICLE_DIR), builtin_names(SCENARIO_DIR)
    assert {"sedan", "suv"} <= set(vehicles) and {"fmvss126_swd", "iso3888_2", "iso7401_step"} <= set(scenarios)
    for name in vehicles:
        load_vehicle(name)
    for name in scenarios:
        load_scenario(name)


@pytest.mark.parametrize("step_s", [0.004, 0.0])
def test_step_outside_the_accepted_range(step_s):
    from plant_sim.simulate import Run
    with pytest.raises(ValueError, match=r"step_s: the plant's fixed step must be between 10 us and 2 ms"):
        Run(load_scenario("straight"), load_vehicle("sedan"), step_s=step_s)
