"""Sensor faults a scenario injects (`[[sensor_faults]]`): what the sensor cluster sends instead of its reading.

Each fault names a slot of the sensor reading (`layout.SENSORS`: wheel_speed_fl .. rr, yaw_rate, lat_accel,
long_accel, handwheel, handwheel_rate, master_pressure) and acts from `start_s` until `end_s` (for ever without):

| kind | the reading sent |
|---|---|
| `offset` | the reading plus `value` (in `unit`) |
| `drift` | the reading plus `value` (in `unit`) per second since `start_s` |
| `stuck` | the reading the sensor had at `start_s` (the first one taken from then on), held |
| `dropout` | 0, and the sensor says its value is invalid: the signal's quality bit is cleared on the wire |

The truth is untouched; only the readings the plant sends (and records as sent) change. The brake switch is a
sensor of its own (it follows the master cylinder's true pressure) and takes no faults. A dropout needs the
signal to have a quality bit (the DBC's `QualityBits`); `handwheel_rate` has none.
Numba-free: scenarios load it.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

from common.units import unit

from . import layout as L

KINDS = ("offset", "stuck", "drift", "dropout")
NEEDS_VALUE = ("offset", "drift")
FAULT_SLOTS = tuple(s for s in L.SENSORS.slot_names() if L.SENSORS.slot_field(s).offset != L.S_BRAKE_SWITCH)
SLOT_INDEX = {s: L.SENSORS.slot(s) for s in FAULT_SLOTS}


def slot_unit(slot: str) -> str:
    """The SI unit of a sensor slot."""
    return L.SENSORS.slot_field(slot).unit


def slot_signal(slot: str) -> str:
    """The DBC signal ("Message.Signal") that carries a sensor slot."""
    return next(signal for signal, name in L.SENSORS.slot_field(slot).links() if name == slot)


@lru_cache(maxsize=None)
def with_quality_bit() -> frozenset[str]:
    """The sensor slots whose signal has a quality bit in the DBC (so the sensor can say it is invalid)."""
    from dbc.codec import load_database
    from dbc.wire import quality_bits
    db = load_database()
    out = set()
    for slot in FAULT_SLOTS:
        message, _, signal = slot_signal(slot).partition(".")
        if any(signal in bits for bits in quality_bits(db.get_message_by_name(message)).values()):
            out.add(slot)
    return frozenset(out)


def check(fault) -> None:
    """A scenario's fault is one the cluster can inject: ValueError("key: problem") if not."""
    if fault.signal not in FAULT_SLOTS:
        raise ValueError(f"signal: no sensor {fault.signal!r}; known: {', '.join(FAULT_SLOTS)}")
    si = slot_unit(fault.signal)
    if fault.kind in NEEDS_VALUE:
        if not fault.unit:
            raise ValueError(f"unit: an '{fault.kind}' fault needs the unit of its value ({fault.signal} is in {si})")
        try:
            given = unit(fault.unit)
        except ValueError as e:
            raise ValueError(f"unit: {e}") from None
        if given.si != unit(si).si:
            raise ValueError(f"unit: {fault.unit!r} does not convert to {fault.signal}'s unit {si!r}")
    else:
        if fault.value != 0.0:
            raise ValueError(f"value: a '{fault.kind}' fault takes no value")
        if fault.unit:
            raise ValueError(f"unit: a '{fault.kind}' fault takes no unit")
    if fault.kind == "dropout" and fault.signal not in with_quality_bit():
        raise ValueError(f"kind: {fault.signal} ({slot_signal(fault.signal)}) has no quality bit in the DBC, so it"
                         " cannot report a dropout")
    if fault.end_s is not None and fault.end_s <= fault.start_s:
        raise ValueError(f"end_s: must be after start_s ({fault.start_s:g} s), got {fault.end_s:g}")


class SensorFaults:
    """The faults of a scenario, applied to the readings in the order they are taken (a stuck sensor holds the
    first reading from its start on)."""

    def __init__(self, faults: Sequence = ()):
        self.faults = tuple(faults)
        self._index = [SLOT_INDEX[f.signal] for f in self.faults]
        self._si = [unit(f.unit).to_si(f.value) if f.kind in NEEDS_VALUE else 0.0 for f in self.faults]
        self._held: list[float | None] = [None] * len(self.faults)

    def __bool__(self) -> bool:
        return bool(self.faults)

    @staticmethod
    def active(fault, t: float) -> bool:
        end = math.inf if fault.end_s is None else fault.end_s
        return fault.start_s <= t < end

    def apply(self, reading, t: float) -> None:
        """The reading taken at t as the faulty sensors send it (in place)."""
        for k, f in enumerate(self.faults):
            if not self.active(f, t):
                continue
            i = self._index[k]
            if f.kind == "offset":
                reading[i] += self._si[k]
            elif f.kind == "drift":
                reading[i] += self._si[k] * (t - f.start_s)
            elif f.kind == "stuck":
                if self._held[k] is None:
                    self._held[k] = float(reading[i])
                reading[i] = self._held[k]
            else:                                   # dropout
                reading[i] = 0.0

    def invalid(self, t: float) -> frozenset[str]:
        """The slots whose sensors say at t that their values are invalid."""
        return frozenset(f.signal for f in self.faults if f.kind == "dropout" and self.active(f, t))
