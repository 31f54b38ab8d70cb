"""fixel.link: HELLO retried until answered, timeouts with a clear message, adaptive timeouts,
errors surfaced with their code."""
from __future__ import annotations

import struct
import threading
import time
from typing import Callable, Iterator, List, Optional

import pytest

from conftest import require
from fakedevice import FakeDevice, Reply, ResettingDevice, hello_info
from fixel import protocol as P
from fixel.api import Device
from fixel.errors import LinkIOError, LinkTimeout, UsageError
from fixel.link import DeviceError, DeviceReset, Link, RequestsLost
from fixel.transport import Transport
from fixel.transport.serial import SerialTransport
from fixel.transport.sim import SimProcess, sim_binary


class Between(Transport):
    """In front of another transport (a FakeDevice, a serial port): hands every read, write
    and close through; a subclass changes only what it needs to."""

    def __init__(self, inner: Transport) -> None:
        self.inner = inner

    def read(self, n: int, timeout: float) -> bytes:
        return self.inner.read(n, timeout)

    def write(self, data: bytes) -> None:
        self.inner.write(data)

    def close(self) -> None:
        self.inner.close()


class DropFirstWrites(Between):
    """Loses the first n writes, like a port that was opened late or a board still booting."""

    def __init__(self, inner: Transport, n: int) -> None:
        super().__init__(inner)
        self.n, self.lost = n, 0

    def write(self, data: bytes) -> None:
        if self.lost < self.n:
            self.lost += 1
            return
        super().write(data)


@pytest.fixture
def sim() -> Iterator[SimProcess]:
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    s = SimProcess({"width": "32", "height": "16"})
    yield s
    s.stop()


def test_hello_is_repeated_until_answered(sim: SimProcess) -> None:
    # bytes written before the host opens the port are lost (pyserial flushes on open)
    early = SerialTransport(sim.path, exclusive=False)
    early.write(b"\x00" + P.Frame(P.NOP, b"", 1, 0).encode()[:5])  # half a frame, then gone
    early.close()
    t = DropFirstWrites(SerialTransport(sim.path, exclusive=False), 3)
    link = Link(t, hello_interval=0.05)
    info = link.connect()
    assert link.stats.hellos == 4 and t.lost == 3
    assert (info.width, info.height) == (32, 16)
    assert link.session == info.session != 0
    assert link.window == info.rx_window > 0
    link.send(P.NOP)
    link.flush(timeout=5)
    t.close()


def test_no_device_gives_a_clear_timeout() -> None:
    # loop:// echoes our own frames back: nothing ever answers HELLO
    link = Link(SerialTransport("loop://"), connect_timeout=0.4, hello_interval=0.1)
    t0 = time.monotonic()
    with pytest.raises(LinkTimeout, match="no HELLO answer"):
        link.connect()
    assert time.monotonic() - t0 < 5


class Deaf(FakeDevice):
    """A FakeDevice that takes no frame at all while .deaf is set."""

    deaf = False

    def write(self, data: bytes) -> None:
        if not self.deaf:
            super().write(data)


def test_connect_after_a_timeout() -> None:
    """The device stopped answering (LinkTimeout after max_tries), then came back: connect()
    kept retransmitting the request that had timed out while it waited for HELLO_INFO, and
    raised the same LinkTimeout at once, so the link could never be opened again."""
    dev = Deaf()
    link = Link(dev, max_tries=2, connect_timeout=2.0)
    link.connect()
    dev.deaf = True
    link.send(P.NOP)
    with pytest.raises(LinkTimeout, match="not acknowledged after 2 tries"):
        link.flush()
    dev.deaf = False
    link.connect()  # the same session: the NOP that timed out is sent again
    link.flush()
    link.send(P.NOP)
    link.flush()


def test_send_with_a_full_window_keeps_its_timeout() -> None:
    """send(timeout=0.5) waiting for room in a full window took no notice of its timeout: with
    the device silent it waited for every retransmission of the first request (about 18 s
    here), then raised that request's LinkTimeout. It now gives up in time, without sending."""
    dev = Deaf()
    link = Link(dev, max_tries=12, initial_rto=1.0)
    link.connect()
    dev.deaf = True
    while link.window - link.in_flight >= 2 * P.wire_bytes(200):
        link.send(P.SET_STATE, bytes(200))
    over = bytes(link.window - link.in_flight)  # framed, more than the room left
    assert len(over) <= link.max_payload
    seq, sent = link.next_seq, link.stats.frames_sent
    t0 = time.monotonic()
    result = run_bounded(lambda: link.send(P.SET_STATE, over, timeout=0.5), 10)
    assert isinstance(result, LinkTimeout) and "window" in str(result), result
    assert time.monotonic() - t0 < 2.0
    assert link.next_seq == seq and link.stats.frames_sent == sent  # not sent: nothing lost
    dev.deaf = False
    link.flush(timeout=10)  # the device back: the requests queued before are all taken
    assert dev.rx_next == link.next_seq


class LateHelloInfo(Transport):
    """In front of a FakeDevice: each HELLO_INFO comes only once the next HELLO is written (a
    device slower to answer than the HELLO interval, or a line that delays)."""

    def __init__(self, dev: FakeDevice) -> None:
        self.dev, self.held, self._out, self._reader = dev, bytearray(), bytearray(), P.FrameReader()

    def write(self, data: bytes) -> None:
        if any(f.type == P.HELLO for f in P.FrameReader().feed(bytes(data))):
            self._out += self.held
            self.held.clear()
        self.dev.write(data)

    def read(self, n: int, timeout: float) -> bytes:
        for f in self._reader.feed(self.dev.read(n, timeout)):
            (self.held if f.type == P.HELLO_INFO else self._out).extend(f.encode())
        data = bytes(self._out)
        self._out.clear()
        return data

    def close(self) -> None:
        pass


def test_late_hello_info_of_an_earlier_connect_is_not_taken() -> None:
    """Every HELLO went out with seq 0 and any HELLO_INFO was taken: the answer to the second
    HELLO of the first connect(), late, answered the next connect() after a device reset,
    which then resumed the old session and raised DeviceReset at its NOP. HELLOs are now
    numbered, HELLO_INFO echoes the number, and only an answer to this connect()'s HELLOs is
    taken (the late answer to its own first HELLO included, or a slow device never connects)."""
    dev = ResettingDevice(lambda f, applied: False)
    t = LateHelloInfo(dev)
    link = Link(t, hello_interval=0.2)
    link.connect()  # HELLO 0 answered once HELLO 1 went out
    old = link.session
    dev.restart()
    info = run_bounded(link.connect, 5)  # HELLO 1's answer, from the old session, comes first
    assert isinstance(info, P.HelloInfo), info
    assert info.session == link.session == dev.session != old
    seqs = [f.seq for f in dev.received if f.type == P.HELLO]
    assert seqs == list(range(len(seqs))) and len(seqs) >= 4, seqs
    link.send(P.NOP)
    link.flush(timeout=2)


def test_round_trip_measured_and_errors_carry_codes(sim: SimProcess) -> None:
    t = SerialTransport(sim.path, exclusive=False)
    link = Link(t)
    link.connect()
    for _ in range(50):
        link.send(P.NOP)
    link.flush(timeout=5)
    assert link._srtt is not None and link._srtt < 1.0  # noqa: SLF001 - the estimator itself
    reply = link.send(P.MESH_STATUS, P.MeshId(0).pack(), reply=True, timeout=5)
    assert reply is not None and P.MeshStatus.unpack(reply.payload).state == P.MESH_NONE
    link.send(P.MESH_COMMIT, P.MeshId(0).pack())
    with pytest.raises(DeviceError) as err:
        link.flush(timeout=5)
    assert err.value.code == P.E_STATE and err.value.req_type == P.MESH_COMMIT
    assert "no upload open" in str(err.value)
    # the link goes on after an error
    link.send(P.NOP)
    link.flush(timeout=5)
    t.close()


@pytest.mark.parametrize("size", [0, 12, 255, 4097])
def test_chosen_payload_limit_outside_the_protocol_refused(size: int) -> None:
    """Device(max_payload=12) (or Link) took a limit below the protocol's 256 bytes, which
    every device supports: readback then divided by zero or read nothing."""
    with pytest.raises(UsageError, match=f"max_payload {size}: give 256..4096"):
        Link(FakeDevice(hello_info()), max_payload=size)


def test_payload_limit_is_checked_before_sending(sim: SimProcess) -> None:
    t = SerialTransport(sim.path, exclusive=False)
    link = Link(t, max_payload=256)
    link.connect()
    assert link.max_payload == 256
    with pytest.raises(Exception, match="payload of 300 bytes"):
        link.send(P.MESH_WRITE, bytes(300))
    t.close()


class DropReplies(SerialTransport):
    """Loses the first n reply frames the device sends (HELLO_INFO excepted)."""

    def __init__(self, path: str, n: int) -> None:
        super().__init__(path, exclusive=False)
        self.n, self._rest = n, b""

    def read(self, n: int, timeout: float) -> bytes:
        data = self._rest + super().read(n, timeout)
        out = b""
        while b"\x00" in data:
            body, data = data.split(b"\x00", 1)
            try:
                f = P.decode_frame(body) if body else None
            except P.ProtocolError:
                f = None
            if f is not None and f.type & P.REPLY and f.type != P.HELLO_INFO and self.n > 0:
                self.n -= 1
                continue
            out += body + b"\x00"
        self._rest = data
        return out


def test_reply_lost_before_a_later_ack(sim: SimProcess) -> None:
    """The ACK of a later request covers a request whose reply was lost: the reply is asked for
    again (the device answers the duplicate with it) instead of waited for until the timeout."""
    t = DropReplies(sim.path, 1)
    link = Link(t)
    link.connect()
    seq = link.next_seq
    link.send(P.MESH_STATUS, P.MeshId(2).pack())
    link.send(P.NOP)
    reply = link.wait_reply(seq, timeout=10)
    assert t.n == 0 and P.MeshStatus.unpack(reply.payload).mesh_id == 2
    link.flush(timeout=5)
    t.close()


def run_bounded(fn: Callable[[], object], seconds: float) -> object:
    """fn() in a thread: what it returned or raised; fails the test if it is still running."""
    out: List[object] = []

    def run() -> None:
        try:
            out.append(fn())
        except BaseException as exc:  # noqa: BLE001 - handed to the test thread
            out.append(exc)

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(seconds)
    assert not worker.is_alive(), f"still waiting after {seconds} s"
    return out[0]


def test_request_acknowledged_without_its_reply() -> None:
    """A device that answers STATS with a plain ACK: the host asks again a few times, then gives
    up with a LinkIOError instead of waiting for ever."""
    dev = FakeDevice()  # no answers: every request is ACKed
    device = Device(dev)
    device.link.max_tries = 3
    result = run_bounded(device.stats, 20)
    assert isinstance(result, LinkIOError) and "STATS" in str(result) and "not answered" in str(result)
    stats = [f for f in dev.received if f.type == P.STATS]
    assert len(stats) == 4  # the request and three copies


@pytest.mark.parametrize("max_payload", [0, 6, 12])
def test_hello_info_payload_below_the_protocol_minimum(max_payload: int) -> None:
    """HELLO_INFO.max_payload is at least 256. Below that, readback sent no READBACK and
    returned a black image (0, 6) or failed with ZeroDivisionError (12)."""
    dev = FakeDevice(hello_info(max_payload=max_payload))

    def capture() -> object:
        return Device(dev).capture()

    result = run_bounded(capture, 10)
    assert isinstance(result, LinkIOError) and f"maximum payload of {max_payload} bytes" in str(result)


class EchoLine(SerialTransport):
    """A line that echoes back what the host sends (a bridge in loopback mode, a terminal's
    echo) and can lose the next write."""

    def __init__(self, path: str) -> None:
        super().__init__(path, exclusive=False)
        self.echo, self.lose_next = bytearray(), False

    def write(self, data: bytes) -> None:
        self.echo += data
        if self.lose_next:
            self.lose_next = False
            return
        super().write(data)

    def read(self, n: int, timeout: float) -> bytes:
        if self.echo:
            data = bytes(self.echo)
            self.echo.clear()
            return data + super().read(n, 0)
        return super().read(n, timeout)


def test_echoed_requests_are_not_acknowledgements(sim: SimProcess) -> None:
    """A request echoed back carries ack 0, which is ahead of every sequence number from 32768
    on: it was taken for the ACK of everything sent, so a lost request was never sent again."""
    t = EchoLine(sim.path)
    dev = Device(t)
    dev.link.max_tries = 5
    while dev.link.next_seq < 33000:
        dev.link.send(P.NOP)
    dev.sync()
    dev.upload_mesh(0, P.mesh_blob([[0, 0, 0], [65536, 0, 0], [0, 65536, 0]], [[0, 1, 2]]))
    t.lose_next = True
    dev.set_object(1, 0)  # lost on the way
    dev.set_object(2, 0)
    dev.sync()
    result = run_bounded(dev.stats, 30)
    assert isinstance(result, dict), result
    assert result["rx_out_of_order"] >= 1 and dev.link.stats.retransmits >= 1
    dev.set_matrix(1, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    dev.sync()  # object 1 is bound: its SET_OBJECT was sent again
    dev.close()


def test_error_count_wraps_around() -> None:
    """The error count in ACKs is 16 bits: after 65535 errors it goes on from 0. A report lost
    after that was no longer noticed (the highest count seen stayed 65535)."""
    refused = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()
    dev = FakeDevice(hello_info(max_objects=16))  # object 9 is in range, but not bound

    def refuse(f: P.Frame) -> None:
        dev.error_count += 1  # refused, and its ERROR frame lost on the way
        return None

    dev.answers = {P.SET_MATRIX: refuse, P.LAST_ERROR: (P.ERROR, refused)}
    dev.error_count = 65534
    device = Device(dev)
    for _ in range(3):  # 65535, 0, 1
        with pytest.raises(DeviceError) as err:
            device.set_matrix(9, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
            device.sync()
        assert err.value.code == P.E_NO_OBJECT and "lost" in str(err.value)


class AckAhead(Transport):
    """In front of a FakeDevice: loses the first request of type `typ` and answers it with an
    ACK whose ack lies ahead of every sequence number the host has sent."""

    def __init__(self, dev: FakeDevice, typ: int, ahead: int = 10) -> None:
        self.dev, self.typ, self.ahead = dev, typ, ahead
        self.done, self._out = False, bytearray()

    def write(self, data: bytes) -> None:
        for f in P.FrameReader().feed(bytes(data)):
            if f.type == self.typ and not self.done:
                self.done = True
                bogus = P.Frame(P.ACK, struct.pack("<H", self.dev.error_count), self.dev.session,
                                f.seq, (f.seq + self.ahead) & 0xFFFF)
                self._out += bogus.encode()
                return
        self.dev.write(data)

    def read(self, n: int, timeout: float) -> bytes:
        if self._out:
            data = bytes(self._out)
            self._out.clear()
            return data
        return self.dev.read(n, timeout)

    def close(self) -> None:
        pass


def test_ack_ahead_of_what_was_sent_completes_nothing() -> None:
    """An ACK for sequence numbers never sent was taken as the ACK of everything sent: the lost
    SET_STATE counted as applied and was never sent again."""
    dev = FakeDevice()
    t = AckAhead(dev, P.SET_STATE)
    link = Link(t, min_rto=0.05, initial_rto=0.1)
    link.connect()
    link.send(P.SET_STATE, P.pack_state([(1, 0x123456)]))
    result = run_bounded(lambda: link.flush(timeout=5), 10)
    assert result is None, result
    assert t.done and [f.type for f in dev.received].count(P.SET_STATE) == 1
    assert dev.rx_next == link.next_seq and link.stats.bad_frames == 1


class LoseType(Between):
    """In front of a FakeDevice: every request of type `typ` is lost on the way."""

    def __init__(self, dev: FakeDevice, typ: int) -> None:
        super().__init__(dev)
        self.typ, self.lost = typ, 0

    def write(self, data: bytes) -> None:
        if any(f.type == self.typ for f in P.FrameReader().feed(bytes(data))):
            self.lost += 1
            return
        super().write(data)


def refusing_device() -> FakeDevice:
    """Refuses every SET_MATRIX, its ERROR frame lost on the way (only the count in ACKs tells)."""
    dev = FakeDevice()

    def refuse(f: P.Frame) -> None:
        dev.error_count += 1
        return None

    dev.answers = {P.SET_MATRIX: refuse, P.STATS: struct.pack("<HH", 0, 0)}
    return dev


@pytest.mark.parametrize("call", ["flush", "send", "wait_reply"])
def test_lost_error_fetch_keeps_the_callers_deadline(call: str) -> None:
    """The LAST_ERROR asked for after an error count change was waited for with no deadline:
    with its answer lost, flush(timeout=0.5) took every retransmission (about 20 s here)."""
    dev = refusing_device()
    t = LoseType(dev, P.LAST_ERROR)
    link = Link(t, min_rto=0.25)
    link.connect()
    seq = link.next_seq
    link.send(P.STATS)  # its reply is in before wait_reply() asks for the lost report
    link.send(P.SET_MATRIX, bytes(68))
    while link.in_flight:  # the count moved: the next call asks for the lost report
        link._pump(0.05)  # noqa: SLF001 - only takes the ACKs in
    calls = {"flush": lambda: link.flush(timeout=0.5),
             "send": lambda: link.send(P.STATS, reply=True, timeout=0.5),
             "wait_reply": lambda: link.wait_reply(seq, timeout=0.5)}
    t0 = time.monotonic()
    result = run_bounded(calls[call], 5)
    assert isinstance(result, LinkTimeout), result
    assert time.monotonic() - t0 < 1.5 and t.lost >= 1


class Unplugged(Between):
    """In front of a FakeDevice: while `cut`, every write is lost (a cable pulled out)."""

    def __init__(self, dev: FakeDevice) -> None:
        super().__init__(dev)
        self.cut = False

    def write(self, data: bytes) -> None:
        if not self.cut:
            super().write(data)


def cut_then_reconnect(moved_on: int = 0) -> "tuple[Link, FakeDevice, List[int]]":
    """Two requests sent while the line is cut, then connect() again: what became of them.
    moved_on: numbers the device took from another host meanwhile (it expects past ours)."""
    dev = FakeDevice(answers={P.MESH_STATUS: bytes(24)})
    t = Unplugged(dev)
    link = Link(t)
    link.connect()
    t.cut = True
    seqs = [link.next_seq, link.next_seq + 1]
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))
    link.send(P.MESH_STATUS, P.MeshId(0).pack())
    t.cut = False
    dev.rx_next = (dev.rx_next + moved_on) & 0xFFFF
    link.connect()
    return link, dev, seqs


def test_connect_in_the_same_session_sends_again_what_was_unacknowledged() -> None:
    """The device expects the first number left unacknowledged: connect() sends those requests
    again, with their numbers, and nothing is lost."""
    link, dev, seqs = cut_then_reconnect()
    link.flush(timeout=2)
    assert [f.type for f in dev.received].count(P.SET_STATE) == 1
    reply = run_bounded(lambda: link.wait_reply(seqs[1], timeout=2), 5)
    assert isinstance(reply, P.Frame) and reply.type == P.MESH_STATUS | P.REPLY, reply
    assert link.next_seq == (seqs[1] + 2) & 0xFFFF  # the NOP of connect() after them


def test_connect_fails_the_requests_it_does_not_send_again() -> None:
    """connect() dropped the requests still unacknowledged without a word: flush() returned as
    if the device had applied them. (The device expects past them: another host moved it on.)"""
    link, dev, seqs = cut_then_reconnect(moved_on=5)
    with pytest.raises(RequestsLost) as err:
        link.flush(timeout=2)
    assert err.value.requests == [(seqs[0], P.SET_STATE), (seqs[1], P.MESH_STATUS)]
    assert "SET_STATE (seq" in str(err.value) and "not sent again" in str(err.value)
    assert not any(f.type == P.SET_STATE for f in dev.received)
    link.send(P.NOP)  # reported once: the new connection goes on
    link.flush(timeout=2)


def test_waiting_for_a_reply_dropped_by_connect_fails() -> None:
    """wait_reply() of a request connect() dropped waited for an answer that would never come
    (for ever without a timeout), or took the answer of the request that reused its number."""
    link, dev, seqs = cut_then_reconnect(moved_on=5)
    result = run_bounded(lambda: link.wait_reply(seqs[1]), 5)
    assert isinstance(result, RequestsLost), result
    assert "MESH_STATUS (seq" in str(result)


def test_request_named_lost_by_wait_reply_is_not_named_again() -> None:
    """wait_reply() of a request connect() dropped raised RequestsLost naming it, then the next
    flush() named it again with the others: a caller sending lost requests again sent it
    twice. And a late ERROR of it was raised too, so it ended twice (lost, then refused)."""
    link, dev, seqs = cut_then_reconnect(moved_on=5)
    with pytest.raises(RequestsLost) as waited:
        link.wait_reply(seqs[1], timeout=2)
    assert waited.value.requests == [(seqs[1], P.MESH_STATUS)]
    with pytest.raises(RequestsLost) as flushed:
        link.flush(timeout=2)
    assert flushed.value.requests == [(seqs[0], P.SET_STATE)]
    late = P.ErrorReply(P.E_NO_MESH, P.MESH_STATUS, "late").pack()
    dev._out += dev._frame(P.ERROR, late, seqs[1])  # noqa: SLF001 - a late ERROR of it
    link.send(P.NOP)
    link.flush(timeout=2)  # each named once: nothing more
    with pytest.raises(RequestsLost):  # asked for again, it is still lost
        link.wait_reply(seqs[1], timeout=2)


def test_device_reset_names_the_requests_it_took() -> None:
    """A reset names the unacknowledged requests it lost (DeviceReset.lost); connect() after it
    does not report them a second time, and a reply taken in before it is still handed out."""
    dev = FakeDevice(answers={P.MESH_STATUS: bytes(24)})
    t = Unplugged(dev)
    link = Link(t, min_rto=0.05, initial_rto=0.1)
    link.connect()
    for _ in range(5):  # numbers the new connection uses again below
        link.send(P.NOP)
    answered = link.next_seq
    link.send(P.MESH_STATUS, P.MeshId(0).pack())
    link.flush(timeout=2)  # answered, the reply not taken yet
    t.cut = True
    lost = link.next_seq
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))
    dev.session, dev.rx_next = 0x1234, 0  # the board restarts; the line comes back
    t.cut = False
    with pytest.raises(DeviceReset) as err:
        link.flush(timeout=5)
    assert err.value.lost == [(lost, P.SET_STATE)] and "SET_STATE (seq" in str(err.value)
    link.connect()
    assert link.session == 0x1234
    link.send(P.NOP)
    link.flush(timeout=2)
    assert link.wait_reply(answered, timeout=1).type == P.MESH_STATUS | P.REPLY


def test_calls_after_a_reset_before_connect_raise_it_again_naming_nothing() -> None:
    """A caller that caught DeviceReset and called flush() again, not connect(), got one more
    full DeviceReset per frame of the new session on the line, each naming the same requests
    lost again, and the requests sent again drew more E_SESSION refusals, without end. Until
    connect() each call now raises it again at once (.again), naming nothing and sending
    nothing; a reply in hand from before the reset is still handed out."""
    dev = ResettingDevice(lambda f, applied: f.type == P.SET_STATE)
    dev.answers[P.STATS] = struct.pack("<HH", 0, 0)
    link = Link(dev, min_rto=0.05, initial_rto=0.1)
    link.connect()
    answered = link.next_seq
    link.send(P.STATS)
    link.flush(timeout=2)  # answered, the reply not taken yet
    lost = link.next_seq
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))  # the device resets here
    for _ in range(4):
        link.send(P.NOP)  # each refused with E_SESSION: frames of the new session
    with pytest.raises(DeviceReset) as first:
        link.flush(timeout=2)
    assert first.value.lost[0] == (lost, P.SET_STATE)
    written = len(dev.received)
    for call in (lambda: link.flush(timeout=2), lambda: link.send(P.NOP),
                 lambda: link.wait_reply(lost, timeout=2), lambda: link.flush(timeout=2)):
        result = run_bounded(call, 5)
        assert isinstance(result, DeviceReset), result
        assert result.lost == [] and result.refused == [] and result.unreported == 0, str(result)
        assert len(dev.received) == written  # nothing sent again meanwhile
        assert (result.old_session, result.new_session) == (first.value.old_session, dev.session)
        assert "call connect()" in str(result) and result.again and not first.value.again
    assert link.wait_reply(answered, timeout=1).type == P.STATS | P.REPLY
    link.connect()
    assert link.session == dev.session
    link.send(P.NOP)
    link.flush(timeout=2)  # named once, by the first: no RequestsLost after connect()


class LoseFirstReply(Between):
    """In front of a FakeDevice: the first reply frame of type `typ` is lost on the way back."""

    def __init__(self, dev: FakeDevice, typ: int) -> None:
        super().__init__(dev)
        self.typ, self.lost = typ, 0
        self._reader = P.FrameReader()

    def read(self, n: int, timeout: float) -> bytes:
        out = b""
        for f in self._reader.feed(super().read(n, timeout)):
            if f.type == self.typ and not self.lost:
                self.lost = 1
                continue
            out += f.encode()
        return out


def test_reply_lost_and_acknowledged_before_the_wait() -> None:
    """A request whose reply was lost and which a later ACK covered before wait_reply() was
    called (a flush() in between): nothing sent it again, and the wait lasted for ever."""
    dev = FakeDevice(answers={P.STATS: struct.pack("<HH", 0, 0)})
    t = LoseFirstReply(dev, P.STATS | P.REPLY)
    link = Link(t, min_rto=0.05, initial_rto=0.1)
    link.connect()
    seq = link.next_seq
    link.send(P.STATS)
    link.send(P.NOP)
    link.flush(timeout=2)
    result = run_bounded(lambda: link.wait_reply(seq), 5)
    assert isinstance(result, P.Frame) and result.type == P.STATS | P.REPLY, result
    assert t.lost == 1


def test_waiting_for_a_reply_nobody_asked_for_fails_at_once() -> None:
    """wait_reply() of a number no request awaits an answer for (its reply taken already, or
    never sent) waited for ever."""
    dev = FakeDevice(answers={P.STATS: struct.pack("<HH", 0, 0)})
    link = Link(dev)
    link.connect()
    seq = link.next_seq
    assert link.send(P.STATS, reply=True, timeout=2) is not None
    for ask in (seq, (seq + 100) & 0xFFFF):
        result = run_bounded(lambda: link.wait_reply(ask), 5)
        assert isinstance(result, UsageError) and f"seq {ask}" in str(result), result


def test_copy_of_a_reply_taken_already_is_not_kept() -> None:
    """A copy of a reply that came after wait_reply() had taken the answer (a copy of the
    request, sent again, crossed it) was kept: a second wait_reply() of that number returned
    the copy instead of raising UsageError, and the copy stayed until the number was reused."""
    dev = FakeDevice(answers={P.STATS: struct.pack("<HH", 0, 0)})
    link = Link(dev)
    link.connect()
    seq = link.next_seq
    assert link.send(P.STATS, reply=True, timeout=2) is not None
    # the device answers a copy of the request it answered last with that answer again
    dev.write(b"\x00" + P.Frame(P.STATS, b"", link.session, seq).encode())
    link.send(P.NOP)
    link.flush(timeout=2)  # the copy of the reply is read in with the NOP's ACK
    assert not dev._out
    result = run_bounded(lambda: link.wait_reply(seq), 5)
    assert isinstance(result, UsageError) and f"seq {seq}" in str(result), result


class HoldFetchAnswer(Transport):
    """In front of a FakeDevice: holds back every answer to the first LAST_ERROR (its copies
    too) until release(); with release_with_next, they come just before the answer to the next
    LAST_ERROR, as late answers do."""

    def __init__(self, dev: FakeDevice, release_with_next: bool = False) -> None:
        self.dev, self.release_with_next = dev, release_with_next
        self.fetches: List[int] = []  # seqs of the LAST_ERROR requests, in order, once each
        self.held: List[bytes] = []
        self._reader = P.FrameReader()
        self._out = bytearray()
        self._released = False

    def write(self, data: bytes) -> None:
        for f in P.FrameReader().feed(bytes(data)):
            if f.type == P.LAST_ERROR and f.seq not in self.fetches:
                self.fetches.append(f.seq)
                if len(self.fetches) > 1 and self.release_with_next:
                    self.release()
        self.dev.write(data)

    def release(self) -> None:
        self._released = True
        for frame in self.held:
            self._out += frame
        self.held.clear()

    def read(self, n: int, timeout: float) -> bytes:
        for f in self._reader.feed(self.dev.read(n, timeout)):
            if f.type == P.ERROR and self.fetches and f.seq == self.fetches[0] and not self._released:
                self.held.append(f.encode())
            else:
                self._out += f.encode()
        data = bytes(self._out)
        self._out.clear()
        return data

    def close(self) -> None:
        pass


@pytest.mark.parametrize("late", ["never", "before-the-next-call", "with-the-next-fetch"])
def test_error_report_fetch_that_timed_out_is_asked_for_again(late: str) -> None:
    """The count of errors seen moved on before the LAST_ERROR was answered: when that fetch
    timed out, the lost report was never asked for again and the next calls went on as if the
    device had refused nothing. Now the next call fetches it again (or takes the late answer
    of the first fetch), and the error is raised once, however late the first answer comes."""
    refused = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()
    dev = refusing_device()
    dev.answers[P.LAST_ERROR] = (P.ERROR, refused)
    t = HoldFetchAnswer(dev, release_with_next=late == "with-the-next-fetch")
    link = Link(t, min_rto=0.05, initial_rto=0.1)
    link.connect()
    link.send(P.SET_MATRIX, bytes(68))  # refused, its ERROR frame lost: only the count tells
    assert isinstance(run_bounded(lambda: link.flush(timeout=0.3), 5), LinkTimeout)
    assert len(t.fetches) == 1 and t.held
    if late == "before-the-next-call":
        t.release()
    err = run_bounded(lambda: link.flush(timeout=3), 5)
    assert isinstance(err, DeviceError), err
    assert err.code == P.E_NO_OBJECT and "1 error report(s) lost" in str(err)
    assert len(t.fetches) == (1 if late == "before-the-next-call" else 2)
    if late == "never":
        t.release()  # the first answer comes after all: it is not raised a second time
    assert run_bounded(lambda: link.flush(timeout=3), 5) is None
    assert run_bounded(lambda: link.send(P.STATS, reply=True, timeout=3), 5) is not None
    assert run_bounded(lambda: link.flush(timeout=3), 5) is None



class DropErrors(SerialTransport):
    """Loses every ERROR frame the device sends: only the count in its ACKs tells of them."""

    def __init__(self, path: str) -> None:
        super().__init__(path, exclusive=False)
        self.enabled, self._rest = False, b""

    def read(self, n: int, timeout: float) -> bytes:
        data = self._rest + super().read(n, timeout)
        body_end = data.rfind(b"\x00") + 1
        data, self._rest = data[:body_end], data[body_end:]
        out = []
        for body in data.split(b"\x00"):
            try:
                if self.enabled and body and P.decode_frame(body).type == P.ERROR:
                    continue
            except P.ProtocolError:
                pass
            out.append(body)
        return b"\x00".join(out)


def no_object_9() -> bytes:
    return P.SetMatrix(9, 0, [0] * 16).pack()  # the simulator has no object 9: E_NO_OBJECT


@pytest.mark.parametrize("report", ["in_hand", "count_only"])
def test_refusal_not_raised_yet_survives_connect(sim: SimProcess, report: str) -> None:
    """A request the device acknowledged and refused, whose report had not been raised when
    connect() was called (in_hand: its ERROR came in behind another one raised first;
    count_only: its ERROR was lost and a STATS reply acknowledged it): connect() dropped the
    reports it held and took the device's error count as where the new connection starts,
    so the refusal was never raised and flush() passed as if the request had been applied."""
    t = DropErrors(sim.path)
    link = Link(t)
    link.connect()
    if report == "in_hand":
        link.send(P.SET_MATRIX, no_object_9())
        link.send(P.SET_MATRIX, no_object_9())
        seq = link.next_seq
        link.send(P.STATS)
        with pytest.raises(DeviceError) as first:  # the first refusal; the second waits
            link.wait_reply(seq, timeout=5)
        assert first.value.seq == (seq - 2) & 0xFFFF
    else:
        t.enabled = True
        link.send(P.SET_MATRIX, no_object_9())
        assert link.send(P.STATS, reply=True, timeout=5) is not None  # its ack covers the refused one
        t.enabled = False
    link.connect()
    with pytest.raises(DeviceError) as err:
        link.flush(timeout=5)
    assert err.value.code == P.E_NO_OBJECT and err.value.req_type == P.SET_MATRIX
    link.send(P.NOP)
    link.flush(timeout=5)  # raised once
    # and one refused and raised before connect() is not raised again after it
    with pytest.raises(DeviceError):
        link.send(P.SET_MATRIX, no_object_9())
        link.flush(timeout=5)
    link.connect()
    link.send(P.NOP)
    link.flush(timeout=5)
    t.close()


class OneFrameAtATime(FakeDevice):
    """Refuses every SET_MATRIX: those at `told` with an ERROR frame, the others with only the
    count in an ACK (their ERROR lost); hands out one frame per read, so the host acts on each
    before it sees the next."""

    def __init__(self, told: List[int]) -> None:
        super().__init__()
        self.told = told

        def refuse(f: P.Frame) -> Optional[Reply]:
            self.error_count += 1
            if f.seq in self.told:
                return (P.ERROR, P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, f"told {f.seq}").pack())
            return None

        def last_error(f: P.Frame) -> Optional[Reply]:
            return (P.ERROR, P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "the last").pack())

        self.answers = {P.SET_MATRIX: refuse, P.LAST_ERROR: last_error}

    def read(self, n: int, timeout: float) -> bytes:
        end = self._out.find(b"\x00")
        return super().read(end + 1 if end >= 0 else n, timeout)


def test_error_in_hand_is_not_also_counted_lost() -> None:
    """An ERROR that came in while the LAST_ERROR for a lost report was awaited, with an ACK
    counting it: the lost report counted it too (2 lost), it was raised again on its own, and
    the count of errors seen ran one ahead of the device's, so the next lost report passed
    unnoticed: the refusal of the third SET_MATRIX was never raised."""
    dev = OneFrameAtATime(told=[2])
    link = Link(dev)
    link.connect()  # the NOP takes seq 0
    for _ in range(2):  # seq 1: its ERROR lost; seq 2: its ERROR on the way
        link.send(P.SET_MATRIX, bytes(68))
    link.send(P.NOP)
    with pytest.raises(DeviceError) as lost:
        link.flush(timeout=5)
    assert "1 error report(s) lost" in str(lost.value)
    with pytest.raises(DeviceError) as told:
        link.flush(timeout=5)
    assert told.value.seq == 2 and "lost" not in str(told.value)
    link.flush(timeout=5)  # nothing more
    link.send(P.SET_MATRIX, bytes(68))  # its ERROR lost
    link.send(P.NOP)
    with pytest.raises(DeviceError) as third:
        link.flush(timeout=5)
    assert "1 error report(s) lost" in str(third.value)
    link.flush(timeout=5)


class LateErrorCopy(OneFrameAtATime):
    """As OneFrameAtATime with every ERROR lost, but after answering the first LAST_ERROR it
    sends a copy of the ERROR of the refused request at seq 1, as the device does when a
    retransmission of that request crossed its answer."""

    def __init__(self) -> None:
        super().__init__(told=[])
        self.copied = False

    def write(self, data: bytes) -> None:
        super().write(data)
        if not self.copied and any(f.type == P.LAST_ERROR for f in self.received):
            self.copied = True
            err = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "told 1").pack()
            self._out += self._frame(P.ERROR, err, 1)


def test_late_copy_of_an_error_reported_lost_is_not_raised_again() -> None:
    """A copy of an ERROR that came after its refusal had been raised as a lost report (a
    retransmission of the request crossed the first copy, which was lost): it was raised
    again, and the count of errors seen ran one ahead of the device's, so the next lost
    report passed unnoticed."""
    dev = LateErrorCopy()
    link = Link(dev)
    link.connect()  # the NOP takes seq 0
    link.send(P.SET_MATRIX, bytes(68))  # seq 1, its ERROR lost
    link.send(P.NOP)
    with pytest.raises(DeviceError) as lost:
        link.flush(timeout=5)
    assert "1 error report(s) lost" in str(lost.value)
    link.send(P.NOP)
    link.flush(timeout=5)  # the copy is not raised
    assert dev.copied
    link.send(P.SET_MATRIX, bytes(68))  # its ERROR lost
    link.send(P.NOP)
    with pytest.raises(DeviceError) as second:
        link.flush(timeout=5)
    assert "1 error report(s) lost" in str(second.value)
    link.flush(timeout=5)


def test_flush_learns_the_error_count_of_what_it_waited_for(sim: SimProcess) -> None:
    """A refused request whose ERROR was lost, acknowledged by a later request's reply: only
    the error count in ACKs tells of it, and no ACK came, so flush() returned as if it had
    been applied (and a program ending there never heard of it)."""
    t = DropErrors(sim.path)
    link = Link(t)
    link.connect()
    t.enabled = True
    link.send(P.SET_MATRIX, no_object_9())
    assert link.send(P.STATS, reply=True, timeout=5) is not None  # its ack covers the refused one
    t.enabled = False
    with pytest.raises(DeviceError) as err:
        link.flush(timeout=5)
    assert err.value.code == P.E_NO_OBJECT and "lost" in str(err.value)
    link.flush(timeout=5)
    t.close()


def reset_on(typ: int, refuse_told: bool) -> ResettingDevice:
    """Refuses every SET_MATRIX (told: with an ERROR frame; else only the count in an ACK tells,
    its ERROR lost), and resets at the first request of type typ."""
    dev = ResettingDevice(lambda f, applied: f.type == typ)
    refused = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()

    def refuse(f: P.Frame) -> Optional[Reply]:
        dev.error_count += 1
        return (P.ERROR, refused) if refuse_told else None

    dev.answers.update({P.SET_MATRIX: refuse, P.LAST_ERROR: (P.ERROR, refused)})
    return dev


@pytest.mark.parametrize("told", [True, False])
def test_refusal_not_raised_before_a_reset_is_named_by_it(told: bool) -> None:
    """A request refused before a device reset, its report not raised yet when the reset was
    met (its ERROR in hand, or only counted by an ACK): the reset took it with it, and the
    caller never learnt that request had failed."""
    dev = reset_on(P.SET_STATE, told)
    link = Link(dev)
    link.connect()
    refused = link.next_seq
    link.send(P.SET_MATRIX, bytes(68))
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))  # the device resets here
    with pytest.raises(DeviceReset) as err:
        link.flush(timeout=2)
    assert err.value.lost == [(refused + 1, P.SET_STATE)]
    if told:
        assert [(e.seq, e.req_type, e.code) for e in err.value.refused] == [(refused, P.SET_MATRIX, P.E_NO_OBJECT)]
        assert err.value.unreported == 0 and "refused before it: SET_MATRIX (seq" in str(err.value)
    else:
        assert err.value.refused == [] and err.value.unreported == 1
        assert "1 more refused before it" in str(err.value)
    link.connect()
    link.send(P.NOP)
    link.flush(timeout=2)  # named once: not raised again



def test_device_reset_names_only_the_callers_requests() -> None:
    """DeviceReset.lost named the LAST_ERROR the link had sent itself for a lost report (and
    so did RequestsLost the NOP of flush() or connect()): fixel.api took it for a request of
    its caller that the restored scene lacks, and raised a LinkIOError asking to send it
    again."""
    dev = reset_on(P.LAST_ERROR, refuse_told=False)
    link = Link(dev)
    link.connect()
    link.send(P.SET_MATRIX, bytes(68))  # refused, only the count tells: flush() fetches it
    with pytest.raises(DeviceReset) as err:
        link.flush(timeout=2)
    assert err.value.lost == [] and err.value.unreported == 1


def test_requests_lost_names_only_the_callers_requests() -> None:
    """The NOP flush() sends for an ACK whose error count covers everything, lost with the
    line, was named by RequestsLost after connect()."""
    dev = FakeDevice(answers={P.STATS: struct.pack("<HH", 0, 0)})
    t = Unplugged(dev)
    link = Link(t, max_tries=2, min_rto=0.05, initial_rto=0.1)
    link.connect()
    assert link.send(P.STATS, reply=True, timeout=2) is not None  # acknowledged by its reply
    t.cut = True
    with pytest.raises(LinkTimeout):
        link.flush()  # its NOP is lost
    t.cut = False
    link.connect()
    link.flush(timeout=2)  # nothing of the caller's was lost


class HoldRepliesUntilHello(Transport):
    """In front of a FakeDevice: holds back the reply frames (HELLO_INFO excepted) until the
    host says HELLO, then hands them out just before the HELLO_INFO, as a slow line does."""

    def __init__(self, dev: FakeDevice) -> None:
        self.dev, self.holding, self.held = dev, False, bytearray()
        self._reader, self._out = P.FrameReader(), bytearray()

    def write(self, data: bytes) -> None:
        if self.holding and any(f.type == P.HELLO for f in P.FrameReader().feed(bytes(data))):
            self.holding = False
            self._out += self.held
            self.held.clear()
        self.dev.write(data)

    def read(self, n: int, timeout: float) -> bytes:
        for f in self._reader.feed(self.dev.read(n, timeout)):
            if self.holding and f.type & P.REPLY and f.type != P.HELLO_INFO:
                self.held += f.encode()
            else:
                self._out += f.encode()
        data = bytes(self._out)
        self._out.clear()
        return data

    def close(self) -> None:
        pass


@pytest.mark.parametrize("acked", [True, False])
def test_reply_that_comes_while_hello_is_awaited_is_kept(acked: bool) -> None:
    """A reply that came in while connect() awaited HELLO_INFO was dropped: wait_reply() of
    its request then raised UsageError (acked: a later ACK had covered it) or RequestsLost
    (its reply was its acknowledgement), though its answer had come."""
    dev = FakeDevice(answers={P.STATS: struct.pack("<HH", 0, 0)})
    t = HoldRepliesUntilHello(dev)
    link = Link(t)
    link.connect()
    t.holding = True
    seq = link.next_seq
    link.send(P.STATS)
    if acked:
        link.send(P.NOP)
        link.flush(timeout=2)
    link.connect()
    assert not t.held
    result = run_bounded(lambda: link.wait_reply(seq, timeout=2), 5)
    assert isinstance(result, P.Frame) and result.type == P.STATS | P.REPLY, result
    link.send(P.NOP)
    link.flush(timeout=2)
    assert [f.type for f in dev.received].count(P.STATS) == 1


def test_waiting_for_the_links_own_error_fetch_fails_at_once() -> None:
    """The LAST_ERROR the link sent for a lost report stayed among the acknowledged requests:
    wait_reply() of its number (taken from next_seq before a send() that raised the report
    instead) sent it again and again, then raised 'acknowledged but not answered'."""
    refused = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()
    dev = refusing_device()
    dev.answers[P.LAST_ERROR] = (P.ERROR, refused)
    link = Link(dev, min_rto=0.05, initial_rto=0.1, max_tries=3)
    link.connect()
    link.send(P.SET_MATRIX, bytes(68))  # refused, its ERROR lost: only the count tells
    link.send(P.NOP)
    while link.in_flight:
        link._pump(0.05)  # noqa: SLF001 - only takes the ACKs in
    seq = link.next_seq
    with pytest.raises(DeviceError, match="lost on the way"):
        link.send(P.STATS, reply=True, timeout=2)  # the fetch takes seq
    result = run_bounded(lambda: link.wait_reply(seq, timeout=5), 5)
    assert isinstance(result, UsageError) and f"seq {seq}" in str(result), result
    assert [f.type for f in dev.received].count(P.LAST_ERROR) == 1


def test_calls_after_a_timeout_try_again() -> None:
    """After a LinkTimeout (max_tries sent, no answer) every later call raised the same
    LinkTimeout at once, sending nothing, even with the device back: Device.hello(), which
    flushes first, could never open the link again, and only Link.connect() could (naming
    the requests it then dropped lost, though the device could still have taken them). The
    next call now sends them again, max_tries more times."""
    dev = Deaf()
    device = Device(dev)
    link = device.link
    link.max_tries, link.min_rto = 2, 0.05
    dev.deaf = True
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))
    for _ in range(2):  # the device still away: each call tries again, and times out again
        with pytest.raises(LinkTimeout, match="not acknowledged after"):
            link.flush()
    dev.deaf = False
    link.flush(timeout=5)  # nothing lost: acknowledged once the device is back
    assert [f.type for f in dev.received].count(P.SET_STATE) == 1
    dev.deaf = True
    link.send(P.NOP)
    with pytest.raises(LinkTimeout):
        device.sync()
    dev.deaf = False
    assert device.hello().session == dev.session
    device.sync()


class HoldErrors(Transport):
    """In front of a FakeDevice: while holding, ERROR frames are held back; release() hands
    them out with the next read."""

    def __init__(self, dev: FakeDevice) -> None:
        self.dev, self.holding, self.held = dev, False, bytearray()
        self.release_on = -1  # release at the write of a frame of this type
        self._reader, self._out = P.FrameReader(), bytearray()

    def write(self, data: bytes) -> None:
        if any(f.type == self.release_on for f in P.FrameReader().feed(bytes(data))):
            self.release()
        self.dev.write(data)

    def release(self) -> None:
        self.holding = False
        self._out += self.held
        self.held.clear()

    def read(self, n: int, timeout: float) -> bytes:
        for f in self._reader.feed(self.dev.read(n, timeout)):
            if self.holding and f.type == P.ERROR:
                self.held += f.encode()
            else:
                self._out += f.encode()
        data = bytes(self._out)
        self._out.clear()
        return data

    def close(self) -> None:
        pass


@pytest.mark.parametrize("late", ["before-the-report", "after-the-report"])
def test_error_of_a_request_connect_dropped_ends_it_once(late: str) -> None:
    """A request connect() dropped unacknowledged (named by RequestsLost) whose ERROR came in
    after that, late on the line: it was raised as a DeviceError as well, so one request
    ended twice (lost, then refused). Its refusal now stands in for the lost report when it
    comes before the report is raised; after, it is not raised again."""
    refused = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()
    dev = FakeDevice()

    def refuse(f: P.Frame) -> Optional[Reply]:
        dev.error_count += 1
        return (P.ERROR, refused)

    dev.answers = {P.SET_MATRIX: refuse, P.LAST_ERROR: (P.ERROR, refused)}
    t = HoldErrors(dev)
    link = Link(t)
    link.connect()
    t.holding = True
    seq = link.next_seq
    link.send(P.SET_MATRIX, bytes(68))  # refused; its ERROR late
    dev.rx_next = (dev.rx_next + 3) & 0xFFFF  # moved on by another host: connect() drops it
    if late == "before-the-report":
        t.release_on = P.NOP  # during connect()'s NOP
        link.connect()
        with pytest.raises(DeviceError) as err:
            link.flush(timeout=2)
        assert err.value.seq == seq
    else:
        link.connect()
        with pytest.raises(RequestsLost) as lost:
            link.flush(timeout=2)
        assert lost.value.requests == [(seq, P.SET_MATRIX)]
        t.release()
    link.send(P.NOP)
    link.flush(timeout=2)  # ended once
    link.send(P.NOP)
    link.flush(timeout=2)


class HelloOvertakes(Between):
    """In front of a FakeDevice: while holding, the requests written are held back on the
    line; a HELLO overtakes them, and they arrive just before the next frame after it, as a
    line that reorders frames (fixel.transport.fault) can deliver them."""

    def __init__(self, dev: FakeDevice) -> None:
        super().__init__(dev)
        self.holding, self.release = False, False
        self.held: List[bytes] = []

    def write(self, data: bytes) -> None:
        frames = P.FrameReader().feed(bytes(data))
        if self.holding and any(f.type == P.HELLO for f in frames):
            self.holding, self.release = False, True
        elif self.holding:
            self.held.append(bytes(data))
            return
        elif self.release:
            self.release = False
            for old in self.held:
                super().write(old)
            self.held.clear()
        super().write(data)


def test_connect_never_reuses_a_number_whose_old_copy_may_still_arrive() -> None:
    """HELLO overtook two requests in flight; HELLO_INFO named the first of them as the next
    expected, and connect() gave that number and the next to new requests while the device
    applied the old copies: its sequence ran ahead of the host's, every ACK then acknowledged
    more than was sent (dropped as bad), and the link timed out for good; a new request under
    an old number was taken for a duplicate, or answered with the old one's answer."""
    dev = FakeDevice(answers={P.STATS: struct.pack("<HH", 0, 0)})
    t = HelloOvertakes(dev)
    link = Link(t, min_rto=0.05, initial_rto=0.1, max_tries=3, connect_timeout=2.0)
    link.connect()
    t.holding = True
    first = link.next_seq
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))
    link.send(P.SET_STATE, P.pack_state([(1, 1)]))

    result = run_bounded(link.connect, 10)
    assert isinstance(result, P.HelloInfo), result
    assert dev.rx_next == link.next_seq, "the device's sequence ran ahead of the host's"
    link.flush(timeout=2)  # nothing lost: both were sent again under their own numbers
    reply = run_bounded(lambda: link.send(P.STATS, reply=True, timeout=2), 10)
    assert isinstance(reply, P.Frame) and reply.type == P.STATS | P.REPLY, reply
    assert {f.seq for f in dev.received if f.type == P.SET_STATE} == {first, first + 1}


@pytest.mark.parametrize("told", [True, False])
def test_refusal_before_a_reset_connect_found_is_kept(told: bool) -> None:
    """A refusal not raised yet (its ERROR in hand, or only counted by an ACK) when the device
    was reset and connect() learnt of it from HELLO_INFO (no frame had raised DeviceReset):
    connect() cleared it with the old session's errors, and flush() passed as if the request
    had been applied. It is now kept: the next call raises it, or take_reset_refusals() hands
    it over, once."""
    dev = ResettingDevice(lambda f, applied: False)
    err = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()

    def refuse(f: P.Frame) -> Optional[Reply]:
        dev.error_count += 1
        return (P.ERROR, err) if told else None

    dev.answers[P.SET_MATRIX] = refuse
    link = Link(dev)
    link.connect()
    seq = link.next_seq
    link.send(P.SET_MATRIX, bytes(68))
    link.send(P.NOP)  # its ACK counts the refusal
    while link.in_flight:
        link._pump(0.05)  # noqa: SLF001 - only takes the answers in
    dev.restart()
    dev.error_count = 0
    link.connect()
    if told:
        with pytest.raises(DeviceError) as raised:
            link.flush(timeout=2)
        assert (raised.value.seq, raised.value.code) == (seq, P.E_NO_OBJECT)
        assert "refused before a device reset" in str(raised.value)
    else:
        with pytest.raises(LinkIOError, match="1 request.s. sent before a device reset were refused"):
            link.flush(timeout=2)
    link.flush(timeout=2)  # raised once
    assert link.take_reset_refusals() == ([], 0)


def test_refusal_before_a_reset_connect_found_is_handed_over() -> None:
    """take_reset_refusals() hands connect()'s kept refusals over once; then no call raises them."""
    dev = ResettingDevice(lambda f, applied: False)
    err = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 9").pack()

    def refuse(f: P.Frame) -> Optional[Reply]:
        dev.error_count += 1
        return (P.ERROR, err)

    dev.answers[P.SET_MATRIX] = refuse
    link = Link(dev)
    link.connect()
    link.send(P.SET_MATRIX, bytes(68))
    link.send(P.SET_MATRIX, bytes(68))
    link.send(P.NOP)
    while link.in_flight:
        link._pump(0.05)  # noqa: SLF001 - only takes the answers in
    dev.restart()
    link.connect()
    refused, unreported = link.take_reset_refusals()
    assert [e.code for e in refused] == [P.E_NO_OBJECT] * 2 and unreported == 0
    link.send(P.NOP)
    link.flush(timeout=2)


def test_frames_read_with_the_one_that_reveals_a_reset_are_kept() -> None:
    """One read brought a frame of the new session (an E_SESSION refusal), then a late reply of
    the old one (a line that reorders frames), another frame of the new session and a bad
    frame: the DeviceReset raised at the first dropped the rest of the read, so the reply was
    lost (wait_reply() raised RequestsLost) and the bad frame went uncounted. They are kept
    and handled, in order, by the next pump."""
    dev = ResettingDevice(lambda f, applied: False)
    dev.answers[P.STATS] = struct.pack("<HH", 0, 0)
    link = Link(dev)
    link.connect()
    for _ in range(3):
        link.send(P.NOP)
    link.flush(timeout=2)
    stats_seq = link.next_seq
    link.send(P.STATS)
    reply = bytes(dev._out)  # noqa: SLF001 - held back, to come after the reset's first frame
    dev._out.clear()  # noqa: SLF001
    dev.restart()
    link.send(P.SET_STATE, P.pack_state([(1, 0)]))
    link.send(P.SET_STATE, P.pack_state([(1, 1)]))
    first, second = (f.encode() for f in P.FrameReader().feed(bytes(dev._out)))  # noqa: SLF001
    dev._out[:] = first + reply + second + b"\x01\x02\x00"  # noqa: SLF001 - all in one read
    received = link.stats.frames_received

    with pytest.raises(DeviceReset) as raised:
        link.flush(timeout=2)
    assert raised.value.new_session == dev.session
    link.connect()
    answer = link.wait_reply(stats_seq, timeout=2)
    assert (answer.type, answer.seq) == (P.STATS | P.REPLY, stats_seq)
    assert link.stats.bad_frames == 1
    assert link.stats.frames_received >= received + 3
    link.flush(timeout=2)


@pytest.mark.parametrize("told", [True, False])
def test_late_frame_of_the_session_left_is_no_reset(told: bool) -> None:
    """After connect() had gone over to the new session (told by a DeviceReset, or finding it
    itself), a late ACK of the old session raised DeviceReset with the sessions swapped ("session
    5b5b is now 5a5a"), a reset that never happened, and the reply read with it was lost. It is
    now ignored and counted as stale."""
    dev = ResettingDevice(lambda f, applied: False)
    dev.answers[P.STATS] = struct.pack("<HH", 0, 0)
    link = Link(dev)
    link.connect()
    old = link.session
    link.send(P.NOP)
    late = bytes(dev._out)  # noqa: SLF001 - its ACK, held back on the line
    dev._out.clear()  # noqa: SLF001
    dev.restart()
    if told:
        link.send(P.SET_STATE, P.pack_state([(1, 0)]))
        with pytest.raises(DeviceReset):
            link.flush(timeout=2)
    link.connect()
    assert link.session == dev.session != old
    if not told:
        with pytest.raises(RequestsLost):  # the NOP, left unacknowledged by the reset
            link.flush(timeout=2)
    seq = link.next_seq
    link.send(P.STATS)
    dev._out[:] = late + bytes(dev._out)  # noqa: SLF001 - the late ACK, then the reply, in one read
    answer = run_bounded(lambda: link.wait_reply(seq, timeout=2), 10)
    assert isinstance(answer, P.Frame) and answer.type == P.STATS | P.REPLY, answer
    assert link.stats.stale == 1 and link.session == dev.session
    link.flush(timeout=2)


def test_refusal_from_a_session_left_is_a_reset() -> None:
    """A board whose session after a power-on repeats may come back in a session the link left:
    its E_SESSION refusal is a reset, not a late frame."""
    dev = ResettingDevice(lambda f, applied: False)
    link = Link(dev)
    link.connect()
    first = dev.info
    dev.restart()
    link.connect()
    dev.info, dev.session, dev.rx_next = first, first.session, 0
    link.send(P.NOP)
    with pytest.raises(DeviceReset) as raised:
        link.flush(timeout=2)
    assert (raised.value.old_session, raised.value.new_session) == (dev.session + 0x101, first.session)
    assert link.stats.stale == 0


class LoseNext(Between):
    """Loses the next frame of type `typ` the host writes, each time .armed is set."""

    def __init__(self, inner: Transport, typ: int) -> None:
        super().__init__(inner)
        self.typ, self.armed = typ, False

    def write(self, data: bytes) -> None:
        if self.armed and any(f.type == self.typ for f in P.FrameReader().feed(data)):
            self.armed = False
            return
        super().write(data)


def test_fast_retransmit_after_a_reset_connect_found() -> None:
    """A frame lost after a reset at the same number as one lost before it: the device's
    repeated ACKs asked for it at once, but the link remembered the fast retransmit it had
    made for that number in the old session (connect() kept it) and waited for the timeout."""
    dev = ResettingDevice(lambda f, applied: False)
    t = LoseNext(dev, P.SET_OBJECT)
    link = Link(t, min_rto=5.0, initial_rto=5.0)  # a retransmission by timeout: too late
    for _ in range(2):  # the old session, then the new one (numbers from 0 again)
        link.connect()  # the NOP takes seq 0
        t.armed = True
        link.send(P.SET_OBJECT, P.SetObject(0, 0).pack())  # seq 1, lost
        for _ in range(2):  # each answered with an ACK that does not move
            link.send(P.NOP)
        link.flush(timeout=2)
        assert not t.armed
        dev.restart()  # found by the next connect() itself
