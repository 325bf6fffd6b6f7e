"""A node's frames packed in compiled code from one vector of its fields, by the tables of a
`dbc.vectorpack.VectorPlan` (which says what each step is the same as)."""
from __future__ import annotations

from common.jit import njit

from .vectorpack import (ALWAYS_SET, F_CONSTANT, F_HI, F_LO, F_OFFSET, F_SCALE, F_UNIT_K, F_ZERO, FROM_FIELD, I_BITS,
                         I_FIELD, I_MASK, I_RAW, I_SOURCE, I_START, I_UNIT, NO_BIT, QUALITY, RAW_DIV, RAW_ROUND,
                         UNIT_DIV, UNIT_MUL)


@njit(cache=True)
def pack_frames(q, invalid, any_invalid, due, counters, clamps, out, row0, ints, floats, data_ids, crc_table):
    """Frames of the messages `due` (plan indices) into out[j, :8] from the field vector q; `invalid[f]`: field f
    reported invalid (only read if `any_invalid`). Advances each message's alive counter; counts each clamped
    signal in `clamps` and returns how many were."""
    clamped = 0
    for j in range(due.size):
        m = due[j]
        x = 0
        for r in range(row0[m], row0[m + 1]):
            src = ints[r, I_SOURCE]
            if src == FROM_FIELD:
                v = q[ints[r, I_FIELD]]
                if ints[r, I_UNIT] == UNIT_MUL:
                    v = floats[r, F_UNIT_K] * v
                elif ints[r, I_UNIT] == UNIT_DIV:
                    v = v / floats[r, F_UNIT_K]
            elif src == QUALITY and any_invalid:
                acc = 0
                for b in range(ints.shape[1] - I_BITS):
                    f = ints[r, I_BITS + b]
                    if f == NO_BIT:
                        continue
                    if f == ALWAYS_SET or not invalid[f]:
                        acc += 1 << b
                v = float(acc)
            else:
                v = floats[r, F_CONSTANT]
            lo, hi = floats[r, F_LO], floats[r, F_HI]
            if not lo <= v <= hi:                       # saturated and counted, a NaN sent as the zero
                clamps[r] += 1
                clamped += 1
                if v != v:
                    v = floats[r, F_ZERO]
                elif v < lo:
                    v = lo
                else:
                    v = hi
            op = ints[r, I_RAW]
            if op == RAW_ROUND:
                raw = round(v)
            elif op == RAW_DIV:
                raw = round(v / floats[r, F_SCALE])
            else:
                raw = round((v - floats[r, F_OFFSET]) / floats[r, F_SCALE])
            x |= (raw & ints[r, I_MASK]) << ints[r, I_START]
        for b in range(8):
            out[j, b] = (x >> (8 * b)) & 0xFF
        # E2E P02 (dbc.e2e.protect): the counter in byte 1's low nibble, the CRC over bytes 1..7 and the data ID
        count = counters[m]
        counters[m] = (count + 1) & 0x0F
        out[j, 1] = (out[j, 1] & 0xF0) | count
        crc = 0xFF
        for b in range(1, 8):
            crc = crc_table[crc ^ out[j, b]]
        out[j, 0] = crc_table[crc ^ (data_ids[m, count] & 0xFF)] ^ 0xFF
    return clamped
