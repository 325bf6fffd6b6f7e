"""Transport selection, the loopback-confined UDP bus, and SocketCAN on vcan0."""

from __future__ import annotations

import select
import socket
import struct
import sys
import threading
from collections import Counter

import can
import pytest

from node.transport import SPEC_FORMS, SpecError, describe_auto, open_bus, send_frames, vcan_ready
from node.udp_loopback import (DEFAULT_GROUP, DEFAULT_PORT, MAX_BATCH, UdpLoopbackBus, encode_classic,
                               encode_frame, pin_to_loopback)

CLASSIC = [
    can.Message(arbitration_id=0x000, is_extended_id=False, data=b""),
    can.Message(arbitration_id=0x7FF, is_extended_id=False, data=bytes(range(8))),
    can.Message(arbitration_id=0x1FFFFFFF, is_extended_id=True, data=b"\xff\x00\x7f"),
    can.Message(arbitration_id=0x123, is_extended_id=False, is_remote_frame=True, dlc=4),
]
FD = can.Message(arbitration_id=0x18DAF110, is_extended_id=True, is_fd=True,
                 bitrate_switch=True, data=bytes(range(64)))


@pytest.fixture
def buses():
    """Open buses through open_bus() and shut them all down afterwards."""
    opened: list[can.BusABC] = []

    def open_(spec: str, **kwargs) -> can.BusABC:
        bus, _ = open_bus(spec, **kwargs)
        opened.append(bus)
        return bus

    yield open_
    for bus in opened:
        bus.shutdown()


@pytest.fixture
def no_can_config(monkeypatch, tmp_path):
    """Hide any python-can configuration of the machine running the tests."""
    for name in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_BITRATE", "CAN_CONFIG"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setattr(can.util, "CONFIG_FILES", [])
    monkeypatch.setattr(can, "rc", {})


def same_frame(got: can.Message | None, sent: can.Message) -> bool:
    return got is not None and got.equals(sent, timestamp_delta=None,
                                          check_channel=False, check_direction=False)


def group_port(spec: str) -> tuple[str, int]:
    _, group, port = spec.split(":")
    return group, int(port)


# --- udp_loopback ----------------------------------------------------------

def test_entry_point_registers_udp_loopback(udp_spec):
    group, port = group_port(udp_spec)
    assert "udp_loopback" in can.interfaces.VALID_INTERFACES
    with can.Bus(interface="udp_loopback", channel=group, port=port) as bus:
        assert isinstance(bus, UdpLoopbackBus)


def test_udp_round_trip_keeps_frames_intact(buses, udp_spec):
    tx, rx = buses(udp_spec), buses(udp_spec)
    for frame in [*CLASSIC, FD]:
        tx.send(frame)
    for frame in [*CLASSIC, FD]:
        got = rx.recv(2.0)
        assert same_frame(got, frame), (got, frame)
        assert got.is_rx and got.timestamp > 0


def test_udp_burst_of_1000_frames_arrives_in_order(buses, udp_spec):
    tx, rx = buses(udp_spec), buses(udp_spec)
    got: list[can.Message] = []

    def drain() -> None:
        while len(got) < 1000 and (msg := rx.recv(2.0)) is not None:
            got.append(msg)

    receiver = threading.Thread(target=drain)
    receiver.start()
    for seq in range(1000):
        tx.send(can.Message(arbitration_id=0x100, is_extended_id=False, data=seq.to_bytes(2, "big")))
    receiver.join(10.0)
    assert [int.from_bytes(m.data, "big") for m in got] == list(range(1000))


SAMPLE = [(0x0A0, bytes(range(8))), (0x0A1, b"\x01\x02"), (0x0A2, b""), (0x0A3, bytes(8))]


def test_udp_frames_sent_together_arrive_one_by_one_in_order_with_one_timestamp(buses, udp_spec):
    tx, rx, own = buses(udp_spec), buses(udp_spec), buses(udp_spec, receive_own_messages=True)
    tx.send_frames(SAMPLE)
    got = [rx.recv(2.0) for _ in SAMPLE]
    assert [(m.arbitration_id, bytes(m.data)) for m in got] == SAMPLE
    assert all(same_frame(m, can.Message(arbitration_id=i, data=d, is_extended_id=False))
               for m, (i, d) in zip(got, SAMPLE))
    assert all(m.is_rx and not m.is_extended_id and m.dlc == len(m.data) for m in got)
    assert len({m.timestamp for m in got}) == 1                 # one datagram
    assert rx.recv(0.2) is None
    # one datagram: the same bytes as each frame's own datagram, joined
    assert encode_classic(SAMPLE) == b"".join(
        encode_frame(can.Message(arbitration_id=i, data=d, is_extended_id=False)) for i, d in SAMPLE)
    assert all(own.recv(2.0).is_rx for _ in SAMPLE)                 # tx's, received
    own.send_frames(SAMPLE[:2])
    echoes = [own.recv(2.0) for _ in range(2)]
    assert [m.arbitration_id for m in echoes] == [0x0A0, 0x0A1] and not any(m.is_rx for m in echoes)


def test_udp_more_frames_than_one_datagram_holds_arrive_all(buses, udp_spec):
    tx, rx = buses(udp_spec), buses(udp_spec)
    frames = [(0x100, seq.to_bytes(2, "big")) for seq in range(2 * MAX_BATCH + 3)]
    tx.send_frames(frames)
    got = [rx.recv(2.0) for _ in frames]
    assert [bytes(m.data) for m in got] == [d for _, d in frames]
    assert len({m.timestamp for m in got}) == 3


@pytest.mark.parametrize("frame", [(0x800, b""), (0x100, bytes(9)), (-1, b"")])
def test_udp_send_frames_refuses_what_no_receiver_would_take(buses, udp_spec, frame):
    tx, rx = buses(udp_spec), buses(udp_spec)
    with pytest.raises(ValueError, match="classic 11-bit"):
        tx.send_frames([(0x100, b"ok"), frame])
    assert rx.recv(0.2) is None                                 # nothing of it sent


def test_udp_a_datagram_with_a_malformed_frame_is_dropped_whole(buses, udp_spec, caplog):
    group, port = group_port(udp_spec)
    rx = buses(udp_spec)
    good = encode_classic(SAMPLE[:2])
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as raw:
        pin_to_loopback(raw)
        for bad in (good + b"\xc4\x00",                              # a truncated header
                    good + encode_classic([(0x0A3, bytes(8))])[:-1],  # a frame shorter than its DLC
                    good + b"junk",                                   # bytes left over
                    good + bytes([0xC4, 0, 0, 0x08, 0, 0, 9]) + bytes(9),    # DLC 9 on a classic frame
                    good + bytes([0xC4, 0, 0, 0x08, 0, 0, 1, 0])):           # an 11-bit frame's ID past 0x7FF
            raw.sendto(bad, (group, port))
        raw.sendto(good, (group, port))
    got = [rx.recv(2.0) for _ in range(2)]
    assert [(m.arbitration_id, bytes(m.data)) for m in got] == SAMPLE[:2]   # only the well-formed datagram
    assert rx.recv(0.2) is None
    assert caplog.text.count("dropped a foreign datagram") == 5


def test_send_frames_goes_frame_by_frame_where_the_bus_has_no_batch(buses):
    tx, rx = buses("virtual:batch_fallback"), buses("virtual:batch_fallback")
    assert not hasattr(tx, "send_frames")
    assert send_frames(tx, SAMPLE) == 0
    got = [rx.recv(2.0) for _ in SAMPLE]
    assert [(m.arbitration_id, bytes(m.data)) for m in got] == SAMPLE


def test_send_frames_counts_what_the_bus_refused(buses, udp_spec):
    tx = buses(udp_spec)
    tx._multicast._tx.close()                                   # the send socket gone: every send fails
    assert send_frames(tx, SAMPLE) == len(SAMPLE)


def test_udp_own_frames_come_back_only_when_asked(buses, udp_spec):
    plain, echoing, other = buses(udp_spec), buses(udp_spec, receive_own_messages=True), buses(udp_spec)
    ping = can.Message(arbitration_id=0x10, is_extended_id=False, data=b"p")
    plain.send(ping)
    assert same_frame(echoing.recv(1.0), ping)
    assert same_frame(other.recv(1.0), ping)
    assert plain.recv(0.2) is None  # its own frame was dropped
    if sys.platform == "linux":      # ... in the kernel: it never reached the receiving socket to wake a reader
        plain.send(ping)
        assert same_frame(other.recv(1.0), ping)
        assert select.select([plain.sockets[0]], [], [], 0.2)[0] == []
        assert select.select([echoing.sockets[0]], [], [], 1.0)[0] != []     # which an echoing bus keeps
        assert same_frame(echoing.recv(1.0), ping)

    pong = can.Message(arbitration_id=0x11, is_extended_id=False, data=b"q")
    echoing.send(pong)
    own = echoing.recv(1.0)
    assert same_frame(own, pong) and not own.is_rx  # marked as SocketCAN marks echoes
    assert same_frame(plain.recv(1.0), pong) and plain.recv(0.2) is None


def _igmp_devices(group: str) -> list[str]:
    """Interfaces on which some socket of this host joined ``group``."""
    wanted = "%08X" % struct.unpack("<I", socket.inet_aton(group))[0]
    devices, device = [], None
    with open("/proc/net/igmp") as table:
        for line in table:
            if not line.startswith("\t"):
                device = line.split()[1] if line[0].isdigit() else None
            elif line.split()[0] == wanted:
                devices.append(device)
    return devices


def test_udp_sockets_are_pinned_to_loopback(buses, udp_spec):
    group, port = group_port(udp_spec)
    rx, tx = buses(udp_spec).sockets
    for sock in (rx, tx):
        assert sock.getsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, 4) == socket.inet_aton("127.0.0.1")
        assert sock.getsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL) == 0
        assert sock.getsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP) == 1
        assert sock.family == socket.AF_INET
    assert rx.getsockname() == (group, port)
    assert tx.getsockname()[0] == "127.0.0.1"
    assert _igmp_devices(group) == ["lo"]


SNIFFER_BUFFER = 8 << 20     # the sniffer sees every test's traffic on every interface: room for a busy moment


def _packet_socket() -> socket.socket:
    eth_p_all = 0x0003
    try:
        sock = socket.socket(socket.AF_PACKET, socket.SOCK_DGRAM, socket.htons(eth_p_all))
    except (AttributeError, PermissionError) as error:
        pytest.skip(f"cannot watch every interface ({error}): needs Linux packet sockets and CAP_NET_RAW")
    try:
        sock.setsockopt(socket.SOL_SOCKET, getattr(socket, "SO_RCVBUFFORCE", 33), SNIFFER_BUFFER)  # beyond rmem_max
    except OSError:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, SNIFFER_BUFFER)
    return sock


def _interfaces_carrying(sniffer: socket.socket, group: str, port: int) -> Counter:
    seen: Counter = Counter()
    while True:
        try:
            packet, (ifname, *_) = sniffer.recvfrom(65535)
        except BlockingIOError:
            return seen
        head = (packet[0] & 0x0F) * 4
        if (packet[0] >> 4 == 4 and packet[9] == socket.IPPROTO_UDP
                and packet[16:20] == socket.inet_aton(group)
                and int.from_bytes(packet[head + 2:head + 4], "big") == port):
            seen[ifname] += 1


def test_udp_no_packet_leaves_loopback(buses, udp_spec):
    """Every frame sent is looked for on every interface. The sniffer is drained after each frame, and a round of
    20 is sent again (up to 5 rounds) while it has seen none: other tests' traffic in parallel can overrun a packet
    socket, which loses packets but never puts ours on another interface."""
    group, port = group_port(udp_spec)
    seen: Counter = Counter()
    with _packet_socket() as sniffer:
        sniffer.setblocking(False)
        tx, rx = buses(udp_spec), buses(udp_spec)
        for _ in range(5):
            for seq in range(20):
                tx.send(can.Message(arbitration_id=seq, is_extended_id=False, data=b"x"))
                seen += _interfaces_carrying(sniffer, group, port)
            assert all(rx.recv(2.0) is not None for _ in range(20))
            seen += _interfaces_carrying(sniffer, group, port)
            if seen:
                break
    assert seen, "the packet socket saw none of the frames: the check proves nothing"
    assert set(seen) == {"lo"}, seen


@pytest.mark.parametrize("channel", ["ff15::1", "10.0.0.1", "not-an-address"])
def test_udp_loopback_rejects_non_ipv4_multicast_channel(channel):
    with pytest.raises(ValueError, match="IPv4 multicast group"):
        can.Bus(interface="udp_loopback", channel=channel, port=DEFAULT_PORT)


# --- specs ------------------------------------------------------------------

@pytest.mark.parametrize("spec", [
    "", "can0", "socketcan", "socketcan:", "virtual:a:b", "auto:x", "udp:239.1.1.1",
    "udp:10.0.0.1:4000", "udp:ff15::1:4000", "udp:239.1.1.1:70000", "udp:239.1.1.1:x",
])
def test_bad_spec_names_it_and_lists_accepted_forms(spec):
    with pytest.raises(SpecError) as caught:
        open_bus(spec)
    message = str(caught.value)
    assert repr(spec) in message
    assert all(form in message for form in SPEC_FORMS)


def test_auto_picks_udp_loopback_without_vcan(no_can_config):
    ok, why = vcan_ready()
    if ok:
        pytest.skip("this host has vcan0, so auto picks socketcan (see the vcan tests)")
    bus, description = open_bus("auto", node="plant")
    try:
        assert isinstance(bus, UdpLoopbackBus)
        assert description == describe_auto("plant")
        assert description == (f"plant: udp_loopback {DEFAULT_GROUP}:{DEFAULT_PORT} "
                               f"(auto: no python-can configuration, {why})")
    finally:
        bus.shutdown()


def test_auto_and_config_follow_python_can_configuration(no_can_config, monkeypatch, buses):
    monkeypatch.setenv("CAN_INTERFACE", "virtual")
    monkeypatch.setenv("CAN_CHANNEL", "from-config")
    assert describe_auto() == "virtual from-config (auto: python-can's configuration names it)"
    assert isinstance(buses("auto"), can.interfaces.virtual.VirtualBus)
    assert isinstance(buses("config"), can.interfaces.virtual.VirtualBus)


def test_node_reads_its_own_config_context(no_can_config, monkeypatch):
    monkeypatch.setenv("CAN_INTERFACE_ecu", "virtual")
    monkeypatch.setenv("CAN_CHANNEL_ecu", "ecu-side")
    assert describe_auto("ecu").startswith("ecu: virtual ecu-side (auto:")
    assert "virtual" not in describe_auto("plant")


def test_config_spec_without_configuration_is_an_error(no_can_config):
    with pytest.raises(SpecError, match="names no interface"):
        open_bus("config")


def test_virtual_spec_connects_buses_in_one_process(buses):
    tx, rx = buses("virtual:t"), buses("virtual:t")
    tx.send(CLASSIC[1])
    assert same_frame(rx.recv(1.0), CLASSIC[1])
    assert tx.recv(0.1) is None


# --- socketcan on vcan0 (in the vcan VM when the host has none) -------------

@pytest.mark.vcan
def test_socketcan_round_trip_on_vcan0(buses):
    tx, rx = buses("socketcan:vcan0"), buses("socketcan:vcan0")
    for frame in CLASSIC:
        tx.send(frame)
    for frame in CLASSIC:
        got = rx.recv(2.0)
        assert same_frame(got, frame), (got, frame)
    assert tx.recv(0.2) is None  # the kernel keeps a socket's own frames from it


@pytest.mark.vcan
def test_socketcan_filters_apply_in_kernel(buses):
    wanted = {"can_id": 0x123, "can_mask": 0x7FF, "extended": False}
    only = buses("socketcan:vcan0", can_filters=[wanted])
    tx = buses("socketcan:vcan0")
    raw = only.socket.getsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, 8)
    assert struct.unpack("=II", raw)[0] == 0x123  # installed in the kernel socket
    for can_id, extended in [(0x122, False), (0x123, False), (0x124, False), (0x123, True)]:
        tx.send(can.Message(arbitration_id=can_id, is_extended_id=extended, data=b"f"))
    got = []
    while (msg := only.recv(0.5)) is not None:
        got.append((msg.arbitration_id, msg.is_extended_id))
    assert got == [(0x123, False)]


@pytest.mark.vcan
def test_auto_picks_vcan0_when_up(no_can_config, buses):
    assert describe_auto() == "socketcan vcan0 (auto: vcan0 is up)"
    assert isinstance(buses("auto"), can.interfaces.socketcan.SocketcanBus)
