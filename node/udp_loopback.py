"""python-can's UDP multicast bus, confined to the loopback interface.

The stock ``udp_multicast`` bus sends out of the default network interface
and joins its group on every interface. ``UdpLoopbackBus`` keeps everything
on ``lo``, IPv4 only:

* outgoing multicast leaves through lo (``IP_MULTICAST_IF`` = 127.0.0.1)
  with TTL 0, so no copy could cross a router even if misrouted; local
  sockets get theirs through ``IP_MULTICAST_LOOP`` = 1;
* the group is joined on 127.0.0.1 only, the receiving socket is bound to
  the group address, and ``IP_MULTICAST_ALL`` is off (Linux), so frames
  reach it only from loopback and only for its own group.

Unlike the stock bus, ``receive_own_messages`` works as on SocketCAN:
each bus sends from its own socket (a private source port), and datagrams
from that port are dropped on receive unless ``receive_own_messages=True``:
in the kernel, by a socket filter on Linux (an own frame wakes no reader),
else in ``recv``.
Other buses, in this process or another, receive every frame.

Frames travel as a compact struct (magic, ID, flags, DLC, data) rather than the
stock bus's msgpack encoding, so no extra package is needed; datagrams
without the magic byte are dropped. A datagram carries one frame or several
back to back (each one's length follows from its DLC), as CAN-over-UDP
gateways pack them: ``send_frames`` sends what a node sends at one instant
(a sensor sample, a cycle's commands) in one datagram, one system call and
one wake-up of each receiver instead of one per frame; the receiver hands the
frames on one by one, in order, with the datagram's timestamp. A datagram
with any malformed frame is dropped whole.

Registered as the python-can interface ``udp_loopback``::

    can.Bus(interface="udp_loopback", channel="239.74.163.2", port=43113)
"""

from __future__ import annotations

import ctypes
import ipaddress
import logging
import platform
import socket
import struct
from collections import deque
from collections.abc import Iterable
from typing import Any

import can
from can import BusABC, CanProtocol, Message

from common.versions import require

require("python-can", uses="can.interfaces.udp_multicast.bus.GeneralPurposeUdpMulticastBus")  # before importing it

from can.interfaces.udp_multicast.bus import (  # noqa: E402
    SO_TIMESTAMPNS,
    GeneralPurposeUdpMulticastBus,
    UdpMulticastBus,
)

log = logging.getLogger(__name__)
IS_LINUX = platform.system() == "Linux"

DEFAULT_GROUP = "239.74.163.2"
DEFAULT_PORT = 43113
LOOPBACK = "127.0.0.1"

# Wire format: magic, arbitration ID, flag bits, DLC (remote frames have a
# DLC but no data), then the data bytes.
_MAGIC = 0xC4
_HEADER = struct.Struct("!BIBB")
_FLAGS = ("is_extended_id", "is_remote_frame", "is_error_frame", "is_fd",
          "bitrate_switch", "error_state_indicator")

# Not exported by the socket module; values from <linux/in.h>, <asm/socket.h>.
_IP_MULTICAST_ALL = 49
_SO_RCVBUFFORCE = 33
_SO_ATTACH_FILTER = 26
# Bursts arrive at memory speed, not at CAN bit rate: room for ~2500 frames.
_RCVBUF_BYTES = 1 << 20
# Frames per datagram at most (send_frames): 32 classic frames are 480 bytes, well inside one loopback datagram.
MAX_BATCH = 32


def check_group(channel: Any) -> str:
    """Return ``channel`` as an IPv4 multicast group, or raise ValueError."""
    try:
        addr = ipaddress.ip_address(str(channel))
    except ValueError:
        addr = None
    if not isinstance(addr, ipaddress.IPv4Address) or not addr.is_multicast:
        raise ValueError(
            f"udp_loopback channel must be an IPv4 multicast group "
            f"(224.0.0.0/4, e.g. {DEFAULT_GROUP}), got {channel!r}"
        )
    return str(addr)


def encode_frame(msg: Message) -> bytes:
    flags = sum(1 << i for i, name in enumerate(_FLAGS) if getattr(msg, name))
    return _HEADER.pack(_MAGIC, msg.arbitration_id, flags, msg.dlc) + bytes(msg.data)


def is_classic(can_id: int, length: int) -> bool:
    """A classic 11-bit data frame's ID and length: what send_frames sends and decode_frames' short path takes."""
    return 0 <= can_id < 0x800 and length <= 8


def encode_classic(frames: Iterable[tuple[int, bytes]]) -> bytes:
    """One datagram of classic 11-bit data frames, (ID, data) each: no Message objects on the way (the nodes'
    path); the same bytes as encode_frame's of each frame, joined."""
    pack = _HEADER.pack
    return b"".join(pack(_MAGIC, fid, 0, len(data)) + data for fid, data in frames)


def decode_frames(data: bytes, timestamp: float, channel: str) -> list[Message] | None:
    """The messages of a datagram, in order, or None if it is not one of ours or any frame in it is malformed
    (a truncated frame, bytes left over, an invalid ID or DLC)."""
    out, pos, end = [], 0, len(data)
    while pos < end:
        if end - pos < _HEADER.size or data[pos] != _MAGIC:
            return None
        _, can_id, flags, dlc = _HEADER.unpack_from(data, pos)
        start = pos + _HEADER.size
        if not flags:
            # a classic 11-bit data frame, the nodes' own: what Message's check would test, tested here, so a
            # sample's frames take the shortest path in (it runs cold, once per cycle)
            pos = start + dlc
            if pos > end or not is_classic(can_id, dlc):
                return None
            out.append(Message(timestamp=timestamp, arbitration_id=can_id, data=data[start:pos], dlc=dlc,
                               channel=channel, is_extended_id=False, check=False))
            continue
        bits = {name: bool(flags >> i & 1) for i, name in enumerate(_FLAGS)}
        pos = start + (0 if bits["is_remote_frame"] else dlc)
        if pos > end:
            return None
        try:
            out.append(Message(timestamp=timestamp, arbitration_id=can_id, data=data[start:pos],
                               dlc=dlc, channel=channel, check=True, **bits))
        except ValueError:
            return None
    return out or None


def pin_to_loopback(sock: socket.socket) -> None:
    """Make multicast sent from ``sock`` stay on this host, via lo."""
    lo = socket.inet_aton(LOOPBACK)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, lo)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)


def _grow_rcvbuf(sock: socket.socket) -> None:
    """Ask for _RCVBUF_BYTES; past net.core.rmem_max only root may have it."""
    if IS_LINUX:
        try:
            sock.setsockopt(socket.SOL_SOCKET, _SO_RCVBUFFORCE, _RCVBUF_BYTES)
            return
        except PermissionError:
            pass
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RCVBUF_BYTES)


def drop_own_in_kernel(sock: socket.socket, own_port: int) -> bool:
    """Linux: a classic BPF socket filter on the receiving socket that drops the datagrams sent from `own_port`
    (the UDP header's source port, at offset 0 of what a UDP socket's filter sees), so an own frame never wakes the
    reader; False where it cannot be attached (the check in recv() stays)."""
    if not IS_LINUX:
        return False
    program = [(0x28, 0, 0, 0),                  # ldh [0]: the source port
               (0x15, 0, 1, own_port),           # jeq #own_port
               (0x06, 0, 0, 0),                  # ret #0: drop
               (0x06, 0, 0, 0xFFFFFFFF)]         # ret #-1: the whole datagram
    code = ctypes.create_string_buffer(b"".join(struct.pack("HBBI", *ins) for ins in program))
    try:
        sock.setsockopt(socket.SOL_SOCKET, _SO_ATTACH_FILTER,
                        struct.pack("HL", len(program), ctypes.addressof(code)))
    except OSError:
        return False
    return True


class _LoopbackMulticast(GeneralPurposeUdpMulticastBus):
    """Datagram transport of ``UdpLoopbackBus``: one receiving socket joined
    on lo, one sending socket whose source port identifies this bus."""

    def __init__(self, group: str, port: int, receive_own: bool) -> None:
        self.receive_own = receive_own
        super().__init__(group, port, hop_limit=0)
        try:
            self._tx = self._create_tx_socket()
        except OSError as error:
            self._socket.close()
            raise can.CanInitializationError("could not open send socket") from error
        self.own_address = self._tx.getsockname()
        self.kernel_filtered = not receive_own and drop_own_in_kernel(self._socket, self.own_address[1])

    def _create_socket(self, address_family: socket.AddressFamily) -> socket.socket:
        if address_family != socket.AF_INET:
            raise OSError("udp_loopback is IPv4 only")
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._configure_rx(sock)
        except OSError as error:
            sock.close()
            raise can.CanInitializationError(
                f"could not join {self.group}:{self.port} on lo"
            ) from error
        return sock

    def _configure_rx(self, sock: socket.socket) -> None:
        pin_to_loopback(sock)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        _grow_rcvbuf(sock)
        if IS_LINUX:
            # Only groups this socket joined itself, on the interface it chose.
            sock.setsockopt(socket.IPPROTO_IP, _IP_MULTICAST_ALL, 0)
        # Nanosecond receive timestamps, as the parent's recv() expects.
        sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
        self.timestamp_nanosecond = True
        # Bound to the group: unicast to this port from anywhere is not ours.
        sock.bind((self.group, self.port))
        mreq = struct.pack("4s4s", socket.inet_aton(self.group), socket.inet_aton(LOOPBACK))
        sock.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)

    @staticmethod
    def _create_tx_socket() -> socket.socket:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            pin_to_loopback(sock)
            sock.bind((LOOPBACK, 0))
        except OSError:
            sock.close()
            raise
        return sock

    def send(self, data: bytes, timeout: float | None = None) -> None:
        if timeout != self._last_send_timeout:  # settimeout costs a syscall
            self._last_send_timeout = timeout
            self._tx.settimeout(timeout)
        try:
            if self._tx.sendto(data, self._send_destination) < len(data):
                raise TimeoutError
        except TimeoutError:
            raise can.CanTimeoutError() from None
        except OSError as error:
            raise can.CanOperationError("failed to send via socket") from error

    def recv(self, timeout: float | None = None) -> tuple[bytes, Any, float] | None:
        result = super().recv(timeout)
        if result and not self.receive_own and result[1] == self.own_address:
            return None  # own frame; BusABC.recv() keeps waiting
        return result

    @property
    def sockets(self) -> tuple[socket.socket, socket.socket]:
        return self._socket, self._tx

    def shutdown(self) -> None:
        super().shutdown()
        self._tx.close()


class UdpLoopbackBus(UdpMulticastBus):
    """``UdpMulticastBus`` on loopback only; see the module docstring.

    :param channel: IPv4 multicast group (default ``DEFAULT_GROUP``).
    :param port: UDP port (default ``DEFAULT_PORT``).
    :param receive_own_messages: also deliver frames this bus sent.
    :param fd: allow CAN FD frames.
    """

    def __init__(
        self,
        channel: Any = DEFAULT_GROUP,
        port: int = DEFAULT_PORT,
        receive_own_messages: bool = False,
        fd: bool = True,
        **kwargs: Any,
    ) -> None:
        group = check_group(channel)
        if not 0 < int(port) < 65536:
            raise ValueError(f"udp_loopback port must be 1..65535, got {port!r}")
        # UdpMulticastBus.__init__ is skipped on purpose: it would open an
        # unpinned socket and refuses receive_own_messages.
        BusABC.__init__(self, group, **kwargs)
        self._multicast = _LoopbackMulticast(group, int(port), receive_own_messages)
        self._can_protocol = CanProtocol.CAN_FD if fd else CanProtocol.CAN_20
        self.channel_info = f"udp_loopback {group}:{port}"
        self._pending: deque[Message] = deque()     # the rest of the last datagram, handed on one by one

    def send(self, msg: Message, timeout: float | None = None) -> None:
        if msg.is_fd and self._can_protocol is not CanProtocol.CAN_FD:
            raise can.CanOperationError("cannot send FD frame: bus opened with fd=False")
        self._multicast.send(encode_frame(msg), timeout)

    def send_frames(self, frames: list[tuple[int, bytes]], timeout: float | None = None) -> None:
        """Classic 11-bit data frames, (ID, data) each, in one datagram (up to MAX_BATCH; more in as many as
        needed): what a node sends at one instant. Raises ValueError for a frame no receiver would take (it
        would drop the whole datagram), can.CanError as send() does (the datagrams before it are sent)."""
        for fid, data in frames:
            if not is_classic(fid, len(data)):
                raise ValueError(f"not a classic 11-bit data frame: ID {fid:#x}, {len(data)} bytes")
        for i in range(0, len(frames), MAX_BATCH):
            self._multicast.send(encode_classic(frames[i:i + MAX_BATCH]), timeout)

    def _recv_internal(self, timeout: float | None) -> tuple[Message | None, bool]:
        if not self._pending:
            result = self._multicast.recv(timeout)
            if not result:
                return None, False
            data, sender, timestamp = result
            msgs = decode_frames(data, timestamp, self._multicast.group)
            if msgs is None:
                log.warning("dropped a foreign datagram from %s on %s", sender, self.channel_info)
                return None, False
            fd = self._can_protocol is CanProtocol.CAN_FD
            is_rx = sender != self._multicast.own_address  # as SocketCAN marks echoes
            for msg in msgs:
                # filtered here, so that a frame filtered out does not end a recv(0) with the datagram's
                # other frames still to come
                if (fd or not msg.is_fd) and self._matches_filters(msg):
                    msg.is_rx = is_rx
                    self._pending.append(msg)
            if not self._pending:
                return None, True
        return self._pending.popleft(), True

    @property
    def sockets(self) -> tuple[socket.socket, socket.socket]:
        """(receiving, sending) sockets, for inspection."""
        return self._multicast.sockets

    @staticmethod
    def _detect_available_configs() -> list[dict[str, Any]]:
        return [{"interface": "udp_loopback", "channel": DEFAULT_GROUP, "port": DEFAULT_PORT}]
