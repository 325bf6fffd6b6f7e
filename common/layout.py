"""Named slots of flat float64 vectors, declared once, in order: offsets, sizes and names derive from the
declarations, so nothing is numbered by hand.

    STATE = Layout("state")
    X = STATE.add("x", "m", "chassis CG position, world x")          # returns the offset
    ZK = STATE.add("susp_travel", "m", "knuckle travel", wheels=True) # four slots, fl fr rl rr

Compiled code reads the returned offsets as plain integer constants. A `Schema` groups several layouts (state,
inputs, outputs) and computed signals into one ordered declaration, so that what is recorded, in which order,
with which unit and under which display name, is said once.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from .units import DISPLAY, column_name, unit
from .wheels import N_WHEELS, WHEELS


@dataclass(frozen=True)
class View:
    """How a field shows in the recording: its entity path ('{w}' for the wheel), legend label and display
    scale and unit (default: from the SI unit, e.g. rad -> deg)."""
    path: str
    label: str
    scale: float | None = None
    unit: str | None = None

    def display(self, si: str) -> tuple[float, str]:
        scale, shown = DISPLAY.get(si, (1.0, si))
        return (self.scale if self.scale is not None else scale), (self.unit if self.unit is not None else shown)


@dataclass(frozen=True)
class Field:
    name: str
    unit: str                     # SI, as in common.units
    doc: str
    offset: int                   # first slot in its vector (-1: a computed signal with no slot)
    n: int                        # slots (4 for a per-wheel field)
    vector: str                   # the layout's name
    wheels: bool = False
    record: bool = False
    view: View | None = None
    signals: tuple[str, ...] = ()     # the DBC signals that carry it ("Message.Signal", '{W}' for FL, FR, ...)

    @property
    def slots(self) -> range:
        return range(self.offset, self.offset + self.n)

    def links(self) -> list[tuple[str, str]]:
        """(signal, slot name) for every signal that carries the field, per wheel for a per-wheel field."""
        if not self.wheels:
            return [(s, self.name) for s in self.signals]
        return [(s.format(W=w.upper()), f"{self.name}_{w}") for s in self.signals for w in WHEELS]

    def column(self, wheel: int | None = None) -> str:
        """The CSV column of the field (of one wheel of a per-wheel field): stem, wheel, unit suffix."""
        stem = self.name if wheel is None else f"{self.name}_{WHEELS[wheel]}"
        return column_name(stem, self.unit)


class Layout:
    def __init__(self, name: str, schema: "Schema | None" = None):
        self.name = name
        self.fields: list[Field] = []
        self._by_name: dict[str, Field] = {}
        self.size = 0
        self._schema = schema

    def add(self, name: str, si: str, doc: str = "", n: int = 1, wheels: bool = False, record: bool = False,
            view: View | None = None, signal: str | tuple[str, ...] = ()) -> int:
        """Declare the next field; returns its offset. `signal`: the DBC signal(s) that carry it."""
        if name in self._by_name:
            raise ValueError(f"{self.name}: field {name!r} declared twice")
        unit(si)                                   # an unknown unit is an error here, at import
        n = N_WHEELS if wheels else n
        f = Field(name, si, doc, self.size, n, self.name, wheels, record, view, _signals(signal))
        self.fields.append(f)
        self._by_name[name] = f
        self.size += n
        if self._schema is not None:
            self._schema._register(f)
        return f.offset

    def __getitem__(self, name: str) -> Field:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"{self.name} has no field {name!r}") from None

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    def slot_names(self) -> list[str]:
        """One name per slot ('omega_fl', ...)."""
        out = []
        for f in self.fields:
            out += [f"{f.name}_{WHEELS[i]}" for i in range(f.n)] if f.wheels else (
                [f.name] if f.n == 1 else [f"{f.name}_{i}" for i in range(f.n)])
        return out

    def columns(self) -> list[tuple[Field, int | None]]:
        """Every slot as (field, wheel index or None), in slot order: the layout as columns of a table."""
        out: list[tuple[Field, int | None]] = []
        for f in self.fields:
            if f.n > 1 and not f.wheels:
                raise ValueError(f"{self.name}.{f.name}: a {f.n}-slot field has no column per slot")
            out += [(f, i) for i in range(f.n)] if f.wheels else [(f, None)]
        return out

    def slot(self, name: str) -> int:
        """The index of a slot by its name ('yaw_rate', 'omega_fl')."""
        try:
            return self.slot_names().index(name)
        except ValueError:
            raise KeyError(f"{self.name} has no slot {name!r}") from None

    def slot_field(self, name: str) -> Field:
        """The field a slot belongs to."""
        i = self.slot(name)
        return next(f for f in self.fields if i in f.slots)


class Computed:
    """Signals with no slot of their own, computed from the vectors (kinematics, say): declared like fields, so
    that they take their place in the recorded order."""

    def __init__(self, name: str, schema: "Schema"):
        self.name = name
        self._schema = schema
        self.fields: list[Field] = []

    def add(self, name: str, si: str, doc: str = "", wheels: bool = False, record: bool = False,
            view: View | None = None) -> None:
        unit(si)
        f = Field(name, si, doc, -1, N_WHEELS if wheels else 1, self.name, wheels, record, view)
        self.fields.append(f)
        self._schema._register(f)


@dataclass
class Schema:
    """Several layouts and computed signals declared in one order."""
    name: str
    order: list[Field] = field(default_factory=list)

    def layout(self, name: str) -> Layout:
        return Layout(name, self)

    def computed(self, name: str) -> Computed:
        return Computed(name, self)

    def _register(self, f: Field) -> None:
        if any(g.name == f.name and g.vector == f.vector for g in self.order):
            raise ValueError(f"{self.name}: {f.vector}.{f.name} declared twice")
        self.order.append(f)

    def recorded(self) -> list[Field]:
        return [f for f in self.order if f.record]

    def recorded_columns(self) -> list[tuple[Field, int | None]]:
        """The recorded fields as columns: scalars in declaration order, then per-wheel fields wheel by wheel
        (all of wheel fl in declaration order, then fr, ...)."""
        rec = self.recorded()
        scalars = [(f, None) for f in rec if not f.wheels]
        wheeled = [(f, i) for i in range(N_WHEELS) for f in rec if f.wheels]
        return scalars + wheeled


def _signals(signal: str | tuple[str, ...]) -> tuple[str, ...]:
    return (signal,) if isinstance(signal, str) else tuple(signal)


def value(si: str, doc: str = "", view: View | None = None, default=0.0, wheels: bool = False,
          signal: str | tuple[str, ...] = ()):
    """A dataclass field that is a quantity: its SI unit, meaning, view and the DBC signal(s) that carry it, in
    the metadata (see `fields_of`). A per-wheel field holds a tuple of four."""
    unit(si)
    meta = {"unit": si, "doc": doc, "view": view, "wheels": wheels, "signals": _signals(signal)}
    if wheels:
        return dataclasses.field(default=(default,) * N_WHEELS, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def fields_of(cls) -> list[Field]:
    """The quantities a dataclass declares with `value`, as Fields in declaration order (no slots)."""
    out = []
    for f in dataclasses.fields(cls):
        if "unit" not in f.metadata:
            continue
        m = f.metadata
        out.append(Field(f.name, m["unit"], m["doc"], -1, N_WHEELS if m["wheels"] else 1, cls.__name__,
                         m["wheels"], True, m["view"], m["signals"]))
    return out


def columns_of(cls) -> list[tuple[Field, int | None]]:
    """A dataclass's quantities as table columns (per-wheel ones wheel by wheel)."""
    return [(f, i) for f in fields_of(cls) for i in (range(f.n) if f.wheels else (None,))]
