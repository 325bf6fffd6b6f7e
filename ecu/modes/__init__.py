"""The ECU's modes, a registry: each mode is a class (modes.base.Mode) picked by name. The names and their numbers
on the wire come from the DBC's `ECU_Status.EcuMode` value table and are checked against the classes here when
this package is imported, so a mode the DBC does not know, or cannot carry in the signal's range, is an error at
once instead of a wrong number on the bus.

Adding a mode: a class in a module of this package, listed in CLASSES; its entry in the DBC's value table; its
tuning section, if it has one (ecu/calibration.py, ecu/tuning/default.toml).
"""
from __future__ import annotations

from dbc.codec import signal_limits
from dbc.wire import value_table

from .allocation import Allocation
from .base import Demand, Mode, Situation
from .integrated import Integrated
from .standalone import AfsAlone, EspAlone, NoControl, Parallel

__all__ = ["MODES", "Demand", "Mode", "Situation", "mode_class", "mode_index"]

CLASSES: tuple[type[Mode], ...] = (NoControl, AfsAlone, EspAlone, Parallel, Integrated, Allocation)
STATUS_SIGNAL = ("ECU_Status", "EcuMode")


def check_against_dbc(classes=CLASSES, db=None) -> dict[str, int]:
    """Each mode's number from the DBC's value table; an error unless the table names exactly these modes and
    the signal's range carries every number."""
    table = value_table(*STATUS_SIGNAL, db=db)
    index = {name: value for value, name in table.items()}
    names = {cls.name for cls in classes}
    where = "dbc/chassis.dbc: " + ".".join(STATUS_SIGNAL)
    if set(index) != names:
        raise ImportError(f"{where}: its value table names {sorted(index)}, the ECU's modes are {sorted(names)}")
    lo, hi = signal_limits(*STATUS_SIGNAL, db=db)
    outside = sorted(n for n, v in index.items() if not lo <= v <= hi)
    if outside:
        raise ImportError(f"{where}: the range [{lo:g}|{hi:g}] cannot carry mode(s) {', '.join(outside)}")
    return index


INDEX = check_against_dbc()
MODES = tuple(sorted(INDEX, key=INDEX.get))          # in the DBC's order
_BY_NAME = {cls.name: cls for cls in CLASSES}


def mode_class(name: str) -> type[Mode]:
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"mode: '{name}' is not one of {', '.join(MODES)}") from None


def mode_index(name: str) -> int:
    """The mode's number on the wire."""
    return INDEX[name]
