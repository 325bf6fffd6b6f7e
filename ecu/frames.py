"""The ECU's side of the wire: sensor frames to conditioned inputs, outputs to command frames.

Only the shared codec touches bytes, and only the wire table (ecu.wire) knows which signal carries what. A sensor
message that is missing beyond its DBC timeout, or whose quality signal is not all-valid, makes the inputs
invalid; a frame that fails its CRC or sequence check is ignored (and flagged), so the last good values stand
until the timeout.
"""
from __future__ import annotations

import math

from common.wheels import WHEELS
from dbc.codec import Packer, Parser, load_database
from dbc.schedule import Schedule
from dbc.secoc import Signer, Verifier, auth_specs
from dbc.wire import ECHOED_FRAME

from .modes import mode_index
from .signals import Inputs, Outputs
from .wire import SENSORS, WIRE

ERROR_COUNTERS = ("crc_errors", "wrong_sequence", "wrong_length", "repeated")
WHEEL_FIELDS = tuple(f"wheel_speed_{w}" for w in WHEELS)


class EcuFrames:
    def __init__(self, mode: str, key: bytes | None = None):
        """`key`: the run's SecOC key (dbc.secoc), as PlantFrames."""
        self.mode = mode
        self.mode_index = mode_index(mode)
        self.packer = Packer("ECU")
        self.parser = Parser("ECU")
        specs = auth_specs(load_database())
        self.auth_names = {s.name for s in specs.values()}
        self.schedule = Schedule(self.packer, exclude=self.auth_names)
        self.signer = Signer(key, specs["ECU"], self.packer) if key is not None else None
        self.verifier = Verifier(key, specs["PLANT"], load_database()) if key is not None else None
        self.trigger_id = specs["PLANT"].frame_id if key is not None else None     # a cycle's last frame
        self._errors_seen = 0

    def feed(self, arbitration_id: int, data: bytes, t: float) -> list[str]:
        """The names of the messages accepted by this frame's arrival (see PlantFrames.feed)."""
        if self.verifier is None:
            name = self.parser.feed(arbitration_id, data, t)
            return [name] if name is not None else []
        return [n for fid, d, ta in self.verifier.admit(arbitration_id, data, t)
                if (n := self.parser.feed(fid, d, ta)) is not None]

    def health(self) -> dict:
        """The parser's counters and, with SecOC, the verifier's (dbc.secoc.COUNTERS)."""
        return {**self.parser.health(), **(self.verifier.stats if self.verifier else {})}

    def auth_status(self) -> dict:
        """Whether frames are authenticated, and when the first one failed (None: never)."""
        v = self.verifier
        return {"on": v is not None, "first_failure_s": v.first_failure_s if v else None}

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

    def values(self, name: str, o: Outputs) -> dict:
        """DBC values of a frame the ECU sends."""
        return WIRE.encode(name, {**o.fields(), "mode": self.mode_index})

    def command_frames(self, o: Outputs, t: float) -> list[tuple[int, bytes]]:
        """The frames due at t, followed by their authenticator."""
        frames = [self.packer.encode(n, self.values(n, o)) for n in self.schedule.due(t)]
        return frames + [self.signer.sign(frames, t)] if self.signer is not None and frames else frames
