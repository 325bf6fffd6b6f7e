"""--set overrides: parsed as TOML literals, split by prefix in one place (typedtoml.split_sets), and written back
for a child process's command line so that it reads exactly the same values."""
from __future__ import annotations

import datetime
import math

import pytest

from typedtoml import ConfigError, Overrides, format_sets, parse_sets, split_sets, toml_literal


def test_split_by_prefix_drops_it():
    got = split_sets(parse_sets(["duration_s=2", "ecu.esp.k_yaw_nmps=1", "vehicle.body.mass_kg=1600",
                                 "steering.amplitude_deg=180.5"]))
    assert got == Overrides(scenario={"duration_s": 2, "steering.amplitude_deg": 180.5},
                            vehicle={"body.mass_kg": 1600}, ecu={"esp.k_yaw_nmps": 1})


def test_a_bare_prefix_or_a_longer_word_is_a_scenario_key():
    got = split_sets({"vehicle": 1, "ecu.": 2, "ecus.x": 3, "vehicles.y": 4})
    assert got == Overrides(scenario={"vehicle": 1, "ecu.": 2, "ecus.x": 3, "vehicles.y": 4})
    assert split_sets(None) == Overrides()


VALUES = {"i": 2, "f": 0.1, "tiny": 5e-324, "big": 1e300, "neg0": -0.0, "inf": math.inf, "ninf": -math.inf,
          "t": True, "s": "a \"quoted\" \\ tab\t é \x7f \x01", "word": "hello", "arr": [1, 2.5, "x"],
          "tab": {"a": 1, "b c": "d"}, "day": datetime.date(1979, 5, 27)}


def test_format_then_parse_gives_the_same_values():
    back = parse_sets(format_sets(VALUES))
    assert back == VALUES
    assert all(type(back[k]) is type(v) for k, v in VALUES.items())
    assert math.copysign(1.0, back["neg0"]) == -1.0
    assert math.isnan(parse_sets(format_sets({"n": math.nan}))["n"])


def test_floats_are_written_by_repr():
    assert format_sets({"steering.amplitude_deg": 200.0, "x": 1 / 3}, "vehicle") == [
        "vehicle.steering.amplitude_deg=200.0", f"vehicle.x={1 / 3!r}"]
    assert toml_literal("plain") == '"plain"'


def test_split_then_format_gives_each_process_its_items():
    o = split_sets(parse_sets(["duration_s=2", "ecu.esp.k_yaw_nmps=1", "vehicle.body.mass_kg=1600"]))
    assert format_sets(o.scenario) + format_sets(o.vehicle, "vehicle") == ["duration_s=2", "vehicle.body.mass_kg=1600"]
    assert format_sets(o.ecu) == ["esp.k_yaw_nmps=1"]


def test_a_set_without_a_value_is_refused():
    with pytest.raises(ConfigError, match="expected KEY=VALUE"):
        parse_sets(["foo"])


def test_a_command_may_take_only_some_targets():
    got = split_sets({"duration_s": 2, "vehicle.body.mass_kg": 1600}, only=("scenario", "vehicle"))
    assert got == Overrides(scenario={"duration_s": 2}, vehicle={"body.mass_kg": 1600})
    with pytest.raises(ConfigError, match=r"--set: key 'ecu.esp.k_yaw_nmps': not taken here \(ecu.KEY\);"
                                          r" this command takes scenario keys, vehicle.KEY"):
        split_sets({"ecu.esp.k_yaw_nmps": 1.0}, only=("scenario", "vehicle"))
