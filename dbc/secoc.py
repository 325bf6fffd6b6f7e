"""SecOC-style authentication of each node's frames (after AUTOSAR SecOC), on classic CAN: one authenticator frame
per sender per cycle, sent after the frames it covers.

The DBC declares it: a message with the attribute `SecOCCovers` (PLANT_Auth, ECU_Auth) is its sender's
authenticator and lists the messages it covers. Its payload: `Covered` (bit i: the i-th listed message is covered
this cycle), `Freshness` (the low 16 bits of the sender's freshness value) and `Mac`, the first 32 bits of
AES-128-CMAC (the `cryptography` package) over

    authenticator frame ID (2 bytes) | full freshness value (8 bytes) | per covered frame: ID (4), length (1), data

all big-endian. The freshness value is the sender's cycle index, round(t / cycle), made strictly increasing, so a
restarted node resumes above what it sent before and no clock has to be shared. A receiver holds the covered frames
until their authenticator arrives and acts on them only if it verifies. It tries the combinations of the frames it
holds, the likely genuine first (the alive counter that follows the last accepted frame's, not a copy of an
accepted frame, newest; the smallest rank sum first), evicts the least likely when too many are held, and keeps
them when an authenticator fails, so neither a forged or replayed frame nor a forged authenticator costs the
genuine ones. The freshness value must lie above the last accepted one by at most WINDOW cycles (a replay is not above it). E2E (CRC, counter) stays on every
frame: it is for random faults, the MAC for attackers. Keys: 128 bits, one per run, in a file of mode 0600.
"""
from __future__ import annotations

import functools
import hmac
import itertools
import os
import stat
import struct
from dataclasses import dataclass
from pathlib import Path

from cryptography.hazmat.primitives.ciphers import algorithms
from cryptography.hazmat.primitives.cmac import CMAC

from .codec import is_classic

KEY_BYTES = 16
MAC_BYTES = 4                   # truncated MAC on the wire (SecOC asks for at least 24 bits)
FRESHNESS_BITS = 16             # truncated freshness value on the wire
WINDOW = 1000                   # cycles a freshness value may lie ahead of the last accepted one (10 s)
HELD_PER_MESSAGE = 4            # frames of one message held until their authenticator (the newest)
MAX_TRIES = 64                  # combinations of held frames tried against one authenticator
RECENT = 16                     # accepted frames remembered per message (one alive-counter period)
COVERS_ATTRIBUTE = "SecOCCovers"
AUTH_ON = "SecOC: AES-128-CMAC truncated to 32 bits, 16-bit freshness, one authenticator per sender per cycle"
AUTH_OFF = "off (--no-auth): frames are not authenticated"
COUNTERS = ("auth_accepted", "auth_failed", "auth_stale", "auth_missing_frames", "unauthenticated_dropped")


# --- security events ----------------------------------------------------------------------------------------

SECURITY_KINDS = ("auth_failed", "auth_stale", "malformed", "out_of_range")   # what only an attacker (or a broken
BURST_FRAMES = 3                # node) sends; this many refused, each within BURST_GAP_S of the last, is an event
BURST_GAP_S = 0.1
MAX_EVENTS = 100


class Refusals:
    """A receiver's refused frames by kind, and their bursts as security events: at least BURST_FRAMES refused
    each within BURST_GAP_S of the one before (a lone random fault is no event). `take_new()` hands each event
    once, as it begins, for the node's event log."""

    def __init__(self):
        self.counts = dict.fromkeys(SECURITY_KINDS, 0)
        self.events: list[dict] = []
        self._open: dict | None = None
        self._new: list[dict] = []

    def add(self, kind: str, t: float) -> None:
        self.counts[kind] += 1
        ev = self._open
        if ev is not None and t - ev["last_s"] <= BURST_GAP_S:
            ev["frames"] += 1
            ev["last_s"] = t
            ev["kinds"][kind] = ev["kinds"].get(kind, 0) + 1
            if ev["frames"] == BURST_FRAMES and len(self.events) < MAX_EVENTS:
                self.events.append(ev)
                self._new.append(ev)
        else:
            self._open = {"first_s": t, "last_s": t, "frames": 1, "kinds": {kind: 1}}

    def take_new(self) -> list[dict]:
        new, self._new = self._new, []
        return new

    def summary(self) -> dict:
        return {"refused": dict(self.counts), "events": [dict(e, kinds=dict(e["kinds"])) for e in self.events]}


def event_text(node: str, ev: dict) -> str:
    kinds = ", ".join(f"{n} {k}" for k, n in ev["kinds"].items())
    return f"{node}: security event at t = {ev['first_s']:.3f} s: frames refused ({kinds}, a burst)"


# --- keys ---------------------------------------------------------------------------------------------------------

def generate_key(path: str | Path) -> Path:
    """A fresh random 128-bit key, written as hex into a new file of mode 0600 (an existing file is an error)."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        raise ValueError(f"key file {path}: exists already (a run's key is new)") from None
    with os.fdopen(fd, "w") as f:
        f.write(os.urandom(KEY_BYTES).hex() + "\n")
    return path


def load_key(path: str | Path) -> bytes:
    """The key in `path` (32 hex digits); a file others may read is refused."""
    path = Path(path)
    try:
        mode = path.stat().st_mode
        text = path.read_text().strip()
    except OSError as e:
        raise ValueError(f"key file {path}: {e.strerror or e}") from None
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ValueError(f"key file {path}: readable by others (mode {stat.S_IMODE(mode):o}); it must be 0600")
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise ValueError(f"key file {path}: expected {2 * KEY_BYTES} hex digits (a 128-bit key)")
    return key


# --- the MAC ------------------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=8)
def _keyed(key: bytes) -> CMAC:
    """A CMAC keyed once; each MAC starts from a copy of it instead of setting the AES cipher up again."""
    return CMAC(algorithms.AES(key))


def mac(key: bytes, auth_id: int, freshness: int, frames) -> bytes:
    """The truncated MAC of `frames` ((frame ID, data) in their covered order) at `freshness`."""
    parts = [struct.pack(">HQ", auth_id, freshness)]
    for fid, data in frames:
        parts += (struct.pack(">IB", fid, len(data)), bytes(data))
    c = _keyed(key).copy()
    c.update(b"".join(parts))          # one call into the library instead of two per frame
    return c.finalize()[:MAC_BYTES]


@dataclass(frozen=True)
class AuthSpec:
    """A sender's authenticator message, from the DBC."""
    name: str
    frame_id: int
    cycle_s: float
    covers: tuple[str, ...]
    cover_ids: tuple[int, ...]
    sender: str

    def signal(self, what: str) -> str:
        return f"{self.name}_{what}"


def auth_specs(db) -> dict[str, AuthSpec]:
    """Every authenticator in the DBC by its sender."""
    out = {}
    for m in db.messages:
        attr = m.dbc.attributes.get(COVERS_ATTRIBUTE) if m.dbc else None
        if attr is None or not attr.value:
            continue
        covers = tuple(n.strip() for n in attr.value.split(","))
        ids = tuple(db.get_message_by_name(n).frame_id for n in covers)
        for n in covers:
            if db.get_message_by_name(n).senders != m.senders:
                raise ValueError(f"{m.name}: covers {n}, which another node sends")
        out[m.senders[0]] = AuthSpec(m.name, m.frame_id, m.cycle_time / 1000.0, covers, ids, m.senders[0])
    return out


class Signer:
    """A sender's authenticator for each cycle's frames (encoded by the sender's Packer, E2E included)."""

    def __init__(self, key: bytes, spec: AuthSpec, packer):
        self.key, self.spec, self.packer = key, spec, packer
        self.freshness = -1
        self.sent = dict.fromkeys(spec.covers, 0)      # frames signed per covered message (what a receiver may accept)
        self._slot = {fid: i for i, fid in enumerate(spec.cover_ids)}     # frame ID -> its bit in Covered
        self._signals = tuple(spec.signal(k) for k in ("Covered", "Freshness", "Mac"))

    def sign(self, frames: list[tuple[int, bytes]], t: float) -> tuple[int, bytes]:
        spec, slot = self.spec, self._slot
        self.freshness = max(round(t / spec.cycle_s), self.freshness + 1)
        if len({fid for fid, _ in frames}) != len(frames):
            raise ValueError(f"{spec.name}: one authenticator covers one frame per message")
        order = sorted((slot[fid], fid, data) for fid, data in frames if fid in slot)     # the DBC's order
        mask = 0
        for i, _, _ in order:
            mask |= 1 << i
            self.sent[spec.covers[i]] += 1
        tag = mac(self.key, spec.frame_id, self.freshness, [(fid, data) for _, fid, data in order])
        covered, freshness, tag_signal = self._signals
        return self.packer.encode(spec.name, {covered: mask, freshness: self.freshness % (1 << FRESHNESS_BITS),
                                              tag_signal: int.from_bytes(tag, "big")})


def likely_combinations(choices: list[list]):
    """One element from each list (each ordered likely first), the combinations of the smallest rank sum first and
    at most MAX_TRIES of them: a forged frame ranked first for one message costs one try, not a whole sweep over
    the others."""
    if all(len(c) == 1 for c in choices):
        yield tuple(c[0] for c in choices)
        return
    ranks = sorted(itertools.product(*(range(len(c)) for c in choices)), key=sum)
    for r in ranks[:MAX_TRIES]:
        yield tuple(c[i] for c, i in zip(choices, r))


class Verifier:
    """A receiver's check of one sender's frames: holds the covered frames until their authenticator, and lets
    through only those it verifies (frames of other messages pass as they are)."""

    def __init__(self, key: bytes, spec: AuthSpec, db):
        self.key, self.spec = key, spec
        self.message = db.get_message_by_name(spec.name)
        self.held: dict[int, list[tuple[bytes, float]]] = {fid: [] for fid in spec.cover_ids}
        self.accepted: dict[int, list[bytes]] = {fid: [] for fid in spec.cover_ids}     # the last RECENT of each
        self.last: int | None = None
        self.stats = dict.fromkeys(COUNTERS, 0)
        self.first_failure_s: float | None = None
        self.refused = None                          # called with (kind, t) for a refused authenticator

    def admit(self, fid: int, data: bytes, t: float) -> list[tuple[int, bytes, float]]:
        """The frames to act on now, (ID, data, arrival time), in their covered order, the authenticator last."""
        held = self.held.get(fid)
        if held is not None:
            held.append((bytes(data), t))
            if len(held) > HELD_PER_MESSAGE:              # the least likely genuine one goes (not the oldest)
                held.remove(self._likely_first(fid)[-1])
                self.stats["unauthenticated_dropped"] += 1
            return []
        if fid != self.spec.frame_id:
            return [(fid, data, t)]
        frames = self._verify(data, t)
        return [*frames, (fid, data, t)] if frames is not None else []

    def _verify(self, data: bytes, t: float) -> list | None:
        spec = self.spec
        try:
            v = self.message.decode(bytes(data), decode_choices=False, scaling=False)
        except Exception:                            # a malformed authenticator: like a wrong MAC
            return self._fail("auth_failed", t)
        fresh = self._freshness(int(v[spec.signal("Freshness")]), t)
        if self.last is not None and not 0 < fresh - self.last <= WINDOW:
            return self._fail("auth_stale", t)
        mask = int(v[spec.signal("Covered")])
        ids = [fid for i, fid in enumerate(spec.cover_ids) if mask >> i & 1]
        if any(not self.held[fid] for fid in ids):
            return self._fail("auth_missing_frames", t)
        tag = int(v[spec.signal("Mac")]).to_bytes(MAC_BYTES, "big")
        choices = [self._likely_first(fid) for fid in ids]
        for combo in likely_combinations(choices):
            if hmac.compare_digest(mac(self.key, spec.frame_id, fresh, zip(ids, (d for d, _ in combo))), tag):
                self.last = fresh
                for fid, (d, _) in zip(ids, combo):
                    self.accepted[fid].append(d)
                    del self.accepted[fid][:-RECENT]
                self.stats["auth_accepted"] += 1
                self.stats["unauthenticated_dropped"] -= len(ids)      # the accepted ones are not dropped
                self._drop_held()
                return [(fid, d, ta) for fid, (d, ta) in zip(ids, combo)]
        return self._fail("auth_failed", t)

    def _likely_first(self, fid: int) -> list[tuple[bytes, float]]:
        """The frames held for a message, the likely genuine ones first: those with the alive counter that follows
        the last accepted one, then those not already accepted (a replayed frame is a copy of one), newest first."""
        recent = self.accepted[fid]
        expected = ((recent[-1][1] & 0x0F) + 1) & 0x0F if recent else None
        held = list(reversed(self.held[fid]))
        return sorted(held, key=lambda f: ((f[0][1] & 0x0F) != expected, f[0] in recent))

    def _freshness(self, low: int, t: float) -> int:
        """The full value whose low bits are `low`, nearest above the last accepted one (before the first: nearest
        to the receiver's own cycle index)."""
        span = 1 << FRESHNESS_BITS
        ref = self.last + 1 if self.last is not None else round(t / self.spec.cycle_s)
        value = ref - (ref % span) + low
        if self.last is not None:
            while value <= self.last:
                value += span
        elif value - ref > span // 2:
            value -= span
        elif ref - value > span // 2:
            value += span
        return value

    def _fail(self, counter: str, t: float) -> None:
        """A refused authenticator; the frames held stay (they may be genuine ones whose own authenticator comes
        next: a forged authenticator must not cost them)."""
        self.stats[counter] += 1
        if self.first_failure_s is None:
            self.first_failure_s = t
        if counter in SECURITY_KINDS and self.refused is not None:
            self.refused(counter, t)
        return None

    def _drop_held(self) -> None:
        for frames in self.held.values():
            self.stats["unauthenticated_dropped"] += len(frames)
            frames.clear()



class Endpoint:
    """One node's side of SecOC over its codec: its frames signed, its peer's verified before the parser sees them
    (without a key both pass as they are)."""

    def __init__(self, node: str, peer: str, key: bytes | None, packer, parser, db):
        specs = auth_specs(db)
        self.parser = parser
        self.auth_names = {s.name for s in specs.values()}
        self.signer = Signer(key, specs[node], packer) if key is not None else None
        self.verifier = Verifier(key, specs[peer], db) if key is not None else None
        self.trigger_id = specs[peer].frame_id if key is not None else None   # the last frame of a peer's cycle
        self.refusals = Refusals()               # frames refused that only an attacker sends, and their bursts
        parser.refused = self.refusals.add
        if self.verifier is not None:
            self.verifier.refused = self.refusals.add

    def signed(self, frames: list[tuple[int, bytes]], t: float) -> list[tuple[int, bytes]]:
        """The frames followed by their authenticator (without a key: as they are)."""
        return frames + [self.signer.sign(frames, t)] if self.signer is not None and frames else frames

    def feed(self, fid: int, data: bytes, t: float, is_extended: bool = False, classic: bool = True) -> list[str]:
        """The names of the messages this frame's arrival makes accepted (authenticated, E2E-checked): none while a
        covered frame waits for its authenticator, the covered ones and the authenticator when it verifies. An
        extended-ID or non-classic frame goes to the parser, which counts it and accepts nothing."""
        if self.verifier is None or is_extended or not classic:
            name = self.parser.feed(fid, data, t, is_extended, classic)
            return [name] if name is not None else []
        return [n for f, d, ta in self.verifier.admit(fid, data, t) if (n := self.parser.feed(f, d, ta)) is not None]

    def feed_message(self, msg, t: float) -> list[str]:
        """A python-can message off the bus, its flags included (dbc.codec.is_classic)."""
        return self.feed(msg.arbitration_id, msg.data, t, msg.is_extended_id, is_classic(msg))

    def health(self) -> dict:
        """The parser's counters and, with a key, the verifier's (COUNTERS)."""
        return {**self.parser.health(), **(self.verifier.stats if self.verifier else {})}

    def status(self) -> dict:
        """Whether frames are authenticated, when the first one failed (None: never), and how many frames of each
        message this node signed (a receiver that accepted more than that accepted someone else's)."""
        v = self.verifier
        return {"on": v is not None, "first_failure_s": v.first_failure_s if v else None,
                "signed": dict(self.signer.sent) if self.signer else {}}

    def security(self) -> dict:
        """The frames refused by kind and the security events (Refusals)."""
        return self.refusals.summary()
