"""Frames from a bus, taken off it by a reader thread and stamped with their arrival on the monotonic clock.

A loop then drains what arrived without blocking, or waits for the next frame with a timeout. A thread is the one
way that works on every python-can interface: ``recv(0)`` returns None as soon as it meets a frame it filters out,
so it cannot tell "nothing left" from "one frame dropped".
"""
from __future__ import annotations

import queue
import threading
import time

import can

from .realtime import arrival_time

POLL_S = 0.05


def stamped(msg: can.Message) -> tuple[float, can.Message]:
    """(arrival on the monotonic clock, message), as both readers hand it on."""
    now = time.monotonic()
    return arrival_time(msg.timestamp, now, time.time() - now), msg


class RxQueue:
    def __init__(self, bus: can.BusABC):
        self.bus = bus
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self.errors = 0
        self._thread = threading.Thread(target=self._read, name="can-rx", daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self.bus.recv(POLL_S)
            except (can.CanError, OSError, ValueError):
                if self._stop.is_set():
                    return
                self.errors += 1
                time.sleep(POLL_S)
                continue
            if msg is not None:
                self._q.put(stamped(msg))

    def drain(self) -> list[tuple[float, can.Message]]:
        """Everything that arrived so far, oldest first: (arrival, message)."""
        out = []
        try:
            while True:
                out.append(self._q.get_nowait())
        except queue.Empty:
            return out

    def get(self, timeout: float, spin_s: float = 0.0) -> tuple[float, can.Message] | None:
        """The next frame within `timeout`; the first `spin_s` of it polled without sleeping (see DirectRx.get)."""
        end = time.monotonic() + timeout
        while spin_s > 0.0 and time.monotonic() < min(end, end - timeout + spin_s):
            try:
                return self._q.get_nowait()
            except queue.Empty:
                pass
        try:
            return self._q.get(timeout=max(end - time.monotonic(), 0.0))
        except queue.Empty:
            return None

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2 * POLL_S + 1.0)


class DirectRx:
    """The same interface, without a thread: the loop reads the bus itself (an event-driven loop that waits on the
    socket), each frame stamped with its arrival as RxQueue does. `drain` may stop early at a frame the bus's
    filters drop (see above); what it leaves is read by the next call."""

    def __init__(self, bus: can.BusABC):
        self.bus = bus
        self.errors = 0

    def _recv(self, timeout: float) -> tuple[float, can.Message] | None:
        try:
            msg = self.bus.recv(max(timeout, 0.0))
        except (can.CanError, OSError, ValueError):
            self.errors += 1
            return None
        return None if msg is None else stamped(msg)

    def drain(self) -> list[tuple[float, can.Message]]:
        out = []
        while (item := self._recv(0.0)) is not None:
            out.append(item)
        return out

    def get(self, timeout: float, spin_s: float = 0.0) -> tuple[float, can.Message] | None:
        """The next frame within `timeout`. For the first `spin_s` of it the socket is polled without sleeping:
        when more frames are due at once (the rest of a sensor sample, sent back to back), a sleep and wake-up per
        frame costs more than the poll, and the core stays warm for the step that follows."""
        end = time.monotonic() + timeout
        spin_end = min(end, end - timeout + spin_s)
        while time.monotonic() < spin_end:
            item = self._recv(0.0)
            if item is not None:
                return item
        return self._recv(end - time.monotonic())

    def close(self) -> None:
        pass
