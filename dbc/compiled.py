"""A node's periodic frames packed in compiled code (dbc.frame_kernel, from dbc.vectorpack's plan) from one vector
of its fields, on its Packer's own alive counters and clamp counts: the same bytes as
`Packer.encode(name, wire.encode_with(name, values, invalid))` (tests/dbc/test_compiled.py)."""
from __future__ import annotations

import numpy as np

from .codec import Packer
from .frame_kernel import pack_frames
from .vectorpack import plan_for
from .wire import Wire


class CompiledFrames:
    def __init__(self, packer: Packer, plan, fields: tuple[str, ...]):
        self.packer, self.plan, self.tables = packer, plan, plan.tables()
        self.fields = fields
        self.field_set = frozenset(fields)
        self.index = {name: i for i, name in enumerate(plan.names)}
        self.invalid = np.zeros(len(fields), dtype=np.bool_)
        self.counters = np.zeros(len(plan.names), dtype=np.int64)
        self.clamps = np.zeros(len(plan.signals), dtype=np.int64)
        self.out = np.zeros((len(plan.names), 8), dtype=np.uint8)
        self._due: dict[tuple[str, ...], np.ndarray] = {}
        self._warm()

    def _warm(self) -> None:
        """Compile (or load) the kernel now, on scratch state, rather than in a loop's first cycle."""
        n = len(self.plan.names)
        pack_frames(np.zeros(len(self.fields)), self.invalid.copy(), False, np.arange(n, dtype=np.int64),
                    np.zeros(n, dtype=np.int64), self.clamps.copy(), self.out.copy(), *self.tables)

    @classmethod
    def of(cls, packer: Packer, wire: Wire, names: list[str], fields: tuple[str, ...]) -> "CompiledFrames | None":
        """The compiled frames of `names` from vectors laid out as `fields`; None where a message cannot be packed
        this way (it keeps the codec's Python path)."""
        plan = plan_for(packer, wire, names, list(fields))
        return None if plan is None else cls(packer, plan, fields)

    def handles(self, names, invalid: frozenset) -> bool:
        return invalid <= self.field_set and all(n in self.index for n in names)

    def frames(self, names: list[str], q: np.ndarray, invalid: frozenset = frozenset()) -> list[tuple[int, bytes]]:
        """(frame ID, data) of `names`, in that order, from the field vector q (float64, laid out as `fields`),
        the quality bits of the fields in `invalid` cleared."""
        if not names:
            return []
        key = tuple(names)
        due = self._due.get(key)
        if due is None:
            due = self._due[key] = np.array([self.index[name] for name in names], dtype=np.int64)
        if invalid:
            self.invalid[:] = False
            for f in invalid:
                self.invalid[self.fields.index(f)] = True
        counters, mine, index = self.packer._counters, self.counters, self.index
        for name in names:
            mine[index[name]] = counters[name]
        if pack_frames(q, self.invalid, bool(invalid), due, mine, self.clamps, self.out, *self.tables):
            self._count_clamps()
        for name in names:
            counters[name] = int(mine[index[name]])
        data, ids = self.out.tobytes(), self.plan.frame_ids
        return [(ids[m], data[8 * j:8 * j + 8]) for j, m in enumerate(due.tolist())]

    def _count_clamps(self) -> None:
        clamped = self.packer.clamped
        for r in np.flatnonzero(self.clamps):
            key = self.plan.signals[r]
            clamped[key] = clamped.get(key, 0) + int(self.clamps[r])
        self.clamps[:] = 0
