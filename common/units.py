"""Units: SI inside the code; degrees, km/h and bar only at the edges (files, the DBC, plots).

Each unit an edge uses is declared once with its SI unit and the two conversions. `column_suffix` gives the short
form CSV column names carry (`_mps`, `_radps`, ...).
"""
from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

G = 9.81                     # m/s^2, gravity for the plant, the ECU's bounds and the reports alike
KMH_PER_MPS = 3.6            # km/h in one m/s
PA_PER_BAR = 1e5             # Pa in one bar


def kmh_to_mps(v: float) -> float:
    return v / KMH_PER_MPS


def mps_to_kmh(v: float) -> float:
    return v * KMH_PER_MPS


def bar_to_pa(v: float) -> float:
    return v * PA_PER_BAR


def pa_to_bar(v: float) -> float:
    return v / PA_PER_BAR


def _same(v: float) -> float:
    return v


@dataclass(frozen=True)
class Factor:
    """A conversion that is one multiplication (v * k) or one division (v / k): what compiled code (a frame
    packer) needs to do the same float operation as `function`."""
    k: float = 1.0
    divide: bool = False

    @property
    def identity(self) -> bool:
        return self.k == 1.0

    def function(self) -> Callable[[float], float]:
        if self.identity:
            return _same
        if self.divide:
            return partial(_divided, k=self.k)
        return partial(operator.mul, self.k)        # k * v: the same IEEE product as v * k


def _divided(v: float, k: float) -> float:
    return v / k


@dataclass(frozen=True)
class Unit:
    name: str                            # as written at an edge (a DBC signal's unit, a file key's unit)
    si: str                              # the SI unit inside the code
    to_si_factor: Factor = Factor()
    from_si_factor: Factor = Factor()
    to_si: Callable[[float], float] = field(init=False, repr=False, compare=False)
    from_si: Callable[[float], float] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "to_si", self.to_si_factor.function())
        object.__setattr__(self, "from_si", self.from_si_factor.function())


_SI = ("m", "s", "kg", "rad", "rad/s", "rad/s^2", "m/s", "m/s^2", "N", "N m", "Pa", "Pa/s", "kg m^2", "kg/m", "N/m",
       "N s/m", "N/rad", "rad/N", "rad/m", "N m/Pa", "1/s", "Hz", "-")
# degrees as math.radians and math.degrees compute them (x * (pi / 180), x * (180 / pi))
_DEG = (Factor(math.pi / 180.0), Factor(180.0 / math.pi))
UNITS: dict[str, Unit] = {u: Unit(u, u) for u in _SI}
UNITS.update({
    "km/h": Unit("km/h", "m/s", Factor(KMH_PER_MPS, divide=True), Factor(KMH_PER_MPS)),
    "deg": Unit("deg", "rad", *_DEG),
    "deg/s": Unit("deg/s", "rad/s", *_DEG),
    "bar": Unit("bar", "Pa", Factor(PA_PER_BAR), Factor(PA_PER_BAR, divide=True)),
    "N.m": Unit("N.m", "N m"),                      # the DBC's spelling
    "": Unit("", "-"),                              # a dimensionless DBC signal (flags, counters)
})

# display scale (SI value times this) and label of each SI unit's display unit
DISPLAY: dict[str, tuple[float, str]] = {"rad": (math.degrees(1.0), "deg"), "rad/s": (math.degrees(1.0), "deg/s"),
                                         "rad/s^2": (math.degrees(1.0), "deg/s2"), "m/s": (KMH_PER_MPS, "km/h"),
                                         "Pa": (1.0 / PA_PER_BAR, "bar"), "m/s^2": (1.0, "m/s2")}

_SUFFIX = {"m": "m", "s": "s", "kg": "kg", "rad": "rad", "rad/s": "radps", "rad/s^2": "radps2", "m/s": "mps",
           "m/s^2": "mps2", "N": "n", "N m": "nm", "Pa": "pa", "-": ""}


def unit(name: str) -> Unit:
    try:
        return UNITS[name]
    except KeyError:
        raise ValueError(f"unknown unit {name!r}; known: {', '.join(sorted(u for u in UNITS if u))}") from None


def column_suffix(si: str) -> str:
    """'m/s' -> 'mps': the suffix of a CSV column in this SI unit ('' for dimensionless)."""
    return _SUFFIX[unit(si).si]


def column_name(stem: str, si: str) -> str:
    suffix = column_suffix(si)
    return f"{stem}_{suffix}" if suffix else stem
