"""The plant's side of the wire: sensor readings to DBC frames, command frames to actuator requests.

Only the shared codec touches bytes, and only the wire table (plant_sim.wire) knows which signal carries what.
If a command stops arriving (beyond its DBC timeout), the inputs it sets fall back safely (each actuator says to
what: no corrective angle, so the AFS actuator ramps back at its rate limit, and no ESP pressure); the driver's
pedal acts on the brakes directly and is unaffected.
"""
from __future__ import annotations

import math

import numpy as np

from dbc.codec import Packer, Parser, frame_id, load_database
from dbc.schedule import Schedule
from dbc.secoc import Endpoint
from dbc.compiled import CompiledFrames
from dbc.wire import ECHOED_FRAME, TIME_FRAME

from . import layout as L
from .wire import SAFE_INPUTS, WIRE

SENSOR_SLOTS = dict(zip(L.SENSORS.slot_names(), range(L.N_SENSORS)))
# the vector the sensor frames are packed from: the reading, then the clock (sensor_frames fills it in this order)
PACKED_FIELDS = (*SENSOR_SLOTS, "sim_time", "running")
ECHO_ID = frame_id(ECHOED_FRAME)
INPUT_SLOTS = dict(zip(L.INPUT.slot_names(), range(L.N_INPUT)))


class PlantFrames:
    def __init__(self, key: bytes | None = None, limits: dict[str, tuple[float, float]] | None = None):
        """`key`: the run's SecOC key (dbc.secoc): the plant's frames are authenticated and the ECU's acted on only
        once authenticated; None: neither (a device without SecOC). `limits`: each commanded input's range
        (plant_sim.actuators.request_limits): a command asking outside it is refused and counted (out_of_range),
        not clamped."""
        # each slot's range with a thousandth of it spare, for the wire's rounding
        self.bounds = {slot: (lo - 1e-3 * (hi - lo), hi + 1e-3 * (hi - lo))
                       for slot, (lo, hi) in (limits or {}).items()}
        self.packer = Packer("PLANT")
        self.parser = Parser("PLANT", accept=self.within_limits if limits else None)
        self.auth = Endpoint("PLANT", "ECU", key, self.packer, self.parser, load_database())
        self.schedule = Schedule(self.packer, exclude=self.auth.auth_names)
        self.dyn_counter: int | None = None
        self.commands = [m for m in WIRE.messages() if m in {n for n, _, _ in self.parser.messages()}]
        self.compiled = CompiledFrames.of(self.packer, WIRE, list(self.schedule.cycle), PACKED_FIELDS)
        self._q = np.zeros(len(PACKED_FIELDS))

    def values(self, name: str, reading, t: float, running: bool = True, invalid: frozenset = frozenset()) -> dict:
        """DBC values of a frame the plant sends, from a sensor reading (layout.SENSORS) at time t; the quality
        bits of the slots in `invalid` cleared."""
        return WIRE.encode_with(name, self._quantities(reading, t, running), invalid)

    @staticmethod
    def _quantities(reading, t: float, running: bool = True) -> dict:
        fields = {"sim_time": t, "running": 1 if running else 0}
        fields.update((slot, reading[i]) for slot, i in SENSOR_SLOTS.items())
        return fields

    def sensor_frames(self, reading, t: float, invalid: frozenset = frozenset()) -> list[tuple[int, bytes]]:
        """The frames due at t, encoded (the slots in `invalid` reported invalid by their quality bits); the
        time frame goes last so a receiver knows the set is complete. Packed in compiled code where the plan
        allows (dbc.compiled), the same bytes as `encoded_frames`."""
        names = sorted(self.schedule.due(t), key=lambda n: n == TIME_FRAME)
        if self.compiled is not None and self.compiled.handles(names, invalid):
            q, n = self._q, L.N_SENSORS
            q[:n] = reading
            q[n], q[n + 1] = t, 1.0
            out = self.compiled.frames(names, q, invalid)
        else:
            out = self.encoded_frames(names, reading, t, invalid)
        for fid, data in out:
            if fid == ECHO_ID:
                self.dyn_counter = data[1] & 0x0F
        return self.auth.signed(out, t)

    def encoded_frames(self, names: list[str], reading, t: float, invalid: frozenset) -> list[tuple[int, bytes]]:
        """The frames `names` through the codec's Python path (Packer.encode of the wire's values)."""
        q = self._quantities(reading, t) if names else {}       # gathered once for every frame
        return [self.packer.encode(name, WIRE.encode_with(name, q, invalid)) for name in names]

    def end_frames(self, t: float) -> list[tuple[int, bytes]]:
        """The time frame that tells the receivers the run is over (and its authenticator)."""
        frame = self.packer.encode(TIME_FRAME, WIRE.encode(TIME_FRAME, {"sim_time": t, "running": 0}))
        return self.auth.signed([frame], t)

    def feed(self, arbitration_id: int, data: bytes, t: float) -> list[str]:
        """The messages this frame makes accepted (dbc.secoc.Endpoint.feed; a bus message: its feed_message)."""
        return self.auth.feed(arbitration_id, data, t)

    def within_limits(self, name: str, values: dict) -> bool:
        """A command's values (DBC units) ask only what the actuators can do (`bounds`)."""
        if name not in self.commands:
            return True
        unbounded = (-math.inf, math.inf)
        for slot, v in WIRE.decode(name, values).items():
            lo, hi = self.bounds.get(slot, unbounded)
            if not lo <= v <= hi:
                return False
        return True

    def apply_requests(self, u, t: float) -> None:
        """The latest commands valid at t into the plant's inputs u (SI); a missing command's inputs get their
        safe values."""
        for slot, value in self.requests(t).items():
            u[INPUT_SLOTS[slot]] = value

    def requests(self, t: float) -> dict[str, float]:
        """The inputs the commands valid at t ask for, by slot name (their safe values without them)."""
        self.parser.check_timeouts(t)
        out = {}
        for name in self.commands:
            if self.parser.is_valid(name, t):
                out.update(WIRE.decode(name, self.parser.values(name)))
            else:
                out.update((f, SAFE_INPUTS[f]) for f in WIRE.fields(name))
        return out

