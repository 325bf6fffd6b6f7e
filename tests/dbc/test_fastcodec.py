"""The generated codec (dbc.fastcodec) against cantools, its reference: every message of the DBC, every signal,
on random frames, on each signal's raw limits and signs, and on physical values between raw steps."""
import random

import pytest

from dbc.codec import load_database
from dbc.fastcodec import codec_for, generate, supported

DB = load_database()
MESSAGES = list(DB.messages)


def raw_ends(s):
    return ((-(1 << s.length - 1), (1 << s.length - 1) - 1) if s.is_signed else (0, (1 << s.length) - 1))


def cantools_decode(m, data):
    return m.decode(data, decode_choices=False, scaling=True)


def same(a: dict, b: dict) -> bool:
    """Equal values of equal types (so 1.0 is not 1)."""
    return a.keys() == b.keys() and all(type(a[k]) is type(b[k]) and repr(a[k]) == repr(b[k]) for k in a)


def test_every_message_of_the_dbc_is_generated():
    assert all(supported(m) for m in MESSAGES)
    assert all(codec_for(m).generated for m in MESSAGES)
    assert "def decode_ESC_Dynamics(data):" in generate(DB.get_message_by_name("ESC_Dynamics"))


@pytest.mark.parametrize("m", MESSAGES, ids=lambda m: m.name)
def test_decode_is_bit_exact_on_random_frames(m):
    rng = random.Random(m.frame_id)
    codec = codec_for(m)                        # every signal, the E2E ones too
    for _ in range(3000):
        data = bytes(rng.getrandbits(8) for _ in range(m.length))
        assert same(codec.decode(data), cantools_decode(m, data)), data.hex()


@pytest.mark.parametrize("m", MESSAGES, ids=lambda m: m.name)
def test_encode_is_bit_exact_on_limits_signs_and_between_steps(m):
    rng = random.Random(m.frame_id + 1)
    skip = tuple(s.name for s in m.signals if s.name.endswith(("_CRC", "_Counter")))
    codec = codec_for(m, skip=skip)
    for k in range(3000):
        values = {}
        for s in m.signals:
            lo, hi = raw_ends(s)
            raw = (lo, hi, 0, -1 if s.is_signed else 1, rng.randint(lo, hi))[k % 5 if k < 5 * 20 else 4]
            value = raw * s.scale + s.offset
            if k % 3 == 0:                                  # between raw steps: the rounding must agree
                value += rng.uniform(-0.5, 0.5) * s.scale * 0.999
            values[s.name] = value
        want = bytes(m.encode({**values, **dict.fromkeys(skip, 0)}, scaling=True, padding=False, strict=False))
        assert codec.encode({k: v for k, v in values.items() if k not in skip}) == want, values
        assert same(codec.decode(want), {k: v for k, v in cantools_decode(m, want).items() if k not in skip})


def test_skipped_signals_are_left_out_of_decode():
    m = DB.get_message_by_name("ESC_Dynamics")
    codec = codec_for(m, skip=("ESC_Dynamics_CRC", "ESC_Dynamics_Counter"))
    got = codec.decode(bytes(8))
    assert "ESC_Dynamics_CRC" not in got and "YawRate" in got


OFFSETS_DBC = '''VERSION ""
BU_: A
BO_ 256 Offsets: 8 A
 SG_ Temp : 0|8@1+ (0.5,-40) [-40|87.5] "degC" A
 SG_ Gear : 8|4@1+ (2,10) [10|40] "" A
 SG_ Torque : 12|12@1- (0.25,-100) [-612|411.75] "Nm" A
 SG_ Plain : 24|16@1- (0.1,0) [-3276.8|3276.7] "" A
'''


def test_offsets_and_integer_scales_are_bit_exact():
    """Signals this project's DBC does not have (an offset, an integer scale with an offset): generated all the
    same, and equal to cantools on limits, between steps and on -0.0."""
    import cantools
    m = cantools.database.load_string(OFFSETS_DBC, database_format="dbc").get_message_by_name("Offsets")
    codec = codec_for(m)
    assert codec.generated
    rng = random.Random(7)
    for k in range(3000):
        values = {}
        for s in m.signals:
            lo, hi = raw_ends(s)
            raw = (lo, hi, 0, rng.randint(lo, hi))[k % 4]
            value = raw * s.scale + s.offset
            if k % 3 == 0:
                value += rng.uniform(-0.5, 0.5) * s.scale * 0.999
            values[s.name] = -0.0 if k == 7 and s.offset == 0 else value
        want = bytes(m.encode(values, scaling=True, padding=False, strict=False))
        assert codec.encode(values) == want, values
        assert same(codec.decode(want), cantools_decode(m, want))
