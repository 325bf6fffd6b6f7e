"""The ECU's side of the wire: sensor frames to conditioned inputs, outputs to command frames.

Only the shared codec touches bytes, and only the wire table (ecu.wire) knows which signal carries what. A sensor
message that is missing beyond its DBC timeout, or whose quality signal is not all-valid, makes the inputs
invalid; a frame that fails its CRC or sequence check is ignored (and flagged), so the last good values stand
until the timeout.
"""
from __future__ import annotations

import math

import numpy as np

from common.wheels import WHEELS
from dbc.codec import Packer, Parser, load_database
from dbc.compiled import CompiledFrames
from dbc.schedule import Schedule
from dbc.secoc import Endpoint
from dbc.wire import ECHOED_FRAME

from .modes import mode_index
from .signals import LOG_NAMES, Inputs, Outputs
from .wire import SENSORS, WIRE

# the log quantities a frame carries (the others are for ecu.csv and the recording only)
WIRE_LOG_NAMES = tuple(n for n in LOG_NAMES if any(n in WIRE.fields(m) for m in WIRE.messages()))

ERROR_COUNTERS = ("crc_errors", "wrong_sequence", "wrong_length", "repeated")
WHEEL_FIELDS = tuple(f"wheel_speed_{w}" for w in WHEELS)


class EcuFrames:
    def __init__(self, mode: str, key: bytes | None = None):
        """`key`: the run's SecOC key (dbc.secoc), as PlantFrames."""
        self.mode = mode
        self.mode_index = mode_index(mode)
        self.packer = Packer("ECU")
        self.parser = Parser("ECU")
        self.auth = Endpoint("ECU", "PLANT", key, self.packer, self.parser, load_database())
        self.schedule = Schedule(self.packer, exclude=self.auth.auth_names)
        self._errors_seen = 0
        sent = list(self.schedule.cycle)
        # the vector the commands are packed from in compiled code: every field the sent frames carry
        self.fields = tuple(dict.fromkeys(f for m in sent for f in WIRE.fields(m)))
        self.compiled = CompiledFrames.of(self.packer, WIRE, sent, self.fields)

    def feed(self, arbitration_id: int, data: bytes, t: float) -> list[str]:
        """The messages this frame makes accepted (dbc.secoc.Endpoint.feed; a bus message: its feed_message)."""
        return self.auth.feed(arbitration_id, data, t)

    def _new_errors(self) -> bool:
        total = self.parser.total(*ERROR_COUNTERS)
        new = total > self._errors_seen
        self._errors_seen = total
        return new

    def sensors_valid(self, t: float) -> bool:
        """Every sensor message has a frame within its timeout at t."""
        return all(self.parser.is_valid(n, t) for n in SENSORS)

    def inputs(self, t: float) -> Inputs:
        p = self.parser
        p.check_timeouts(t)
        timeout = not self.sensors_valid(t)
        e2e = self._new_errors()
        if timeout:
            nan = math.nan
            return Inputs(t, (nan,) * 4, nan, nan, nan, nan, nan, 0, True, e2e)
        v: dict[str, float] = {}
        invalid: set[str] = set()
        for name in SENSORS:
            frame = p.values(name)
            v.update(WIRE.decode(name, frame))
            invalid |= WIRE.invalid(name, frame)
        for f in invalid:
            v[f] = math.nan                 # a value its own sensor disowns is no value
        return Inputs(t, tuple(v[f] for f in WHEEL_FIELDS), v["yaw_rate"], v["lat_accel"], v["long_accel"],
                      v["handwheel"], v["master_pressure"], p.counter(ECHOED_FRAME) or 0, False, e2e,
                      frozenset(invalid))

    def _quantities(self, o: Outputs) -> dict:
        """What the ECU's frames carry, by field name (WIRE.encode takes each frame's own from it)."""
        return {**o.fields(WIRE_LOG_NAMES), "mode": self.mode_index}

    def command_frames(self, o: Outputs, t: float) -> list[tuple[int, bytes]]:
        """The frames due at t, followed by their authenticator (the outputs' quantities gathered once); packed in
        compiled code where the plan allows (dbc.compiled), the same bytes as `encoded_frames`."""
        due = self.schedule.due(t)
        if not due:
            return []
        q = self._quantities(o)
        if self.compiled is not None and self.compiled.handles(due, frozenset()):
            frames = self.compiled.frames(due, np.fromiter((q[f] for f in self.fields), float, len(self.fields)))
        else:
            frames = self.encoded_frames(due, q)
        return self.auth.signed(frames, t)

    def encoded_frames(self, names: list[str], q: dict) -> list[tuple[int, bytes]]:
        """The frames `names` through the codec's Python path (Packer.encode of the wire's values)."""
        return [self.packer.encode(n, WIRE.encode(n, q)) for n in names]
