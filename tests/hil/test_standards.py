"""Scenario types: every built-in scenario names a known standard; an unknown one names the file and the key."""
import pytest

from config_support import edited, raises
from hil import standards
from hil.runner import resolve
from plant_sim.scenario import SCENARIO_DIR, load_scenario
from typedtoml import builtin_names


@pytest.mark.parametrize("name", builtin_names(SCENARIO_DIR))
def test_builtin_scenarios_name_a_known_standard(name):
    assert load_scenario(name).standard in standards.STANDARDS


def test_an_unknown_standard_is_the_scenario_files_error(tmp_path):
    bad = edited(SCENARIO_DIR / "straight.toml", tmp_path, 'standard = "straight"', 'standard = "iso9999"')
    raises(lambda p: resolve(str(p), "sedan", "none"), bad, "standard", "unknown standard 'iso9999'")


def test_a_standard_with_metrics_has_cells_for_the_tables():
    for s in standards.STANDARDS.values():
        assert (s.measure is None) == (s.key is None)
        if s.cells:
            assert s.measure is not None


def test_numbers_that_round_to_zero_print_without_a_sign():
    from hil.fmt import num
    assert num(-0.0001) == "0.00" and num(-0.004) == "0.00" and num(-0.006) == "-0.01" and num(None) == "-"
    assert num(-0.04, "{:.1f}") == "0.0" and num(-12.0, "{:.0f}") == "-12"
