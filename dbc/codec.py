"""DBC-driven frame codec shared by the plant, the ECU and the HIL supervisor.

Values cross this boundary in DBC units (km/h, deg, bar, ...). Time is
always passed in by the caller, so the same code runs in real time and in
lock-step simulation. The parser never raises on what arrives from the bus:
every rejected frame is counted instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import cantools

from .e2e import (
    MAX_DELTA_COUNTER,
    P02Status,
    check,
    classify_delta,
    delta_counter,
    parse_data_id_list,
    protect,
)
from .fastcodec import MessageCodec, codec_for

DBC_PATH = Path(__file__).with_name("chassis.dbc")
DEFAULT_TIMEOUT_CYCLES = 10  # used only if the DBC lacks E2ETimeoutCycles
# Slack on the timeout so that exactly N cycles stays valid despite float time.
TIME_EPS_S = 1e-9

MESSAGE_COUNTERS = (
    "received", "accepted", "crc_errors", "counter_jumps", "frames_lost",
    "repeated", "wrong_sequence", "wrong_length", "timeouts", "out_of_range",
)
BUS_COUNTERS = ("unknown_id", "not_for_node", "malformed")


@lru_cache(maxsize=None)
def _load(path: str) -> cantools.database.can.Database:
    return cantools.database.load_file(path, strict=True)


def load_database(path: str | Path | None = None) -> cantools.database.can.Database:
    """The cached cantools database (default: chassis.dbc next to this module)."""
    return _load(str(Path(path or DBC_PATH).resolve()))


def _db(db):
    return load_database() if db is None else db


def received(node: str, db=None) -> list:
    """Messages the DBC lists `node` as a receiver of and not as their sender."""
    return [m for m in _db(db).messages if node in m.receivers and node not in m.senders]


def frame_id(name: str, db=None) -> int:
    return _db(db).get_message_by_name(name).frame_id


def cycle_time_s(name: str, db=None) -> float:
    return _db(db).get_message_by_name(name).cycle_time / 1000.0


def timeout_cycles_default(db=None) -> int:
    attr = _db(db).dbc.attributes.get("E2ETimeoutCycles")
    return int(attr.value) if attr is not None else DEFAULT_TIMEOUT_CYCLES


@dataclass(frozen=True, slots=True)
class MessageSpec:
    """Everything the hot path needs about one message, computed once."""

    name: str
    frame_id: int
    length: int
    cycle_time_s: float
    message: Any  # cantools Message
    crc_signal: str
    counter_signal: str
    data_ids: tuple[int, ...]
    limits: dict[str, tuple[float, float]]  # payload signal -> (min, max)
    zero: dict[str, float]  # payload signals at 0, clamped into range
    # the signals whose DBC range is narrower than their raw field -> the range a received value must lie in
    # (half a raw step of slack for the float rounding of the scale)
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    codec: MessageCodec | None = None  # generated from the DBC (dbc.fastcodec): payload decode, whole-frame encode


def _attr(message, key: str):
    attr = message.dbc.attributes.get(key) if message.dbc else None
    if attr is None:
        raise ValueError(f"{message.name}: missing DBC attribute {key}")
    return attr.value


def _check_e2e_layout(message, crc: str, counter: str) -> None:
    sig = {s.name: s for s in message.signals}
    ok = (
        message.length == 8
        and crc in sig and (sig[crc].start, sig[crc].length) == (0, 8)
        and counter in sig and (sig[counter].start, sig[counter].length) == (8, 4)
    )
    if not ok or _attr(message, "E2EProfile") != "P02":
        raise ValueError(f"{message.name}: not an 8-byte P02 frame with {crc}/{counter}")
    if not message.cycle_time:
        raise ValueError(f"{message.name}: cyclic message without GenMsgCycleTime")


def _raw_ends(signal) -> list[float]:
    bits = signal.length
    raw = (-(1 << bits - 1), (1 << bits - 1) - 1) if signal.is_signed else (0, (1 << bits) - 1)
    return sorted(r * signal.scale + signal.offset for r in raw)


def _range(signal) -> tuple[float, float] | None:
    """The DBC range a received value must lie in, if narrower than the raw field (half a step of slack)."""
    ends, half = _raw_ends(signal), abs(signal.scale) / 2
    lo, hi = _limits(signal)
    return None if lo - half <= ends[0] and ends[1] <= hi + half else (lo - half, hi + half)


def _limits(signal) -> tuple[float, float]:
    """DBC min/max, narrowed to what the raw field can hold."""
    ends = _raw_ends(signal)
    lo = ends[0] if signal.minimum is None else max(signal.minimum, ends[0])
    hi = ends[1] if signal.maximum is None else min(signal.maximum, ends[1])
    return lo, hi


def signal_limits(message: str, signal: str, db=None) -> tuple[float, float]:
    """The values a signal can carry: its DBC range narrowed to its raw field."""
    return _limits(_db(db).get_message_by_name(message).get_signal_by_name(signal))


def build_spec(message) -> MessageSpec:
    crc, counter = f"{message.name}_CRC", f"{message.name}_Counter"
    _check_e2e_layout(message, crc, counter)
    payload = [s for s in message.signals if s.name not in (crc, counter)]
    limits = {s.name: _limits(s) for s in payload}
    return MessageSpec(
        name=message.name,
        frame_id=message.frame_id,
        length=message.length,
        cycle_time_s=message.cycle_time / 1000.0,
        message=message,
        crc_signal=crc,
        counter_signal=counter,
        data_ids=parse_data_id_list(_attr(message, "E2EDataIDList")),
        limits=limits,
        zero={n: min(max(0, lo), hi) for n, (lo, hi) in limits.items()},
        ranges={s.name: r for s in payload if (r := _range(s)) is not None},
        codec=codec_for(message, skip=(crc, counter)),
    )


def is_classic(msg) -> bool:
    """A python-can message is a classic data frame: no error, remote or FD flag (no DBC message is any of those)."""
    return not (msg.is_error_frame or msg.is_remote_frame or msg.is_fd)


def _check_node(db, node: str) -> None:
    if node not in {n.name for n in db.nodes}:
        raise ValueError(f"unknown node {node!r}")


class Packer:
    """Encodes the messages `node` sends, filling alive counter and CRC."""

    def __init__(self, node: str, db=None):
        self.db = _db(db)
        _check_node(self.db, node)
        self.node = node
        self._specs = {m.name: build_spec(m) for m in self.db.messages if node in m.senders}
        self._counters = dict.fromkeys(self._specs, 0)
        self.clamped: dict[str, int] = {}  # "Message.Signal" -> times saturated

    def messages(self) -> list[tuple[str, int, float]]:
        return [(s.name, s.frame_id, s.cycle_time_s) for s in self._specs.values()]

    def encode(self, name: str, values: dict, counter: int | None = None) -> tuple[int, bytes]:
        """(arbitration_id, data) of one frame; `counter` overrides the alive
        counter and the automatic sequence continues from it."""
        spec = self._specs[name]
        phys = dict(spec.zero)
        limits = spec.limits
        for key, value in values.items():
            lims = limits.get(key)
            if lims is not None:                # within the signal's range (the common case): inline
                value = float(value)
                if lims[0] <= value <= lims[1]:
                    phys[key] = value
                    continue
            phys[key] = self._clamp(spec, key, value)   # saturates and counts, or refuses an unknown signal
        data = bytearray(spec.codec.encode(phys))      # CRC and counter 0 until protect() fills them
        count = self._counters[name] if counter is None else counter & 0x0F
        self._counters[name] = (count + 1) & 0x0F
        protect(data, count, spec.data_ids)
        return spec.frame_id, bytes(data)

    def _clamp(self, spec: MessageSpec, key: str, value) -> float:
        try:
            lo, hi = spec.limits[key]
        except KeyError:
            raise KeyError(f"{spec.name} has no payload signal {key!r}") from None
        value = float(value)
        if lo <= value <= hi:
            return value
        self.clamped[f"{spec.name}.{key}"] = self.clamped.get(f"{spec.name}.{key}", 0) + 1
        if math.isnan(value):
            return spec.zero[key]
        return lo if value < lo else hi


@dataclass(slots=True)
class _RxState:
    spec: MessageSpec
    values: dict
    last_time: float | None = None
    counter: int | None = None
    status: P02Status | None = None
    timed_out: bool = False
    stats: dict = field(default_factory=lambda: dict.fromkeys(MESSAGE_COUNTERS, 0))


class Parser:
    """Checks and decodes the messages the DBC says `node` receives.

    A frame is accepted when its length and CRC are right and its counter
    is new (not repeated) and within `max_delta_counter` of the last one.
    After a wrong sequence the receiver resynchronises on that frame, so the
    next in-sequence frame is accepted again.
    """

    def __init__(self, node: str, timeout_cycles: int | None = None, db=None,
                 max_delta_counter: int = MAX_DELTA_COUNTER, accept=None):
        """`accept(name, values)`: the receiver's own check of a frame's values beyond the DBC ranges (e.g. an
        actuator's limits); a frame it refuses counts as out_of_range and is not accepted."""
        self.accept = accept
        self.refused = None      # called with (kind, t) for a malformed or out-of-range frame (dbc.secoc.Refusals)
        self.db = _db(db)
        _check_node(self.db, node)
        self.node = node
        self.timeout_cycles = timeout_cycles or timeout_cycles_default(self.db)
        self.max_delta_counter = max_delta_counter
        specs = [build_spec(m) for m in received(node, self.db)]
        self._rx = {spec.name: _RxState(spec, dict(spec.zero)) for spec in specs}
        self._by_id = {s.spec.frame_id: s for s in self._rx.values()}
        self._known_ids = frozenset(m.frame_id for m in self.db.messages)
        self._bus = dict.fromkeys(BUS_COUNTERS, 0)

    def messages(self) -> list[tuple[str, int, float]]:
        return [(s.spec.name, s.spec.frame_id, s.spec.cycle_time_s) for s in self._rx.values()]

    def feed(self, arbitration_id: int, data, t: float, is_extended: bool = False, classic: bool = True) -> str | None:
        """Name of the message if this frame was accepted, else None. `classic`: a classic data frame (not an error,
        remote or CAN FD frame, which no message of the DBC is; such a frame counts as malformed)."""
        if not classic:
            return self._malformed(t)
        try:
            return self._feed(arbitration_id, data, t, is_extended)
        except Exception:  # a bus reader must survive any input; count it
            return self._malformed(t)

    def _malformed(self, t) -> None:
        self._bus["malformed"] += 1
        if self.refused is not None:
            try:
                t = float(t)
            except (TypeError, ValueError):
                t = math.nan
            self.refused("malformed", t)
        return None

    def _feed(self, arbitration_id, data, t, is_extended) -> str | None:
        t = float(t)
        if isinstance(data, (int, str)):
            raise TypeError("frame data must be bytes-like")
        state = None if is_extended else self._by_id.get(arbitration_id)
        if state is None:
            known = not is_extended and arbitration_id in self._known_ids
            self._bus["not_for_node" if known else "unknown_id"] += 1
            return None
        data = bytes(data)
        stats = state.stats
        stats["received"] += 1
        if len(data) != state.spec.length:
            stats["wrong_length"] += 1
            return None
        crc_ok, counter = check(data, state.spec.data_ids)
        if not crc_ok:
            stats["crc_errors"] += 1
            state.status = P02Status.WRONGCRC
            return None
        self._expire(state, t)
        if not self._sequence_ok(state, counter):
            return None
        return state.spec.name if self._accept(state, data, counter, t) else None

    def _sequence_ok(self, state: _RxState, counter: int) -> bool:
        if state.counter is None:
            state.status = P02Status.INITIAL
            return True
        delta = delta_counter(counter, state.counter)
        state.status = classify_delta(delta, self.max_delta_counter)
        stats = state.stats
        if delta != 1:
            stats["counter_jumps"] += 1
        if delta >= 2:
            stats["frames_lost"] += delta - 1
        if state.status is P02Status.REPEATED:
            stats["repeated"] += 1  # no new data: must not refresh the timeout
            return False
        if state.status is P02Status.WRONGSEQUENCE:
            stats["wrong_sequence"] += 1
            state.counter = counter
            return False
        return True

    def _accept(self, state: _RxState, data: bytes, counter: int, t: float) -> bool:
        """The frame's values become the message's, unless one lies outside its DBC range or the receiver's
        own check refuses them: then it is counted (out_of_range) and the last values stay, ageing."""
        spec = state.spec
        decoded = spec.codec.decode(data)
        if (any(not lo <= decoded[k] <= hi for k, (lo, hi) in spec.ranges.items())
                or (self.accept is not None and not self.accept(spec.name, decoded))):
            state.counter = counter          # in sequence all the same: the next frame follows it
            state.stats["out_of_range"] += 1
            if self.refused is not None:
                self.refused("out_of_range", t)
            return False
        state.values = decoded
        state.counter = counter
        state.last_time = t
        state.timed_out = False
        state.stats["accepted"] += 1
        return True

    def _timeout_s(self, state: _RxState) -> float:
        return self.timeout_cycles * state.spec.cycle_time_s + TIME_EPS_S

    def _expire(self, state: _RxState, t: float) -> bool:
        """Mark `state` stale once per silence; True if it just went stale."""
        if state.last_time is None or state.timed_out:
            return False
        if t - state.last_time <= self._timeout_s(state):
            return False
        state.timed_out = True
        state.stats["timeouts"] += 1
        return True

    def check_timeouts(self, t: float) -> list[str]:
        """Names of messages that went stale since the last call. A message
        that never arrived is not valid but does not count as a timeout."""
        return [name for name, state in self._rx.items() if self._expire(state, t)]

    def is_valid(self, name: str, t: float) -> bool:
        state = self._rx[name]
        return state.last_time is not None and t - state.last_time <= self._timeout_s(state)

    def peek(self, name: str, data) -> dict | None:
        """The values of a frame of `name` if its length and CRC are right, without feeding it (no counter check,
        no counters, no state): for a frame whose content decides the time the others are fed at."""
        spec = self._rx[name].spec
        data = bytes(data)
        if len(data) != spec.length or not check(data, spec.data_ids)[0]:
            return None
        return spec.message.decode(data, decode_choices=False)

    def values(self, name: str) -> dict:
        """Latest accepted values in DBC units (zeros before the first frame)."""
        return dict(self._rx[name].values)

    def last_time(self, name: str) -> float | None:
        return self._rx[name].last_time

    def counter(self, name: str) -> int | None:
        return self._rx[name].counter

    def status(self, name: str) -> P02Status | None:
        return self._rx[name].status

    def health(self) -> dict[str, int]:
        """Flat counters: "<message>.<counter>", "total.<counter>" and bus-wide ones."""
        out: dict[str, int] = {}
        for name, state in self._rx.items():
            out.update({f"{name}.{k}": v for k, v in state.stats.items()})
        for key in MESSAGE_COUNTERS:
            out[f"total.{key}"] = self.total(key)
        out.update(self._bus)
        return out

    def total(self, *counters: str) -> int:
        """The sum of per-message counters over every message (cheaper than `health()` for a few)."""
        return sum(s.stats[c] for s in self._rx.values() for c in counters)
