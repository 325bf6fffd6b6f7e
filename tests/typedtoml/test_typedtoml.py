"""typedtoml on its own dataclasses: TOML tables into nested frozen dataclasses, arrays into tuples, Literal,
Optional, bools kept apart from numbers, bounds, non-finite numbers, validate() re-keyed under its table, --set
parsing, dotted overrides and the name-or-path resolver. Every error must name the file and the key."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Optional

import pytest

from typedtoml import ConfigError, bounds, builtin_names, load, parse_sets, read_toml, resolve, set_dotted


@dataclass(frozen=True)
class Tyre:
    radius_m: float = field(metadata=bounds(gt=0, doc="unloaded radius, m"))
    loads_n: tuple[float, ...] = field(default=(), metadata=bounds(ge=0))


@dataclass(frozen=True)
class Axle:
    tyre: Tyre
    track_m: float = field(metadata=bounds(gt=0, lt=3))
    steered: bool = False

    def validate(self) -> None:
        if self.steered and self.track_m > 2.0:
            raise ValueError("track_m: a steered axle must be narrower than 2 m")


@dataclass(frozen=True)
class Car:
    name: str
    mass_kg: float = field(metadata=bounds(gt=0, doc="kerb mass, kg"))
    front: Axle
    rear: Axle
    gears: int = field(default=5, metadata=bounds(ge=1, le=10))
    drive: Literal["fwd", "rwd", "awd"] = "fwd"
    pair: tuple[float, int] = (0.0, 0)
    top_speed_kmh: Optional[float] = field(default=None, metadata=bounds(gt=0))
    note: str | None = None


GOOD = """\
name = "test car"
mass_kg = 1500
gears = 6
drive = "rwd"
pair = [1.5, 2]
top_speed_kmh = 240.0

[front]
track_m = 1.6
steered = true
[front.tyre]
radius_m = 0.33
loads_n = [3500, 7000.0]

[rear]
track_m = 1.62
[rear.tyre]
radius_m = 0.34
"""


def toml(tmp_path: Path, text: str, name: str = "car.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def edit(tmp_path: Path, old: str, new: str) -> Path:
    assert old in GOOD, old
    return toml(tmp_path, GOOD.replace(old, new, 1))


def error(path: Path, key: str, words: str, overrides: dict | None = None) -> ConfigError:
    """Loading `path` fails with one error naming the file, the key and the words of the problem."""
    with pytest.raises(ConfigError) as caught:
        load(Car, path, overrides)
    e = caught.value
    msg = str(e)
    assert (e.file, e.key) == (str(path), key), msg
    assert str(path) in msg and f"key '{key}'" in msg and words in msg, msg
    return e


# --- what loads ---------------------------------------------------------------------------------------------

def test_nested_tables_tuples_literal_optional_and_bool(tmp_path):
    car = load(Car, toml(tmp_path, GOOD))
    assert car == Car(name="test car", mass_kg=1500.0, gears=6, drive="rwd", pair=(1.5, 2), top_speed_kmh=240.0,
                      front=Axle(Tyre(0.33, (3500.0, 7000.0)), 1.6, True), rear=Axle(Tyre(0.34), 1.62))
    assert type(car.mass_kg) is float and type(car.gears) is int           # an integer in TOML, a float field
    assert all(type(v) is float for v in car.front.tyre.loads_n)
    assert type(car.pair[0]) is float and type(car.pair[1]) is int
    assert car.front.steered is True and car.rear.steered is False          # the default
    assert car.note is None


def test_defaults_fill_what_the_file_leaves_out(tmp_path):
    text = "\n".join(line for line in GOOD.splitlines()
                     if not line.startswith(("gears", "drive", "pair", "top_speed_kmh", "loads_n")))
    car = load(Car, toml(tmp_path, text))
    assert (car.gears, car.drive, car.pair, car.top_speed_kmh, car.front.tyre.loads_n) == (5, "fwd", (0.0, 0), None,
                                                                                          ())


def test_overrides_replace_nested_values(tmp_path):
    car = load(Car, toml(tmp_path, GOOD), {"front.tyre.radius_m": 0.31, "drive": "awd", "note": "from --set"})
    assert (car.front.tyre.radius_m, car.drive, car.note) == (0.31, "awd", "from --set")
    assert car.rear.tyre.radius_m == 0.34


# --- type errors --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("old, new, key, words", [
    ("mass_kg = 1500", "mass_kg = true", "mass_kg", "expected a number, got True"),
    ("mass_kg = 1500", 'mass_kg = "heavy"', "mass_kg", "expected a number, got 'heavy'"),
    ("steered = true", "steered = 1", "front.steered", "expected true or false, got 1"),
    ("gears = 6", "gears = 6.0", "gears", "expected an integer, got 6.0"),
    ("gears = 6", "gears = true", "gears", "expected an integer, got True"),
    ('name = "test car"', "name = 7", "name", "expected a string, got 7"),
    ('drive = "rwd"', 'drive = "4wd"', "drive", "expected one of 'fwd', 'rwd', 'awd', got '4wd'"),
    ("pair = [1.5, 2]", "pair = [1.5]", "pair", "expected an array of 2 values, got 1"),
    ("pair = [1.5, 2]", "pair = 1.5", "pair", "expected an array, got 1.5"),
    ("pair = [1.5, 2]", "pair = [1.5, 2.5]", "pair[1]", "expected an integer, got 2.5"),
    ("loads_n = [3500, 7000.0]", 'loads_n = [3500, "x"]', "front.tyre.loads_n[1]", "expected a number, got 'x'"),
    ("[rear.tyre]\nradius_m = 0.34", "tyre = 4", "rear.tyre", "expected a table, got int"),
])
def test_wrong_type_names_the_key(tmp_path, old, new, key, words):
    error(edit(tmp_path, old, new), key, words)


@pytest.mark.parametrize("literal", ["nan", "inf", "-inf", "+nan"])
def test_non_finite_numbers_are_refused(tmp_path, literal):
    error(edit(tmp_path, "mass_kg = 1500", f"mass_kg = {literal}"), "mass_kg", "expected a finite number")
    error(edit(tmp_path, "loads_n = [3500, 7000.0]", f"loads_n = [3500, {literal}]"), "front.tyre.loads_n[1]",
          "expected a finite number")


def test_unknown_key_lists_the_known_ones(tmp_path):
    e = error(edit(tmp_path, "radius_m = 0.33", "radius_m = 0.33\nradius = 0.33"), "front.tyre.radius",
              "unknown key")
    assert e.problem == "unknown key; expected one of: loads_n, radius_m"


def test_missing_key_gives_its_doc_hint(tmp_path):
    e = error(edit(tmp_path, "mass_kg = 1500\n", ""), "mass_kg", "missing key")
    assert e.problem == "missing key (kerb mass, kg)"
    e = error(edit(tmp_path, "radius_m = 0.34\n", ""), "rear.tyre.radius_m", "missing key")
    assert e.problem == "missing key (unloaded radius, m)"
    e = error(edit(tmp_path, "track_m = 1.62\n", ""), "rear.track_m", "missing key")
    assert e.problem == "missing key"                                        # no doc, no hint


def test_missing_table_is_a_missing_key(tmp_path):
    text = GOOD.split("[rear]")[0]
    error(toml(tmp_path, text), "rear", "missing key")


# --- bounds -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("old, new, key, problem", [
    ("mass_kg = 1500", "mass_kg = 0", "mass_kg", "must be greater than 0, got 0.0 (kerb mass, kg)"),
    ("mass_kg = 1500", "mass_kg = -1.5", "mass_kg", "must be greater than 0, got -1.5 (kerb mass, kg)"),
    ("loads_n = [3500, 7000.0]", "loads_n = [3500, -1]", "front.tyre.loads_n", "must be at least 0, got -1.0"),
    ("track_m = 1.6", "track_m = 3", "front.track_m", "must be less than 3, got 3.0"),
    ("gears = 6", "gears = 11", "gears", "must be at most 10, got 11"),
    ("gears = 6", "gears = 0", "gears", "must be at least 1, got 0"),
    ("top_speed_kmh = 240.0", "top_speed_kmh = -5.0", "top_speed_kmh", "must be greater than 0, got -5.0"),
])
def test_each_bound_fails_with_its_message(tmp_path, old, new, key, problem):
    assert error(edit(tmp_path, old, new), key, problem).problem == problem


@pytest.mark.parametrize("old, new", [
    ("mass_kg = 1500", "mass_kg = 1e-300"),             # gt: anything above
    ("loads_n = [3500, 7000.0]", "loads_n = [0, 0]"),   # ge: the limit itself
    ("track_m = 1.62", "track_m = 2.999"),              # lt (the rear axle: not steered)
    ("gears = 6", "gears = 10"),                        # le: the limit itself
    ("gears = 6", "gears = 1"),                         # ge
])
def test_values_on_the_allowed_side_of_a_bound_load(tmp_path, old, new):
    load(Car, edit(tmp_path, old, new))


# --- validate() ---------------------------------------------------------------------------------------------

def test_validate_error_is_keyed_under_the_nested_table(tmp_path):
    e = error(edit(tmp_path, "track_m = 1.6", "track_m = 2.5"), "front.track_m", "narrower than 2 m")
    assert e.problem == "a steered axle must be narrower than 2 m"


def test_validate_error_at_top_level_keeps_its_key(tmp_path):
    path = toml(tmp_path, "track_m = 2.5\nsteered = true\n[tyre]\nradius_m = 0.3\n", "axle.toml")
    with pytest.raises(ConfigError) as caught:
        load(Axle, path)
    assert (caught.value.file, caught.value.key) == (str(path), "track_m")
    assert f"{path}: key 'track_m': a steered axle must be narrower than 2 m" == str(caught.value)


# --- files --------------------------------------------------------------------------------------------------

def test_not_toml_and_missing_file_name_the_file(tmp_path):
    bad = toml(tmp_path, "name = \n")
    with pytest.raises(ConfigError) as caught:
        read_toml(bad)
    assert caught.value.file == str(bad) and "not valid TOML" in str(caught.value)
    with pytest.raises(ConfigError) as caught:
        read_toml(tmp_path / "absent.toml")
    assert str(caught.value) == f"{tmp_path / 'absent.toml'}: file: file not found"


# --- --set and dotted keys ----------------------------------------------------------------------------------

def test_parse_sets_reads_toml_literals_and_keeps_bare_strings():
    got = parse_sets(["a=1", "b = 2.5", "c=true", 'd="quoted"', "e=bare words", "f=[1, 2]", "g=-3e2", "h=nan",
                      "i=1=2"])
    assert got == {"a": 1, "b": 2.5, "c": True, "d": "quoted", "e": "bare words", "f": [1, 2], "g": -300.0,
                   "h": got["h"], "i": "1=2"}
    assert type(got["a"]) is int and got["c"] is True and math.isnan(got["h"])
    assert parse_sets(None) == {} and parse_sets([]) == {}


@pytest.mark.parametrize("item", ["steering.amplitude_deg", "=180", ""])
def test_parse_sets_without_key_or_equals_sign_is_an_error(item):
    with pytest.raises(ConfigError) as caught:
        parse_sets(["duration_s=2", item])
    e = caught.value
    assert (e.file, e.key) == ("--set", item)
    assert str(e) == f"--set: {'key ' + repr(item) if item else 'file'}: expected KEY=VALUE, for example " \
                     "steering.amplitude_deg=180"


def test_a_set_value_is_checked_like_the_file(tmp_path):
    path = toml(tmp_path, GOOD)
    error(path, "mass_kg", "expected a finite number", parse_sets(["mass_kg=nan"]))
    error(path, "front.tyre.radius_m", "expected a number, got 'big'", parse_sets(["front.tyre.radius_m=big"]))
    error(path, "rear.steered", "expected true or false, got 'yes'", parse_sets(["rear.steered=yes"]))


def test_set_dotted_builds_tables_and_refuses_to_descend_into_a_value(tmp_path):
    data = {"a": {"x": 1}}
    set_dotted(data, "a.b.c", 2, "f.toml")
    set_dotted(data, "top", 3, "f.toml")
    assert data == {"a": {"x": 1, "b": {"c": 2}}, "top": 3}
    with pytest.raises(ConfigError) as caught:
        set_dotted(data, "a.x.y", 4, "f.toml")
    e = caught.value
    assert (e.file, e.key) == ("f.toml", "a.x.y") and "'x' is not a table, cannot set 'a.x.y'" in str(e)
    path = toml(tmp_path, GOOD)
    error(path, "mass_kg.value", "'mass_kg' is not a table", {"mass_kg.value": 1.0})


# --- resolve ------------------------------------------------------------------------------------------------

@pytest.fixture
def builtins(tmp_path):
    d = tmp_path / "builtin"
    d.mkdir()
    for name in ("beta", "alpha"):
        (d / f"{name}.toml").write_text(f'name = "{name}"\n')
    return d


def test_resolve_a_builtin_name(builtins):
    assert resolve("alpha", builtins, "car") == builtins / "alpha.toml"
    assert builtin_names(builtins) == ["alpha", "beta"]


def test_resolve_paths_and_relative_to(builtins, tmp_path, monkeypatch):
    own = toml(tmp_path, GOOD, "own.toml")
    assert resolve(own, builtins, "car") == own                                     # absolute
    monkeypatch.chdir(tmp_path)
    assert resolve("own.toml", builtins, "car") == Path("own.toml")                # relative to the working folder
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "near.toml").write_text("")
    assert resolve("near.toml", builtins, "car", relative_to=sub) == sub / "near.toml"
    assert resolve("./near.toml", builtins, "car", relative_to=sub) == sub / "near.toml"
    assert resolve(Path("sub") / "near.toml", builtins, "car") == Path("sub/near.toml")
    assert resolve(own, builtins, "car", relative_to=sub) == own                    # absolute stays absolute
    assert resolve("alpha", builtins, "car", relative_to=sub) == builtins / "alpha.toml"   # a name stays a name


def test_resolve_a_missing_path_names_it(builtins, tmp_path):
    for given, where in (("gone.toml", tmp_path / "gone.toml"), ("folder/x.toml", tmp_path / "folder" / "x.toml")):
        with pytest.raises(ConfigError) as caught:
            resolve(given, builtins, "car", relative_to=tmp_path)
        assert str(caught.value) == f"{where}: file: car file not found"


def test_resolve_an_unknown_builtin_lists_the_known_ones(builtins):
    with pytest.raises(ConfigError) as caught:
        resolve("gamma", builtins, "car")
    assert caught.value.file == str(builtins / "gamma.toml")
    assert "no built-in car 'gamma'; known: alpha, beta" in str(caught.value)


def test_a_bare_name_is_a_builtin_even_when_the_working_folder_has_that_name(builtins, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "alpha").mkdir()                # e.g. `--out alpha` of an earlier run
    assert resolve("alpha", builtins, "car") == builtins / "alpha.toml"
