"""A scripted device behind the Transport interface, for link and api tests that need answers
the simulator never gives (limits it refuses, replies it would not send).

It follows the device loop of PROTOCOL.md: HELLO is answered with HELLO_INFO; a request at the
next sequence number is applied and answered (a reply from `answers`, else an ACK, which
carries .error_count); a duplicate of the request answered last gets that answer again, any
other one an ACK.
"""
from __future__ import annotations

import dataclasses
import struct
import time
from typing import Callable, Dict, List, Optional, Tuple, Union

from fixel import protocol as P
from fixel.transport import Transport

Reply = Union[bytes, Tuple[int, bytes]]  # a payload (of type request | 0x80), or (type, payload)
Answer = Union[Reply, Callable[[P.Frame], Optional[Reply]]]


def hello_info(**fields: int) -> P.HelloInfo:
    base: Dict[str, int] = dict(pixel_format=2, max_payload=1024, rx_window=8192, width=32, height=16,
                                mesh_memory=65536, max_meshes=8, max_objects=8, max_vertices=1000,
                                band_rows=16, session=0x5A5A, max_lights=4, mesh_free=65536,
                                features=P.FEAT_DEPTH | P.FEAT_LIGHTING | P.FEAT_TEXTURE | P.FEAT_BANDS)
    base.update(fields)
    return P.HelloInfo(**base)


class FakeDevice(Transport):
    """answers: request type -> reply payload, or a function of the request giving the payload
    or (type, payload) (None: a plain ACK). Every frame the host sent is kept in .received."""

    def __init__(self, info: Optional[P.HelloInfo] = None, answers: Optional[Dict[int, Answer]] = None) -> None:
        self.info = info or hello_info()
        self.session = self.info.session
        self.answers = answers or {}
        self.received: List[P.Frame] = []
        self.rx_next = 0
        self.error_count = 0
        self._reader = P.FrameReader()
        self._out = bytearray()
        self._last: Optional[Tuple[int, bytes]] = None  # (seq, encoded answer)

    def _frame(self, typ: int, payload: bytes, seq: int) -> bytes:
        return P.Frame(typ, payload, self.session, seq, self.rx_next).encode()

    def _ack(self) -> bytes:
        return self._frame(P.ACK, struct.pack("<H", self.error_count & 0xFFFF), (self.rx_next - 1) & 0xFFFF)

    def write(self, data: bytes) -> None:
        for f in self._reader.feed(bytes(data)):
            self.received.append(f)
            if f.type == P.HELLO:
                self._out += self._frame(P.HELLO_INFO, self.info.pack(), f.seq)
            elif f.seq != self.rx_next:
                if self._last is not None and self._last[0] == f.seq:
                    self._out += self._last[1]
                else:
                    self._out += self._ack()
            else:
                self.rx_next = (self.rx_next + 1) & 0xFFFF
                answer = self.answers.get(f.type)
                payload = answer(f) if callable(answer) else answer
                if payload is None:
                    self._out += self._ack()
                else:
                    typ, body = payload if isinstance(payload, tuple) else (f.type | P.REPLY, payload)
                    self._last = (f.seq, self._frame(typ, body, f.seq))
                    self._out += self._last[1]

    def read(self, n: int, timeout: float) -> bytes:
        if not self._out:
            time.sleep(min(timeout, 0.005))
            return b""
        data = bytes(self._out[:n])
        del self._out[:n]
        return data

    def close(self) -> None:
        pass


class ResettingDevice(FakeDevice):
    """Resets (a new session, an empty scene, sequence numbers from 0) just before it would
    apply a request for which reset(frame, requests applied in this session) is true, and
    refuses that request and every other of the old session with E_SESSION, as the device
    loop does. Its mesh store is forgotten at a reset: every upload starts again."""

    def __init__(self, reset: Callable[[P.Frame, List[P.Frame]], bool]) -> None:
        super().__init__(hello_info())
        self.reset = reset
        self.applied: List[P.Frame] = []  # in this session
        self.answers = {P.MESH_STATUS: lambda f: P.MeshStatus(struct.unpack("<H", f.payload)[0]).pack()}

    def write(self, data: bytes) -> None:
        for f in P.FrameReader().feed(bytes(data)):
            if f.type != P.HELLO and f.session != self.session:
                self._refuse_old(f)
            elif f.type != P.HELLO and f.seq == self.rx_next and self.reset(f, self.applied):
                self.restart()
                self._refuse_old(f)
            else:
                if f.type != P.HELLO and f.seq == self.rx_next:
                    self.applied.append(f)
                super().write(P.Frame(f.type, f.payload, f.session, f.seq, f.ack).encode())

    def restart(self) -> None:
        """A reset: a new session, nothing applied, sequence numbers from 0."""
        self.session = (self.session + 0x101) & 0xFFFF or 1
        self.info = dataclasses.replace(self.info, session=self.session)
        self.rx_next, self._last, self.applied = 0, None, []

    def _refuse_old(self, f: P.Frame) -> None:
        self.received.append(f)
        err = P.ErrorReply(P.E_SESSION, f.type, "session changed", P.ERROR_FRAME).pack()
        self._out += self._frame(P.ERROR, err, f.seq)
