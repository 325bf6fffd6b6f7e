"""What a node's own values are on the wire: one table per node maps DBC signals to the node's fields.

A node declares its links (`Link("ESC_Dynamics.YawRate", "yaw_rate", "rad/s")`: the signal, the node's field and
that field's SI unit, taken from the node's schema); `Wire` checks them against the DBC when it is built (the
message and signal exist, the node sends or receives the message, the DBC's unit converts to the field's SI
unit) and then converts in both directions with the unit's own conversions (common.units). Two kinds of signal
need no field of the node:

- a quality signal (`..._Qf`) whose value table names `AllValid`: its `QualityBits` attribute names, bit by bit,
  the signals it vouches for; a sender sets a signal's bit unless its field is invalid, a receiver reads which
  fields are invalid from the bits;
- the E2E signals (CRC, counter), which the codec fills and checks.

The names of the time frame and of the echoed frame are declared here once, for every node.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from common.units import unit

from .codec import load_database

TIME_FRAME = "PLANT_SimTime"          # the plant's clock, last of each cycle's sensor frames
ECHOED_FRAME = "ESC_Dynamics"         # the sensor frame whose alive counter the commands echo (end-to-end latency)
ALL_VALID = "AllValid"                # the value-table name of a quality signal's all-valid value


@dataclass(frozen=True)
class Link:
    signal: str                       # "Message.Signal"
    field: str                        # the node's field
    si: str                           # the field's SI unit

    @property
    def message(self) -> str:
        return self.signal.partition(".")[0]

    @property
    def name(self) -> str:
        return self.signal.partition(".")[2]


class WireError(ValueError):
    """A wire table that does not fit the DBC."""


@dataclass(frozen=True)
class _Conv:
    signal: str
    field: str
    to_si: object
    from_si: object
    unit: object                      # common.units.Unit of the DBC signal (its factors, for compiled packing)


class Wire:
    def __init__(self, node: str, links: Iterable[Link], db=None):
        self.node = node
        self.db = db = db or load_database()
        self._links: dict[str, list[_Conv]] = {}
        self.valid_values: dict[str, dict[str, int]] = {}     # message -> quality signal -> all-valid value
        for link in links:
            self._add(link)
        self.bits: dict[str, dict[str, list[str | None]]] = {}     # message -> Qf signal -> field of each bit
        for name in self._links:
            m = db.get_message_by_name(name)
            self.valid_values[name] = quality_signals(m)
            by_signal = {c.signal: c.field for c in self._links[name]}
            self.bits[name] = {qf: [by_signal.get(sig) for sig in signals] for qf, signals in quality_bits(m).items()}

    def _add(self, link: Link) -> None:
        try:
            message = self.db.get_message_by_name(link.message)
            signal = message.get_signal_by_name(link.name)
        except KeyError:
            raise WireError(f"{self.node} wire: no signal {link.signal} in the DBC") from None
        if self.node not in message.senders and self.node not in message.receivers:
            raise WireError(f"{self.node} wire: {link.message} is neither sent nor received by {self.node}")
        dbc_unit = signal.unit or ""
        try:
            u = unit(dbc_unit)
        except ValueError as e:
            raise WireError(f"{self.node} wire: {link.signal}: {e}") from None
        if u.si != unit(link.si).si:
            raise WireError(f"{self.node} wire: {link.signal} is in {dbc_unit!r} in the DBC, which does not"
                            f" convert to {link.field}'s {link.si!r}")
        self._links.setdefault(link.message, []).append(_Conv(link.name, link.field, u.to_si, u.from_si, u))

    def messages(self) -> list[str]:
        return list(self._links)

    def fields(self, message: str) -> list[str]:
        return [c.field for c in self._links[message]]

    def links(self, message: str) -> list[_Conv]:
        """The message's linked signals, each with its field and conversions."""
        return list(self._links[message])

    def signals(self, message: str) -> list[str]:
        """The linked signals of a message (none if the node has no table for it)."""
        return [c.signal for c in self._links.get(message, [])]

    def encode(self, message: str, values: Mapping[str, float]) -> dict[str, float]:
        """DBC values of `message` from the node's SI values (every linked field must be given), its quality
        signals set to all-valid."""
        return self.encode_with(message, values, frozenset())

    def encode_with(self, message: str, values: Mapping[str, float], invalid: frozenset) -> dict[str, float]:
        """As `encode`, with the quality bits of the fields in `invalid` cleared."""
        out = dict(self.valid_values[message])
        for c in self._links[message]:
            out[c.signal] = c.from_si(values[c.field])
        if invalid:
            for qf, bits in self.bits[message].items():
                out[qf] = sum(1 << k for k, f in enumerate(bits) if f not in invalid)
        return out

    def invalid(self, message: str, dbc_values: Mapping[str, float]) -> set[str]:
        """The fields a decoded frame's quality bits say are invalid (a field of no bit is never)."""
        out = set()
        for qf, bits in self.bits[message].items():
            raw = int(dbc_values[qf])
            out.update(f for k, f in enumerate(bits) if f is not None and not raw >> k & 1)
        return out

    def decode(self, message: str, dbc_values: Mapping[str, float]) -> dict[str, float]:
        """The node's SI values from a decoded frame of `message`."""
        return {c.field: c.to_si(dbc_values[c.signal]) for c in self._links[message]}

    def all_valid(self, message: str, dbc_values: Mapping[str, float]) -> bool:
        """Whether every quality signal of a decoded frame says all valid."""
        return all(dbc_values[s] == v for s, v in self.valid_values[message].items())


def quality_signals(message) -> dict[str, int]:
    """The message's quality signals and their all-valid values (from the DBC's value tables)."""
    out = {}
    for s in message.signals:
        for value, name in (s.choices or {}).items():
            if str(name) == ALL_VALID:
                out[s.name] = int(value)
    return out


def quality_bits(message) -> dict[str, list[str]]:
    """Each quality signal's `QualityBits`: the signal each bit vouches for, bit 0 first."""
    out = {}
    for s in message.signals:
        attr = s.dbc.attributes.get("QualityBits") if s.dbc else None
        if attr is not None and attr.value:
            out[s.name] = [x.strip() for x in str(attr.value).split(",")]
    return out


def value_table(message: str, signal: str, db=None) -> dict[int, str]:
    """A signal's value table, value -> name."""
    s = (db or load_database()).get_message_by_name(message).get_signal_by_name(signal)
    return {int(k): str(v) for k, v in (s.choices or {}).items()}
