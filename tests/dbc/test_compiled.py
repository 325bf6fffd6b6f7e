"""Frames packed in compiled code (dbc.compiled, dbc.frame_kernel, from dbc.vectorpack's plan) against the codec's
Python path (Packer.encode of the wire's values) byte for byte, counters and clamp counts included: the plant's
sensor frames on random readings with out-of-range, infinite and NaN values and invalid sensors, the ECU's
commands on random outputs; and decoded by cantools to the values sent."""
import random

import numpy as np
import pytest

from dbc.codec import load_database
from dbc.vectorpack import plan_for
from plant_sim import layout as L
from plant_sim.frames import PACKED_FIELDS, SENSOR_SLOTS, PlantFrames
from ecu.frames import EcuFrames
from plant_sim.wire import WIRE


def pair(key):
    compiled, python = PlantFrames(key), PlantFrames(key)
    python.compiled = None
    assert compiled.compiled is not None
    return compiled, python


@pytest.mark.parametrize("key", [None, bytes(range(16))], ids=["plain", "secoc"])
def test_compiled_frames_are_the_codecs(key):
    compiled, python = pair(key)
    rng, pick = np.random.default_rng(3), random.Random(3)
    slots = list(SENSOR_SLOTS)
    for k in range(3000):
        reading = rng.normal(0, 30, L.N_SENSORS) * rng.choice([0.01, 1, 100, 1e4], L.N_SENSORS)
        if k % 7 == 0:
            reading[rng.integers(L.N_SENSORS)] = np.nan
        if k % 11 == 0:
            reading[rng.integers(L.N_SENSORS)] = -np.inf
        invalid = frozenset(pick.sample(slots, pick.randint(1, 3))) if k % 3 == 0 else frozenset()
        t = k * 0.005                                     # every other call finds nothing due
        assert compiled.sensor_frames(reading, t, invalid) == python.sensor_frames(reading, t, invalid), k
    assert compiled.packer.clamped == python.packer.clamped and sum(compiled.packer.clamped.values()) > 1000
    assert compiled.dyn_counter == python.dyn_counter
    # the packer's counters are the compiled frames' too: the end frame continues them
    assert compiled.end_frames(20.0) == python.end_frames(20.0)


def test_cantools_decodes_the_values_sent():
    frames = PlantFrames()
    db = load_database()
    rng = np.random.default_rng(5)
    for k in range(300):
        reading = np.abs(rng.normal(0, 1, L.N_SENSORS))           # within every signal's range
        reading[L.S_BRAKE_SWITCH] = k % 2
        t = k * 0.01
        q = frames._quantities(reading, t)
        for fid, data in frames.sensor_frames(reading, t):
            m = db.get_message_by_frame_id(fid)
            decoded = m.decode(data, decode_choices=False)
            for signal, value in WIRE.encode(m.name, q).items():
                assert decoded[signal] == pytest.approx(value, abs=m.get_signal_by_name(signal).scale / 2 + 1e-9)


def test_a_field_outside_the_vector_keeps_the_python_path():
    frames = PlantFrames()
    names = list(frames.compiled.plan.names)
    assert plan_for(frames.packer, WIRE, names, list(PACKED_FIELDS)) is not None
    assert plan_for(frames.packer, WIRE, names, [f for f in PACKED_FIELDS if f != "yaw_rate"]) is None


@pytest.mark.parametrize("key", [None, bytes(range(16))], ids=["plain", "secoc"])
def test_compiled_commands_are_the_codecs(key):
    ecu = EcuFrames("integrated", key)
    compiled, fields = ecu.compiled, ecu.fields
    assert compiled is not None
    python = EcuFrames("integrated", key)
    names = list(compiled.plan.names)
    rng = np.random.default_rng(7)
    for k in range(3000):
        q = rng.normal(0, 1, len(fields)) * rng.choice([0.1, 10, 1e3, 1e6], len(fields))
        if k % 5 == 0:
            q[rng.integers(len(fields))] = np.nan
        values = dict(zip(fields, q.tolist()))
        assert compiled.frames(names, q) == python.encoded_frames(names, values), k
    assert ecu.packer.clamped == python.packer.clamped and sum(ecu.packer.clamped.values()) > 1000
    assert ecu.packer._counters == python.packer._counters
