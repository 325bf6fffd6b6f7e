import random

import pytest

from dbc.busload import (
    count_stuff_bits,
    crc15_can,
    dbc_bus_load,
    frame_bits_exact,
    frame_bits_worst_case,
    observed_bus_load,
    stuffed_region,
)
from dbc.codec import Packer, load_database


def bits_of(data: bytes) -> list[int]:
    return [(b >> i) & 1 for b in data for i in range(7, -1, -1)]


def crc15_by_division(bits: list[int]) -> int:
    """Remainder of bits * x^15 divided by the CAN generator polynomial."""
    generator = (1 << 15) | 0x4599  # x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1
    value = int("".join(map(str, bits)) or "0", 2) << 15
    while value.bit_length() > 15:
        value ^= generator << (value.bit_length() - 16)
    return value


def davis(n: int, extended: bool = False) -> int:
    """Davis et al. 2007: 47 + 8n + floor((34 + 8n - 1) / 4) bits, extended 67 + 8n + floor((54 + 8n - 1) / 4)."""
    fixed, stuffed = (67, 54) if extended else (47, 34)
    return fixed + 8 * n + (stuffed + 8 * n - 1) // 4


def test_worst_case_formula():
    for n in range(9):
        assert frame_bits_worst_case(n) == davis(n), n
        assert frame_bits_worst_case(n, extended=True) == davis(n, extended=True), n
    # the usual figures: 135 bits for 8 data bytes, 160 extended; 55 and 80 for none
    assert (frame_bits_worst_case(8), frame_bits_worst_case(0)) == (135, 55)
    assert (frame_bits_worst_case(8, extended=True), frame_bits_worst_case(0, extended=True)) == (160, 80)


def test_crc15_check_value():
    assert crc15_can(bits_of(b"123456789")) == 0x059E


def test_crc15_matches_polynomial_division():
    rng = random.Random(5)
    for _ in range(200):
        bits = [rng.getrandbits(1) for _ in range(rng.randint(1, 100))]
        assert crc15_can(bits) == crc15_by_division(bits)


def test_stuff_bits_hand_sequences():
    assert count_stuff_bits([0, 0, 0, 0]) == 0
    assert count_stuff_bits([0] * 5) == 1
    assert count_stuff_bits([0] * 10) == 2  # 00000s00000s, s = 1
    # the stuff bit (1) after five zeros plus four ones makes another run of five
    assert count_stuff_bits([0] * 5 + [1] * 4) == 2
    assert count_stuff_bits([0] * 5 + [1] * 3) == 1
    assert count_stuff_bits([0, 1] * 20) == 0


def test_exact_bits_all_zero_frame():
    # ID 0, DLC 0: SOF..DLC is 19 zeros and the CRC of zeros is 0, so the
    # stuffed region is 34 zeros -> a stuff bit after every 5th: 6 bits.
    # 34 + 6 + 13 (delimiter, ACK, EOF, intermission) = 53
    assert stuffed_region(0, b"") == [0] * 34
    assert frame_bits_exact(0, b"") == 53


def test_exact_bits_id_7ff():
    # ID 0x7FF, DLC 0: 0 11111s 11111s 1 00000s 00 + CRC 0x272F
    # (010011100101111, no run of five) -> 3 stuff bits; 34 + 3 + 13 = 50
    region = stuffed_region(0x7FF, b"")
    assert region[-15:] == [int(c) for c in "010011100101111"]
    assert crc15_can(region[:-15]) == crc15_by_division(region[:-15]) == 0x272F
    assert frame_bits_exact(0x7FF, b"") == 50


def test_extended_region_length():
    assert len(stuffed_region(0x1ABCDE, bytes(3), extended=True)) == 54 + 24


@pytest.mark.parametrize("extended", [False, True])
def test_exact_within_bounds_random(extended):
    rng = random.Random(11)
    id_bits = 29 if extended else 11
    for _ in range(2000):
        n = rng.randint(0, 8)
        fid, data = rng.getrandbits(id_bits), rng.randbytes(n)
        exact = frame_bits_exact(fid, data, extended)
        unstuffed = (67 if extended else 47) + 8 * n
        assert unstuffed <= exact <= frame_bits_worst_case(n, extended)


def test_invalid_frames_raise():
    with pytest.raises(ValueError):
        frame_bits_exact(0x100, bytes(9))
    with pytest.raises(ValueError):
        frame_bits_exact(0x800, b"")


def test_dbc_bus_load_by_hand():
    db = load_database()
    # 9 messages, all DLC 8 (135 bits worst case): eight every 10 ms (the two SecOC authenticators among them),
    # ECU_Status every 20 ms
    expected = (8 * 135 / 0.010 + 1 * 135 / 0.020) / 500_000
    load = dbc_bus_load(db)
    assert load["total"] < 0.40                      # the design limit, reported before the exact figure
    assert load["bitrate"] == 500_000
    assert len(load["messages"]) == 9
    assert load["total"] == pytest.approx(expected)  # 22.95 %
    assert load["messages"]["ECU_Status"]["load"] == pytest.approx(135 / 0.020 / 500_000)
    assert dbc_bus_load(db, bitrate=250_000)["total"] == pytest.approx(2 * expected)


def test_observed_load_of_one_second_schedule():
    frames = []
    for node in ("PLANT", "ECU"):
        packer = Packer(node)
        for name, fid, period in packer.messages():
            for _ in range(round(1.0 / period)):
                frames.append((*packer.encode(name, {}), False))
    observed = observed_bus_load(frames, 1.0, 500_000)
    assert observed["frames"] == 8 * 100 + 50
    assert observed["bits"] >= 650 * 111  # unstuffed length of an 8-byte frame
    assert observed["load"] <= dbc_bus_load()["total"]
