"""Typed TOML: load a TOML file into frozen dataclasses, with errors that name the file and the key.

Both the plant and the ECU read their parameters through this small library, the way two suppliers would share a
third-party package. A dataclass field may declare bounds in its metadata:

    mass_kg: float = field(metadata=bounds(gt=0))

Nested dataclasses map to TOML tables; `tuple[float, ...]` fields map to arrays.
"""
from __future__ import annotations

import dataclasses
import datetime
import json
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A parameter or scenario file is wrong: names the file, the key and what to do."""

    def __init__(self, file: str | Path, key: str, problem: str):
        self.file, self.key, self.problem = str(file), key, problem
        where = f"{self.file}: " + (f"key '{key}'" if key else "file")
        super().__init__(f"{where}: {problem}")


def bounds(gt: float | None = None, ge: float | None = None, lt: float | None = None,
           le: float | None = None, doc: str = "") -> dict:
    """Field metadata: numeric bounds checked on load, and a one-line meaning with its unit."""
    return {"gt": gt, "ge": ge, "lt": lt, "le": le, "doc": doc}


def resolve(name_or_path: str | Path, directory: Path, what: str, relative_to: Path | None = None) -> Path:
    """A bare name is a built-in file in `directory` (NAME.toml); anything with a suffix or a folder is a path,
    taken from `relative_to` if it is relative and that is given (the folder of the file that names it)."""
    p = Path(name_or_path)
    if relative_to is not None and not p.is_absolute() and (p.suffix == ".toml" or len(p.parts) > 1):
        p = relative_to / p
    if p.suffix == ".toml" or len(p.parts) > 1:
        if not p.exists():
            raise ConfigError(p, "", f"{what} file not found")
        return p
    candidate = directory / f"{name_or_path}.toml"
    if not candidate.exists():
        raise ConfigError(candidate, "", f"no built-in {what} '{name_or_path}'; known: "
                                         f"{', '.join(builtin_names(directory))}")
    return candidate


def builtin_names(directory: Path) -> list[str]:
    return sorted(q.stem for q in directory.glob("*.toml"))


def read_toml(path: str | Path) -> dict:
    path = Path(path)
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(path, "", "file not found") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(path, "", f"not valid TOML: {e}") from None


def load(cls: type[T], path: str | Path, overrides: dict | None = None) -> T:
    """Read `path` and build `cls` from it; `overrides` maps dotted keys to values (for command-line --set)."""
    data = read_toml(path)
    for dotted, value in (overrides or {}).items():
        set_dotted(data, dotted, value, path)
    return from_dict(cls, data, path)


def parse_sets(items: list[str] | None) -> dict:
    """`--set key=value` pairs of a command line; values are read as TOML literals (numbers, strings, booleans)."""
    out = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ConfigError("--set", item, "expected KEY=VALUE, for example steering.amplitude_deg=180")
        try:
            out[key.strip()] = tomllib.loads(f"v = {raw.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = raw.strip()
    return out


SET_GROUPS = ("vehicle", "ecu")       # --set KEY prefixes with their own target; any other key is the scenario's


@dataclasses.dataclass(frozen=True)
class Overrides:
    """Command-line overrides split by target, each with its prefix dropped."""
    scenario: dict = dataclasses.field(default_factory=dict)
    vehicle: dict = dataclasses.field(default_factory=dict)
    ecu: dict = dataclasses.field(default_factory=dict)


def split_sets(sets: dict | None, only: tuple[str, ...] | None = None) -> Overrides:
    """Parsed --set overrides by their first key: `vehicle.KEY` to the vehicle, `ecu.KEY` to the ECU's tuning,
    every other key to the scenario. The one place that routes them, for the plant's and the harness's commands.
    `only`: the targets a command takes (e.g. ("scenario", "vehicle")); a key for another is an error."""
    groups: dict[str, dict] = {g: {} for g in ("scenario", *SET_GROUPS)}
    for key, value in (sets or {}).items():
        head, dot, rest = key.partition(".")
        group = head if dot and rest and head in SET_GROUPS else "scenario"
        if only is not None and group not in only:
            raise ConfigError("--set", key, f"not taken here ({_keys_of(group)}); this command takes "
                                            + ", ".join(map(_keys_of, only)))
        groups[group][rest if group != "scenario" else key] = value
    return Overrides(**groups)


def _keys_of(group: str) -> str:
    return "scenario keys" if group == "scenario" else f"{group}.KEY"


def format_sets(sets: dict, prefix: str = "") -> list[str]:
    """KEY=VALUE items that `parse_sets` reads back to exactly these values (for a child process's command line);
    `prefix` goes before each key (`vehicle` gives vehicle.KEY)."""
    return [f"{prefix + '.' if prefix else ''}{key}={toml_literal(value)}" for key, value in sets.items()]


def toml_literal(value: Any) -> str:
    """`value` as a TOML literal: floats by repr (they read back bit for bit), strings quoted, arrays, tables."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)              # also inf, -inf and nan, as TOML spells them
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")    # TOML refuses a raw DEL
    if isinstance(value, (datetime.datetime, datetime.date, datetime.time)):
        return value.isoformat()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(map(toml_literal, value)) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {toml_literal(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML literal for {value!r}")


def set_dotted(data: dict, dotted: str, value: Any, file: str | Path) -> None:
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        nxt = node.setdefault(k, {})
        if not isinstance(nxt, dict):
            raise ConfigError(file, dotted, f"'{k}' is not a table, cannot set '{dotted}'")
        node = nxt
    node[keys[-1]] = value


def from_dict(cls: type[T], data: Any, file: str | Path, prefix: str = "") -> T:
    if not isinstance(data, dict):
        raise ConfigError(file, prefix, f"expected a table, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ConfigError(file, _join(prefix, unknown[0]),
                          f"unknown key; expected one of: {', '.join(sorted(names))}")
    kwargs = {}
    for f in dataclasses.fields(cls):
        key = _join(prefix, f.name)
        if f.name not in data:
            if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING:
                continue
            raise ConfigError(file, key, "missing key" + _doc_hint(f))
        value = _convert(hints[f.name], data[f.name], file, key)
        _check_bounds(f, value, file, key)
        kwargs[f.name] = value
    obj = cls(**kwargs)
    validate = getattr(obj, "validate", None)
    if validate is not None:
        try:
            validate()
        except ConfigError:
            raise
        except ValueError as e:  # validate() raises ValueError("key: problem") for cross-field checks
            k, _, msg = str(e).partition(": ")
            raise ConfigError(file, _join(prefix, k), msg or str(e)) from None
    return obj


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _doc_hint(f: dataclasses.Field) -> str:
    doc = f.metadata.get("doc") if f.metadata else ""
    return f" ({doc})" if doc else ""


def _convert(tp: Any, value: Any, file, key: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        return from_dict(tp, value, file, key)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(args[0], value, file, key)
    if origin is tuple:
        if not isinstance(value, list):
            raise ConfigError(file, key, f"expected an array, got {value!r}")
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, file, f"{key}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(file, key, f"expected an array of {len(args)} values, got {len(value)}")
        return tuple(_convert(a, v, file, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(file, key, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(file, key, f"expected a finite number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(file, key, f"expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(file, key, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(file, key, f"expected a string, got {value!r}")
        return value
    if typing.get_origin(tp) is typing.Literal:
        allowed = typing.get_args(tp)
        if value not in allowed:
            raise ConfigError(file, key, f"expected one of {', '.join(map(repr, allowed))}, got {value!r}")
        return value
    return value


def _check_bounds(f: dataclasses.Field, value: Any, file, key: str) -> None:
    md = f.metadata or {}
    values = value if isinstance(value, tuple) else (value,)
    for v in values:
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            continue
        for name, op, text in (("gt", lambda a, b: a > b, "greater than"), ("ge", lambda a, b: a >= b, "at least"),
                               ("lt", lambda a, b: a < b, "less than"), ("le", lambda a, b: a <= b, "at most")):
            limit = md.get(name)
            if limit is not None and not op(v, limit):
                raise ConfigError(file, key, f"must be {text} {limit}, got {v}" + _doc_hint(f))
