import random

import pytest

from dbc.e2e import (
    MAX_DELTA_COUNTER,
    P02Status,
    check,
    classify_delta,
    crc8_h2f,
    delta_counter,
    parse_data_id_list,
    protect,
)

IDS = tuple(range(0x90, 0xA0))


def test_check_value():
    assert crc8_h2f(b"123456789") == 0xDF


@pytest.mark.parametrize("data, crc", [
    # example results of Crc_CalculateCRC8H2F in the AUTOSAR CRC library spec
    ("00000000", 0x12), ("F20183", 0xC2), ("0FAA0055", 0xC6), ("00FF5511", 0x77),
    ("332255AABBCCDDEEFF", 0x11), ("926B55", 0x33), ("FFFFFFFF", 0x6C),
])
def test_autosar_examples(data, crc):
    assert crc8_h2f(bytes.fromhex(data)) == crc


def test_magic_check():
    # appending the CRC leaves the fixed residue 0x42 (before the final XOR)
    rng = random.Random(1)
    for _ in range(200):
        data = rng.randbytes(rng.randint(1, 16))
        assert crc8_h2f(data + bytes([crc8_h2f(data)])) ^ 0xFF == 0x42


def test_chaining_with_start_value():
    a, b = b"\x01\x02\x03", b"\xAA\x55"
    assert crc8_h2f(b, start=crc8_h2f(a) ^ 0xFF) == crc8_h2f(a + b)


def test_protect_layout():
    data = bytearray(bytes.fromhex("00F0112233445566"))
    protect(data, 5, IDS)
    assert data[1] == 0xF5  # high nibble kept, counter in the low nibble
    assert data[0] == crc8_h2f(bytes(data[1:8]) + bytes([IDS[5]]))
    assert check(bytes(data), IDS) == (True, 5)


def test_every_single_bit_error_detected():
    data = protect(bytearray(range(8)), 3, IDS)
    for bit in range(64):
        bad = bytearray(data)
        bad[bit // 8] ^= 1 << (bit % 8)
        assert check(bytes(bad), IDS)[0] is False


def test_data_id_binds_the_message():
    data = bytes(protect(bytearray(8), 0, IDS))
    other = tuple(i ^ 0x01 for i in IDS)
    assert check(data, IDS)[0] and not check(data, other)[0]


def test_delta_counter_wraps():
    assert delta_counter(0, 15) == 1
    assert delta_counter(3, 3) == 0
    assert delta_counter(2, 15) == 3


def test_classify_delta_default():
    assert MAX_DELTA_COUNTER == 2
    assert classify_delta(0) is P02Status.REPEATED
    assert classify_delta(1) is P02Status.OK
    assert classify_delta(2) is P02Status.OKSOMELOST
    assert classify_delta(3) is P02Status.WRONGSEQUENCE
    assert classify_delta(15) is P02Status.WRONGSEQUENCE


def test_classify_delta_wide_window():
    assert classify_delta(14, max_delta_counter=14) is P02Status.OKSOMELOST
    assert classify_delta(15, max_delta_counter=14) is P02Status.WRONGSEQUENCE
    assert classify_delta(2, max_delta_counter=1) is P02Status.WRONGSEQUENCE


def test_parse_data_id_list():
    text = ",".join(f"0x{i:02X}" for i in IDS)
    assert parse_data_id_list(text) == IDS
    with pytest.raises(ValueError):
        parse_data_id_list("0x01,0x02")
    with pytest.raises(ValueError):
        parse_data_id_list(",".join(["0x100"] * 16))
