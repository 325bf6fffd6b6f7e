"""A codec generated from the DBC: per message one Python function that decodes a frame's payload signals and one
that encodes them, written out as integer shifts and masks over the frame as one little-endian integer (what
opendbc's generated parsers do in C), compiled once at load.

cantools stays the reference and the fallback: the generated functions compute exactly what cantools does
(`Message.decode(data, decode_choices=False, scaling=True)` and `Message.encode(values, scaling=True,
padding=False, strict=False)`: the same float expressions, so the same values bit for bit), and a message with a
signal this generator does not handle (big-endian byte order, IEEE float, a multiplexer) keeps cantools
(tests/dbc/test_fastcodec.py checks every signal against cantools on random values, limits and signs).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from cantools.database.conversion import IdentityConversion, LinearConversion, LinearIntegerConversion


@dataclass(frozen=True)
class MessageCodec:
    """`decode(data) -> {signal: value}` and `encode({signal: value}) -> bytes` for the payload signals (not
    `skip`, which encode as raw 0); `generated`: False where cantools does it."""
    decode: Callable[[bytes], dict]
    encode: Callable[[dict], bytes]
    generated: bool


def _conversion(signal):
    conv = signal.conversion
    return getattr(conv, "_conversion", conv)           # a value table's own scale and offset


def supported(message) -> bool:
    return (not message.is_multiplexed() and message.length <= 64
            and all(s.byte_order == "little_endian" and not s.conversion.is_float
                    and type(_conversion(s)) in (IdentityConversion, LinearConversion, LinearIntegerConversion)
                    for s in message.signals))


def _decode_expr(signal) -> str:
    n, start = signal.length, signal.start
    raw = f"((x >> {start}) & {(1 << n) - 1:#x})"
    if signal.is_signed:
        raw = f"(({raw} ^ {1 << n - 1:#x}) - {1 << n - 1:#x})"
    conv = _conversion(signal)
    if isinstance(conv, IdentityConversion):
        return raw
    if conv.offset == 0 and conv.scale > 0:     # + 0 changes nothing then (not even the sign of a zero)
        return f"{raw} * {conv.scale!r}"
    return f"{raw} * {conv.scale!r} + {conv.offset!r}"


def _raw_expr(signal, value: str) -> str:
    """cantools' numeric_scaled_to_raw, inline (without its `- 0` where the offset is 0: x - 0 is x, -0.0 too)."""
    conv = _conversion(signal)
    if isinstance(conv, IdentityConversion):
        return f"_round({value})"
    if isinstance(conv, LinearIntegerConversion):
        return f"_int_raw({value}, {conv.scale!r}, {conv.offset!r})"
    if conv.offset == 0:
        return f"_round({value} / {conv.scale!r})"
    return f"_round(({value} - {conv.offset!r}) / {conv.scale!r})"


def _int_raw(value, scale, offset):
    raw = value - offset
    quotient, remainder = divmod(raw, scale)
    return round(quotient if remainder == 0 else raw / scale)


def generate(message, skip: tuple[str, ...] = ()) -> str:
    """The source of the message's two functions. Encode takes every signal but `skip` (those are raw 0, for the
    E2E protection to fill in): one expression, no per-signal branch."""
    name = message.name
    payload = [s for s in message.signals if s.name not in skip]
    items = ", ".join(f"{s.name!r}: {_decode_expr(s)}" for s in payload)
    parts = " | ".join(f"(({_raw_expr(s, f'v[{s.name!r}]')}) & {(1 << s.length) - 1:#x}) << {s.start}"
                       for s in payload) or "0"
    return (f"def decode_{name}(data):\n"
            f"    x = _from_bytes(data, 'little')\n"
            f"    return {{{items}}}\n\n"
            f"def encode_{name}(v):\n"
            f"    return ({parts}).to_bytes({message.length}, 'little')\n")


def _cantools(message, skip: tuple[str, ...]) -> MessageCodec:
    def decode(data):
        out = message.decode(data, decode_choices=False, scaling=True)
        for k in skip:
            out.pop(k, None)
        return out

    def encode(values):
        full = {s.name: values[s.name] if s.name not in skip else 0 for s in message.signals}
        return bytes(message.encode(full, scaling=True, padding=False, strict=False))
    return MessageCodec(decode, encode, False)


def codec_for(message, skip: tuple[str, ...] = ()) -> MessageCodec:
    """The generated codec of `message` (its `skip` signals, e.g. the E2E CRC and counter, left out of decode),
    or cantools' where the generator does not handle it."""
    if not supported(message):
        return _cantools(message, skip)
    scope = {"_int_raw": _int_raw, "_from_bytes": int.from_bytes, "_round": round}
    exec(compile(generate(message, skip), f"<dbc codec {message.name}>", "exec"), scope)
    return MessageCodec(scope[f"decode_{message.name}"], scope[f"encode_{message.name}"], True)
