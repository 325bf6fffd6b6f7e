"""Choose and open the CAN bus that the plant and the ECU talk over.

Buses are created only through ``can.Bus``; a *spec* string says which:

``auto`` (default)
    python-can's own configuration if it names an interface (environment
    ``CAN_INTERFACE``/``CAN_CHANNEL``/``CAN_CONFIG``, or ``~/can.conf``,
    ``/etc/can.conf``, ``~/.can``, ``~/.canrc``); else socketcan on vcan0
    when the kernel has CAN sockets and vcan0 is up; else ``udp_loopback``
    on ``DEFAULT_GROUP``:``DEFAULT_PORT``.
``config``
    python-can's configuration only; an error if it names no interface.
``socketcan:CHANNEL``
    SocketCAN, e.g. ``socketcan:vcan0`` or ``socketcan:can0``.
``udp:GROUP:PORT``
    UDP multicast confined to loopback (see ``node.udp_loopback``).
``virtual:CHANNEL``
    python-can's in-process virtual bus (tests within one process).

``node`` (e.g. ``"plant"``) prefixes the description and is python-can's
config context: ``CAN_INTERFACE_<node>`` or a ``[<node>]`` section in a
config file override the defaults, so each node can use its own adapter.

Own frames, with the default ``receive_own_messages=False``:

* socketcan: the kernel never returns a socket's own frames to it; other
  sockets on the host receive them.
* udp_loopback: the same; every bus sends from its own source port and
  drops datagrams from that port.
* virtual: python-can's virtual bus drops them likewise.
* python-can's stock ``udp_multicast``, if the configuration names it:
  every frame comes back to its sender whatever the setting (it sends and
  receives on one socket; ``receive_own_messages=True`` is refused), it
  needs msgpack, and it is not confined to loopback. Receivers there must
  drop frames whose DBC sender is their own node.

``can_filters`` go to ``can.Bus``: socketcan applies them in the kernel,
the others in python-can.

Each form is one resolver in ``FORMS`` (``@spec_form(KIND, FORM)``): it turns
what follows ``KIND:`` into ``can.Bus`` keywords, a label and a reason.
Adding a transport is one such function (and, for a new python-can
interface, its module and an entry point in ``pyproject.toml``).
"""

from __future__ import annotations

import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import can
from can.util import load_environment_config, load_file_config

from node.udp_loopback import DEFAULT_GROUP, DEFAULT_PORT, check_group

VCAN = "vcan0"
_IFF_UP = 0x1
_ARPHRD_CAN = 280


class SpecError(ValueError):
    """A transport spec that cannot be understood or satisfied."""


Resolved = tuple[dict[str, Any], str, str]          # can.Bus keywords, label, reason


@dataclass(frozen=True)
class SpecForm:
    """One form of transport spec: ``KIND`` or ``KIND:ARGUMENT``."""
    form: str                                       # as the help and the errors show it, e.g. "udp:GROUP:PORT"
    resolve: Callable[[str, str, str], Resolved]    # (spec, argument after "KIND:", node) -> Resolved


FORMS: dict[str, SpecForm] = {}                     # KIND -> its form, in the order they are listed


def spec_form(kind: str, form: str) -> Callable:
    """Register the decorated resolver for specs ``KIND[:ARGUMENT]``, shown as ``form``."""
    def register(resolver: Callable[[str, str, str], Resolved]) -> Callable:
        FORMS[kind] = SpecForm(form, resolver)
        return resolver
    return register


def open_bus(
    spec: str = "auto",
    *,
    node: str = "",
    receive_own_messages: bool = False,
    can_filters: can.typechecking.CanFilters | None = None,
) -> tuple[can.BusABC, str]:
    """Open the bus that ``spec`` names; return it and a one-line description."""
    kwargs, label, why = _resolve(spec, node)
    try:
        bus = can.Bus(**kwargs, config_context=node or None,
                      receive_own_messages=receive_own_messages, can_filters=can_filters)
    except (can.CanError, OSError) as error:
        error.add_note(f"while opening {label} for transport spec {spec!r}")
        raise
    return bus, _describe(node, label, why)


def describe_auto(node: str = "") -> str:
    """What ``open_bus("auto")`` would open and why, opening nothing."""
    _, label, why = _auto(node)
    return _describe(node, label, why)


def vcan_ready(channel: str = VCAN) -> tuple[bool, str]:
    """Whether SocketCAN on ``channel`` is usable, and a reason."""
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
    except (AttributeError, OSError) as error:
        return False, f"kernel has no CAN sockets ({getattr(error, 'strerror', None) or error})"
    sysfs = Path("/sys/class/net", channel)
    try:
        flags = int((sysfs / "flags").read_text(), 16)
        kind = int((sysfs / "type").read_text())
    except (OSError, ValueError):
        return False, f"no {channel} interface"
    if kind != _ARPHRD_CAN:
        return False, f"{channel} is not a CAN interface"
    if not flags & _IFF_UP:
        return False, f"{channel} is down"
    return True, f"{channel} is up"


def configured(node: str = "") -> dict[str, Any] | None:
    """python-can's configuration if it names an interface, else None."""
    context = node or None
    sources = [can.rc, load_environment_config(), load_file_config()]
    if context:
        sources += [load_environment_config(context), load_file_config(None, context)]
    if not any(src.get("interface") or src.get("bustype") for src in sources):
        return None
    return dict(can.util.load_config(context=context))


def _resolve(spec: str, node: str) -> Resolved:
    """(can.Bus keywords, label, reason) for ``spec``."""
    kind, _, rest = spec.strip().partition(":")
    entry = FORMS.get(kind)
    if entry is None:
        raise _bad(spec, "unknown form")
    return entry.resolve(spec, rest, node)


def check_spec(spec: str, node: str = "") -> str:
    """What ``open_bus(spec)`` would open, opening nothing: its description; a SpecError if it is malformed."""
    _, label, why = _resolve(spec, node)
    return _describe(node, label, why)


@spec_form("auto", "auto")
def _auto_spec(spec: str, rest: str, node: str) -> Resolved:
    if rest:
        raise _bad(spec, "auto takes no argument")
    return _auto(node)


@spec_form("config", "config")
def _config_spec(spec: str, rest: str, node: str) -> Resolved:
    if rest:
        raise _bad(spec, "config takes no argument")
    return _from_config(spec, node)


def _channel(kind: str, spec: str, rest: str) -> Resolved:
    if not rest or ":" in rest:
        raise _bad(spec, "one CHANNEL name expected")
    return {"interface": kind, "channel": rest}, f"{kind} {rest}", f"spec {spec!r}"


@spec_form("socketcan", "socketcan:CHANNEL")
def _socketcan_spec(spec: str, rest: str, node: str) -> Resolved:
    return _channel("socketcan", spec, rest)


def _checked_config(spec: str, node: str) -> dict[str, Any] | None:
    try:
        return configured(node)
    except (can.CanInterfaceNotImplementedError, ValueError, TypeError) as error:
        raise SpecError(f"transport spec {spec!r}: python-can's configuration is invalid: {error}") from error


def _auto(node: str) -> Resolved:
    cfg = _checked_config("auto", node)
    if cfg:
        return {}, _config_label(cfg), "auto: python-can's configuration names it"
    ok, why = vcan_ready()
    if ok:
        return {"interface": "socketcan", "channel": VCAN}, f"socketcan {VCAN}", f"auto: {why}"
    kwargs = {"interface": "udp_loopback", "channel": DEFAULT_GROUP, "port": DEFAULT_PORT}
    return kwargs, _udp_label(DEFAULT_GROUP, DEFAULT_PORT), f"auto: no python-can configuration, {why}"


def _from_config(spec: str, node: str) -> Resolved:
    cfg = _checked_config(spec, node)
    if not cfg:
        raise SpecError(
            f"transport spec {spec!r}: python-can's configuration names no interface "
            "(set CAN_INTERFACE and CAN_CHANNEL, or write ~/.canrc)"
        )
    return {}, _config_label(cfg), "python-can's configuration"


@spec_form("udp", "udp:GROUP:PORT")
def _udp(spec: str, rest: str, node: str) -> Resolved:
    group, colon, port_text = rest.rpartition(":")
    if not rest:
        raise _bad(spec, "GROUP:PORT expected")
    if not colon or not port_text:          # 'udp:GROUP' or 'udp:GROUP:'
        raise _bad(spec, f"GROUP:PORT expected, got {rest!r}: the port is missing")
    try:
        group = check_group(group)
    except ValueError as error:
        raise _bad(spec, str(error)) from None
    if not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise _bad(spec, f"port must be 1..65535, got {port_text!r}")
    port = int(port_text)
    kwargs = {"interface": "udp_loopback", "channel": group, "port": port}
    return kwargs, _udp_label(group, port), f"spec {spec!r}"


@spec_form("virtual", "virtual:CHANNEL")
def _virtual_spec(spec: str, rest: str, node: str) -> Resolved:
    return _channel("virtual", spec, rest)


def spec_forms() -> tuple[str, ...]:
    """Every accepted form, as the help and the errors list them."""
    return tuple(entry.form for entry in FORMS.values())


def _bad(spec: str, why: str) -> SpecError:
    return SpecError(f"bad transport spec {spec!r} ({why}); accepted: {', '.join(spec_forms())}")


def _udp_label(group: str, port: int) -> str:
    return f"udp_loopback {group}:{port}"


def _config_label(cfg: dict[str, Any]) -> str:
    return f"{cfg.get('interface')} {cfg.get('channel')}"


def _describe(node: str, label: str, why: str) -> str:
    return f"{node + ': ' if node else ''}{label} ({why})"


def send_frame(bus: can.BusABC, arbitration_id: int, data: bytes) -> bool:
    """Send one classic 11-bit frame; False (never an exception) if the bus refused it, for the caller to count."""
    try:
        bus.send(can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=False))
        return True
    except can.CanError:
        return False


def send_frames(bus: can.BusABC, frames: list[tuple[int, bytes]]) -> int:
    """Send what a node sends at one instant, classic 11-bit frames: in one datagram where the bus can
    (udp_loopback), else frame by frame; how many the bus refused (never an exception), for the caller to count."""
    batch = getattr(bus, "send_frames", None)
    if batch is None:
        return sum(not send_frame(bus, fid, data) for fid, data in frames)
    try:
        batch(frames)
        return 0
    except can.CanError:
        return len(frames)


SPEC_FORMS = spec_forms()       # every form registered above
