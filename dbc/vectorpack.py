"""A node's periodic frames as arrays that compiled code packs from one float vector of the node's fields: per
payload signal where its value comes from (a field, a constant, a quality signal's bits), its unit factor, its
limits, its raw scaling and its bits; per message its E2E data IDs.

The packing these arrays describe is exactly `Packer.encode(name, wire.encode_with(name, values, invalid))`: the
same float operations in the same order (the unit's one multiplication or division, cantools' raw scaling with
half-to-even rounding), the same saturation (a value outside the signal's range is clamped and counted, a NaN
sent as the signal's zero) and the same E2E P02 counter and CRC. `plan_for` builds it only where that holds: a
message the generated codec leaves to cantools, or a unit conversion that is not one factor, gets None and keeps
the Python path (tests/dbc/test_compiled.py checks the compiled packing against it and cantools).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from cantools.database.conversion import IdentityConversion, LinearConversion

from .codec import Packer
from .e2e import _TABLE
from .fastcodec import _conversion, supported
from .wire import Wire

FROM_FIELD, CONSTANT, QUALITY = 0, 1, 2           # where a signal's value comes from
NO_BIT, ALWAYS_SET = -2, -1                       # a quality bit's field: none (padding), or a signal not linked
UNIT_NONE, UNIT_MUL, UNIT_DIV = 0, 1, 2
RAW_ROUND, RAW_DIV, RAW_OFFSET_DIV = 0, 1, 2       # round(v), round(v / scale), round((v - offset) / scale)
CRC_TABLE = np.array(_TABLE, dtype=np.int64)
# the columns of the two tables the compiled packer takes (`VectorPlan.tables`): few arguments, as a compiled
# function's dispatch checks each one
I_SOURCE, I_FIELD, I_UNIT, I_RAW, I_START, I_MASK, I_BITS = range(7)        # ints; the bits fill the rest
F_CONSTANT, F_UNIT_K, F_LO, F_HI, F_ZERO, F_SCALE, F_OFFSET = range(7)       # floats


@dataclass(frozen=True)
class VectorPlan:
    names: tuple[str, ...]             # the messages, by index
    frame_ids: tuple[int, ...]
    signals: tuple[str, ...]           # "Message.Signal" of each row, for the clamp counts
    row0: np.ndarray                   # message m's rows: row0[m]:row0[m + 1]
    ints: np.ndarray                   # per row its I_* columns, then its field per quality bit (ALWAYS_SET, NO_BIT)
    floats: np.ndarray                 # per row its F_* columns
    data_ids: np.ndarray               # (messages, 16)

    def tables(self) -> tuple[np.ndarray, ...]:
        """What the compiled packer takes, after its state: row0, the int and float tables, the data IDs and the
        CRC table."""
        return self.row0, self.ints, self.floats, self.data_ids, CRC_TABLE


def _unit_op(factor) -> tuple[int, float]:
    if factor.identity:
        return UNIT_NONE, 1.0
    return (UNIT_DIV if factor.divide else UNIT_MUL), factor.k


def _raw_op(signal) -> tuple[int, float, float] | None:
    conv = _conversion(signal)
    if isinstance(conv, IdentityConversion):
        return RAW_ROUND, 1.0, 0.0
    if type(conv) is LinearConversion:           # LinearIntegerConversion's exact integer path stays in Python
        return (RAW_DIV if conv.offset == 0 else RAW_OFFSET_DIV), float(conv.scale), float(conv.offset)
    return None


def plan_for(packer: Packer, wire: Wire, messages: list[str], fields: list[str]) -> VectorPlan | None:
    """The plan of `messages` (sent by the packer's node, linked in `wire`) from a vector laid out as `fields`;
    None if any of them cannot be packed this way."""
    index = {f: i for i, f in enumerate(fields)}
    signals, ints, floats = [], [], []
    row0, ids, frame_ids = [0], [], []
    for name in messages:
        spec = packer._specs[name]
        m = spec.message
        if not supported(m) or m.length != 8:
            return None
        links = {c.signal: c for c in wire.links(name)}
        quality_bits, valid = wire.bits[name], wire.valid_values[name]
        for s in m.signals:
            if s.name in (spec.crc_signal, spec.counter_signal):
                continue
            raw = _raw_op(s)
            if raw is None or s.length > 62:           # the kernel's raw values and masks are int64
                return None
            bits = [NO_BIT] * 64
            if s.name in links:
                c = links[s.name]
                if c.field not in index:
                    return None
                src, fld, const, (uop, uk) = FROM_FIELD, index[c.field], 0.0, _unit_op(c.unit.from_si_factor)
            elif s.name in quality_bits:
                src, fld, const, uop, uk = QUALITY, -1, float(valid[s.name]), UNIT_NONE, 1.0
                for k, f in enumerate(quality_bits[s.name]):
                    bits[k] = ALWAYS_SET if f is None or f not in index else index[f]
            else:                                  # an all-valid value, or a payload signal nobody links: its zero
                src, fld, uop, uk = CONSTANT, -1, UNIT_NONE, 1.0
                const = float(valid.get(s.name, spec.zero[s.name]))
            op, scale, offset = raw
            lo, hi = spec.limits[s.name]
            signals.append(f"{name}.{s.name}")
            ints.append([src, fld, uop, op, s.start, (1 << s.length) - 1, *bits])        # the I_* order
            floats.append([const, uk, lo, hi, spec.zero[s.name], scale, offset])       # the F_* order
        row0.append(len(signals))
        ids.append(spec.data_ids)
        frame_ids.append(spec.frame_id)
    return VectorPlan(tuple(messages), tuple(frame_ids), tuple(signals), np.array(row0, dtype=np.int64),
                      np.array(ints, dtype=np.int64).reshape(len(signals), I_BITS + 64),
                      np.array(floats, dtype=np.float64).reshape(len(signals), F_OFFSET + 1),
                      np.array(ids, dtype=np.int64).reshape(len(messages), 16))
