"""A fault-injecting wrapper around any transport, for tests of the link.

Each write() of the link is one frame (a leading 0x00 and the COBS frame), so faults act on
whole frames going out: drop, duplicate, reorder (hold one back and send it after the next),
flip 1-4 bits, truncate, and garbage before a frame. On the way in, whole frames can be
dropped (lost ACKs and replies). disconnect_after makes the transport fail like an unplugged
cable once that many bytes were written. Everything is driven by one seeded RNG, so a failing
run can be repeated.
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import List, Optional

from ..errors import LinkIOError
from . import Transport


@dataclass
class Faults:
    drop: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    flip: float = 0.0
    truncate: float = 0.0
    garbage: float = 0.0
    drop_rx: float = 0.0
    disconnect_after: Optional[int] = None
    seed: int = 1


@dataclass
class FaultCounts:
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0
    flipped: int = 0
    truncated: int = 0
    garbage: int = 0
    dropped_rx: int = 0
    frames_out: int = 0
    log: List[str] = field(default_factory=list)


class FaultTransport(Transport):
    def __init__(self, inner: Transport, faults: Faults) -> None:
        self.inner = inner
        self.faults = faults
        self.rng = random.Random(faults.seed)
        self.counts = FaultCounts()
        self._held: Optional[bytes] = None
        self._written = 0
        self._rx = bytearray()
        self.enabled = True

    def _hit(self, p: float) -> bool:
        return self.enabled and p > 0 and self.rng.random() < p

    def write(self, data: bytes) -> None:
        f = self.faults
        if f.disconnect_after is not None and self._written + len(data) > f.disconnect_after:
            raise LinkIOError("fault: link disconnected")
        self._written += len(data)
        self.counts.frames_out += 1
        if self._hit(f.drop):
            self.counts.dropped += 1
            return
        out = bytearray(data)
        if self._hit(f.flip):
            for _ in range(self.rng.randint(1, 4)):
                i = self.rng.randrange(1, len(out) - 1) if len(out) > 2 else 0
                out[i] ^= 1 << self.rng.randrange(8)
            self.counts.flipped += 1
        if self._hit(f.truncate) and len(out) > 4:
            out = out[: self.rng.randrange(2, len(out) - 1)] + b"\x00"
            self.counts.truncated += 1
        if self._hit(f.garbage):
            junk = bytes(self.rng.randrange(1, 256) for _ in range(self.rng.randint(1, 40)))
            out = bytearray(junk) + out
            self.counts.garbage += 1
        chunks = [bytes(out)]
        if self._hit(f.duplicate):
            chunks.append(bytes(out))
            self.counts.duplicated += 1
        if self._held is not None:
            chunks.append(self._held)
            self._held = None
        elif self._hit(f.reorder):
            self._held = chunks.pop(0)
            self.counts.reordered += 1
        for c in chunks:
            self.inner.write(c)

    def read(self, n: int, timeout: float) -> bytes:
        data = self.inner.read(n, timeout)
        if self._held is not None and not data:
            # nothing came back: let a held frame go rather than stall the link
            held, self._held = self._held, None
            self.inner.write(held)
        if not data or self.faults.drop_rx <= 0 or not self.enabled:
            return data
        self._rx += data
        out = bytearray()
        while True:
            i = self._rx.find(b"\x00")
            if i < 0:
                break
            frame = bytes(self._rx[: i + 1])
            del self._rx[: i + 1]
            if self._hit(self.faults.drop_rx):
                self.counts.dropped_rx += 1
                continue
            out += frame
        return bytes(out)

    def close(self) -> None:
        self.inner.close()
