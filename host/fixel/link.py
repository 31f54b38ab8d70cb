"""The reliable link over a byte-stream transport (PROTOCOL.md, "Link").

- connect(): HELLO, repeated until answered (a port opened late loses earlier bytes). The
  answer gives the session, the next sequence number, the credit window and the limits; then
  a NOP, whose ACK gives the device's error count so far. Each HELLO carries a number of its
  own in seq, which the device echoes in HELLO_INFO: an answer to a HELLO of an earlier
  connect() that comes late (a slow device, a line that delays) is dropped, as it may tell of
  a session gone since; one to an earlier HELLO of the same connect() is taken (a device that
  takes longer than hello_interval to answer answers each HELLO after the next is sent). It opens the link again after a
  LinkTimeout too: nothing of the previous connection is sent again while HELLO is awaited,
  but the answers of the same session that come meanwhile are taken in (a reply stays for
  wait_reply(), an ACK keeps what it covers from being counted lost).
- send(): every request gets the next 16-bit sequence number (wrapping). At most
  `window` wire bytes are unacknowledged at once: the device's real receive buffer.
- ACKs are cumulative. A request not acknowledged within the retransmission timeout is sent
  again, with every later one (go-back-N). The timeout adapts to the measured round trip
  (SRTT + 4 RTTVAR, as TCP) plus the work a request asks for (drawing, reading back), so a
  slow device is waited for rather than flooded. After max_tries copies the call gives up
  with LinkTimeout; the requests stay unacknowledged, and the next call that waits on the
  link (send() with a full window, flush(), wait_reply()) sends them again at once, for
  max_tries more: a device that came back (a cable put back, a long stall over) takes them
  all, nothing lost. So does connect() in the same session (below).
- The device answers a duplicate without applying it again, and a copy of the request it
  answered last with that answer again: wait_reply() of a request acknowledged without its
  reply sends it again (one of the last 64 acknowledged). For a number no request awaits an
  answer for (never sent, or its answer taken already) it raises UsageError at once; a copy
  of a reply that comes after wait_reply() took the answer is dropped, not kept for another.
- An error whose ERROR frame was lost shows in the error count of ACKs: the next send(),
  flush() or wait_reply() fetches it (LAST_ERROR) and raises it as a DeviceError. flush()
  sends a NOP when no ACK has counted the errors of every request sent (the last ones were
  acknowledged by a reply or an ERROR), so it never returns over a refusal. If that
  fetch times out (LinkTimeout), the next call asks again, or takes the late answer of the
  first fetch: the error is raised once, and never dropped. A copy of a lost ERROR that
  comes after the report was raised (a retransmission crossed it) is not raised again.
- A device frame whose ack lies past every request sent is dropped and counted in
  stats.bad_frames: it completes nothing, and what it would acknowledge is sent again.
- A frame from another session means the device was reset: DeviceReset is raised, and the
  caller says HELLO again (connect()) and resumes; until then each send(), flush() and
  wait_reply() raises it again at once (.again), naming nothing, sending and reading nothing
  (a reply in hand is still handed out). It names, once, the refusals not raised yet
  (.refused: their DeviceErrors, ERROR in hand; .unreported: how many more the error count
  showed whose ERROR was lost, which the reset took the last error of): after connect() they
  are not raised (a new session's count starts again). The frames that came after it in the
  same read are kept, and handled in order by the next call that reads (connect()'s first):
  a late answer of the old session is taken as one before the reset would be. Once connect()
  has said HELLO to the new session, a late frame of the old one (a line that delays or
  reorders) is ignored and counted in stats.stale, not taken for another reset; but an
  E_SESSION refusal from it says the device is in that session again: DeviceReset.
- A reset connect() finds itself (HELLO_INFO from a new session, no DeviceReset raised before)
  does not raise: connect() keeps those refusals, for take_reset_refusals() (fixel.api names
  them with the reset, as DeviceReset does); not taken, the next send(), flush() or
  wait_reply() raises them, once: the first as a DeviceError naming the others, or a
  LinkIOError when the error count alone showed them.
- connect() in the same session (no reset), the device expecting a number not past those
  sent, keeps the requests still unacknowledged with their numbers and sends them again at
  once: the device applies each number once, so none is lost or applied twice. A number sent
  is never given to another request in one session: HELLO may overtake requests on the line
  (a link that reorders frames), and the device would apply the old copy in place of the new
  request, its answer taken for the new one's (PROTOCOL.md, Link).
- Otherwise a request belongs to the connection it was sent on: connect() does not send again
  what the previous one left unacknowledged (after a reset it would land in an empty scene;
  a device that expects past what was sent took those numbers from another host), and the
  numbers start where the device says. Each such request fails. DeviceReset
  names the ones lost with the old session (.lost); any others make the next send(), flush()
  or wait_reply() raise RequestsLost once, naming them, and wait_reply() of one of them
  raises it too, naming that one (which the next call's RequestsLost then leaves out). An ERROR of one that comes late (connect() had begun) takes its place in
  RequestsLost if that was not raised yet, and is not raised once it was. A reply that came
  in before connect() is still handed out by wait_reply(), until a request of the new
  connection takes its sequence number.
- A refusal of a request sent before connect() that was not raised yet (its ERROR in hand,
  lost, or still on the way) is raised by the calls after it, once, when the session is the
  same (no reset): the error count goes on over the connections of one session. A request
  named lost (the device moved on by another host) that the device did get and refused may
  so be raised as a lost report too.
"""
from __future__ import annotations

import struct
import time
from collections import OrderedDict, deque
from dataclasses import dataclass
from typing import Callable, Deque, Dict, List, Optional, Tuple

from . import protocol as P
from .errors import FixelError, LinkIOError, LinkTimeout, UsageError
from .transport import Transport


_ACKED_KEPT = 64  # acknowledged requests that wait_reply() can still ask again
_SESSIONS_LEFT = 8  # sessions connect() left whose late frames are ignored


def _deadline(timeout: Optional[float]) -> Optional[float]:
    return None if timeout is None else time.monotonic() + timeout


def _remaining(limit: Optional[float]) -> Optional[float]:
    return None if limit is None else max(0.0, limit - time.monotonic())


class DeviceError(FixelError):
    """The device rejected a request: .code (proto_err_t), .request (type name), .seq."""

    def __init__(self, code: int, req_type: int, seq: int, message: str) -> None:
        name = P.ERROR_NAMES.get(code, f"error {code}")
        super().__init__(f"device rejected {P.type_name(req_type)} (seq {seq}): {message} [{name}]")
        self.code = code
        self.req_type = req_type
        self.seq = seq
        self.device_message = message


def _names(requests: List[Tuple[int, int]]) -> str:
    shown = ", ".join(f"{P.type_name(typ)} (seq {seq})" for seq, typ in requests[:8])
    return shown + (f" and {len(requests) - 8} more" if len(requests) > 8 else "")


class DeviceReset(LinkIOError):
    """The device answered from a new session: it was reset, and its scene is gone. .lost:
    (seq, type) of the caller's requests still unacknowledged, which the reset took with it
    (never the link's own NOP or LAST_ERROR).
    .refused: a DeviceError for each request refused before the reset whose report had not
    been raised yet; .unreported: how many more the device counted as refused whose ERROR
    was lost (the reset took its last error with it, so they cannot be named).

    Until connect() says HELLO to the new session, every send(), flush() and wait_reply()
    raises it again at once, sending and reading nothing, with .again set and nothing named
    (.lost, .refused and .unreported were told the first time); wait_reply() of a request
    whose reply came in before the reset still returns it."""

    def __init__(self, old: int, new: int, lost: Optional[List[Tuple[int, int]]] = None,
                 refused: Optional[List["DeviceError"]] = None, unreported: int = 0,
                 again: bool = False) -> None:
        self.again = again
        self.lost = list(lost or [])
        self.refused = list(refused or [])
        self.unreported = unreported
        tail = f"; not acknowledged, so lost with it: {_names(self.lost)}" if self.lost else ""
        if self.refused:
            tail += "; refused before it: " + "; ".join(
                f"{P.type_name(e.req_type)} (seq {e.seq}): {e.device_message} "
                f"[{P.ERROR_NAMES.get(e.code, f'error {e.code}')}]" for e in self.refused)
        if unreported:
            tail += (f"; {unreported} more refused before it, the report lost on the way "
                     f"(the device's last error is gone with the reset)")
        if again:
            tail += "; reported already: call connect() to go on in the new session"
        super().__init__(f"device reset: session {old:04x} is now {new:04x}{tail}")
        self.old_session = old
        self.new_session = new


class RequestsLost(LinkIOError):
    """Requests sent before connect() that were never acknowledged: not sent again, so the
    device may have applied none, some or all of them. .requests: (seq, type), the caller's
    only (never the link's own NOP or LAST_ERROR)."""

    def __init__(self, requests: List[Tuple[int, int]]) -> None:
        super().__init__(f"{len(requests)} request(s) sent before connect() were never acknowledged "
                         f"and are not sent again (the device may have applied them or not): "
                         f"{_names(requests)}")
        self.requests = list(requests)


@dataclass
class _Pending:
    seq: int
    type: int
    wire: bytes
    sent: float
    deadline: float
    work: float
    tries: int = 1
    given_up: int = 0  # tries when a LinkTimeout last gave up on it: the next call tries again
    own: bool = False  # the link's own (connect()'s and flush()'s NOP, LAST_ERROR): never named lost
    named: bool = False  # named by a DeviceReset already: connect() does not name it again


@dataclass
class LinkStats:
    frames_sent: int = 0
    bytes_sent: int = 0
    retransmits: int = 0
    frames_received: int = 0
    bad_frames: int = 0
    hellos: int = 0
    stale: int = 0  # frames of a session connect() left, come late: ignored


class Link:
    def __init__(self, transport: Transport, *, max_payload: int = P.MAX_PAYLOAD,
                 hello_interval: float = 0.25, connect_timeout: float = 5.0,
                 min_rto: float = 0.25, initial_rto: float = 1.0, max_tries: int = 12,
                 on_send: Optional[Callable[[bytes], None]] = None) -> None:
        if not P.DEFAULT_PAYLOAD <= max_payload <= P.MAX_PAYLOAD:
            # every device takes DEFAULT_PAYLOAD; below it readback tiles of 12 bytes or less
            # divided by zero or read nothing
            raise UsageError(f"max_payload {max_payload}: give {P.DEFAULT_PAYLOAD}..{P.MAX_PAYLOAD}")
        self.transport = transport
        self.want_payload = max_payload
        self.hello_interval = hello_interval
        self.connect_timeout = connect_timeout
        self.min_rto = min_rto
        self.initial_rto = initial_rto
        self.max_tries = max_tries
        self.on_send = on_send
        self.reader = P.FrameReader()
        # frames read but not handled yet: those after one that raised DeviceReset in the same
        # read, handled (in order) by the next pump before anything more is read
        self._inbox: Deque[P.Frame] = deque()
        self.info: Optional[P.HelloInfo] = None
        self.session = 0
        self.next_seq = 0
        self.window = 0
        self.max_payload = P.DEFAULT_PAYLOAD
        self.stats = LinkStats()
        self._unacked: "OrderedDict[int, _Pending]" = OrderedDict()
        # the last requests acknowledged, for wait_reply() of one whose reply was lost: the
        # device answers a copy of the request it answered last with that answer again
        self._acked: "OrderedDict[int, _Pending]" = OrderedDict()
        self._in_flight = 0
        # replies not taken yet, kept over connect() until a request takes their number again
        self._replies: Dict[int, P.Frame] = {}
        # seqs whose reply wait_reply() handed out (recent ones only): a copy that comes later
        # (a copy of the request, sent again, crossed the answer) is dropped, not kept
        self._taken: "OrderedDict[int, None]" = OrderedDict()
        self._errors: Dict[int, P.ErrorReply] = {}
        # seqs whose ERROR was raised (recent ones only: a re-sent ERROR is not raised twice)
        self._raised: "OrderedDict[int, None]" = OrderedDict()
        self._errors_seen = 0
        self._device_errors = 0
        self._count: Optional[int] = None  # the device's 16-bit error count as last seen
        self._count_ack = 0  # the ack of the ACK that carried it: it counts errors before that
        # errors of requests before this number are all raised, on their own or as lost reports
        # (None: no lost report yet): a late copy of such an ERROR is not raised again
        self._reported_to: Optional[int] = None
        self._srtt: Optional[float] = None
        self._rttvar = 0.0
        self._hello_info: Optional[P.Frame] = None
        # HELLO's seq: the next one's, and the first of the last connect()'s; HELLO_INFO echoes it
        self._hello_seq = 0
        self._hello_from = 0
        # the sessions connect() left for a new one (the latest few): a late frame of one is
        # ignored, not taken for another reset
        self._left: "OrderedDict[int, None]" = OrderedDict()
        self._last_ack = -1
        self._dup_acks = 0
        self._fast_for = -1
        # LAST_ERROR requests not answered yet (seqs): the one awaited, and those whose wait
        # timed out, whose answer may still come; any answer stands for them all
        self._fetches: "OrderedDict[int, None]" = OrderedDict()
        self._in_fetch = False  # a LAST_ERROR being sent or awaited (send() checks errors too)
        self._connecting = False  # connect() sending its NOP: no error is raised (or fetched)
        # requests of earlier connections that connect() did not send again (seq, type): not
        # reported yet; and all of them (for wait_reply)
        self._lost: List[Tuple[int, int]] = []
        self._dropped: Dict[int, int] = {}
        # refusals of the session before a reset connect() found itself: take_reset_refusals()
        self._reset_refused: List[DeviceError] = []
        self._reset_unreported = 0
        # (old, new) session of a DeviceReset raised, until connect(): raised again at once
        self._reset_seen: Optional[Tuple[int, int]] = None

    # ------------------------------------------------------------------ connection
    def connect(self) -> P.HelloInfo:
        """Says HELLO until the device answers; resets the window to the device's state."""
        deadline = time.monotonic() + self.connect_timeout
        self._reset_seen = None
        self._hello_info = None
        self._hello_from = self._hello_seq
        while True:
            hello = P.Frame(P.HELLO, P.Hello(0, self.want_payload).pack(), 0, self._hello_seq).encode()
            self._hello_seq = (self._hello_seq + 1) & 0xFFFF
            self._write(b"\x00" + hello)
            self.stats.hellos += 1
            until = min(deadline, time.monotonic() + self.hello_interval)
            while time.monotonic() < until and self._hello_info is None:
                self._pump(until - time.monotonic(), allow_reset=False)
            if self._hello_info is not None:
                break
            if time.monotonic() >= deadline:
                raise LinkTimeout(f"no HELLO answer within {self.connect_timeout:.1f} s: is a Fixel "
                                  "device on this port?")
        frame = self._hello_info
        old_session = self.session if self.info is not None else None
        info = P.HelloInfo.unpack(frame.payload)
        if info.proto_version != P.VERSION:
            raise LinkIOError(f"device speaks protocol {info.proto_version}, this host {P.VERSION}")
        if info.max_payload < P.DEFAULT_PAYLOAD:
            raise LinkIOError(f"device announces a maximum payload of {info.max_payload} bytes; the "
                              f"protocol's least is {P.DEFAULT_PAYLOAD}")
        self.info = info
        self.window = info.rx_window
        # ACKs that did not move, and the gap retransmitted fast, were about the numbers of the
        # connection before: after a reset the numbers start again, and a gap at the same one
        # would be waited for until the timeout
        self._last_ack, self._dup_acks, self._fast_for = -1, 0, -1
        self.max_payload = min(info.max_payload, self.want_payload)
        # the largest frame must fit the window, or nothing could ever be sent
        while self.max_payload > P.DEFAULT_PAYLOAD and P.wire_bytes(self.max_payload) + 1 > self.window:
            self.max_payload //= 2
        if frame.session == old_session and not P.seq_before(self.next_seq, frame.ack):
            return self._resume(frame.ack)
        if old_session is not None and frame.session != old_session:
            self._left[old_session] = None
            while len(self._left) > _SESSIONS_LEFT:
                self._left.popitem(last=False)
        self._left.pop(frame.session, None)
        self.session = frame.session
        self.next_seq = frame.ack
        dropped = [(pend.seq, pend.type) for pend in self._unacked.values() if not pend.own]
        lost = self._lost + [(pend.seq, pend.type) for pend in self._unacked.values()
                             if not pend.own and not pend.named]
        # the same session (no reset): refusals of requests sent before, not raised yet (an
        # ERROR in hand, a report lost, or one still on the way and only counted by the ACK of
        # the NOP below) are still raised once, by the calls after connect(); or named by the
        # DeviceReset met at its NOP
        same = frame.session == old_session and self._count is not None
        # kept for the calls after connect(), as a DeviceError is: failed there, not here
        self._lost = lost
        self._dropped.update(dropped)  # for an ERROR of one that comes at the NOP below
        self._unacked.clear()
        self._acked.clear()
        self._in_flight = 0
        for seq in self._fetches:  # the link's own: no caller waits for their answers
            self._replies.pop(seq, None)
        self._fetches.clear()
        if not same and old_session is not None and frame.session != old_session:
            # a reset no frame told of: its refusals not raised yet are kept, not cleared
            refused, unreported = self._take_refusals()
            self._reset_refused += refused
            self._reset_unreported += unreported
        if not same:
            self._errors.clear()
            self._raised.clear()
            self._errors_seen = 0
            self._device_errors = 0
            self._count = None
            self._reported_to = None
        # The error count in ACKs runs from the device's start, over earlier connections and
        # other hosts: taken as it is, their errors looked like reports this link had lost. The
        # count in the ACK of a NOP sent first is where a new session's connection starts.
        self._connecting = True  # nothing is raised (or fetched) from within connect()
        nop = self.next_seq
        try:
            self._send(P.NOP, own=True)
            while self._unacked:
                self._pump(0.05)
        finally:
            self._connecting = False
            # the one whose number the NOP took: wait_reply() of it still raises RequestsLost
            self._dropped.update((seq, typ) for seq, typ in dropped if seq == nop)
        if not same:
            self._errors.clear()
            self._errors_seen = self._device_errors
        return info

    def _resume(self, ack: int) -> P.HelloInfo:
        """connect() in the same session, the device expecting no number past those sent: the
        requests still unacknowledged keep their numbers and are sent again at once (a copy of
        one sent before HELLO may still be on the way, HELLO having overtaken it: a new request
        under its number would be taken for a duplicate, or the old one applied in its place).
        The device applies each number once, so nothing is applied twice and nothing is lost;
        the error count goes on. Then a NOP, as after any HELLO."""
        assert self.info is not None
        self._ack(ack)
        now = time.monotonic()
        for pend in self._unacked.values():  # max_tries more, from now
            pend.given_up, pend.deadline = pend.tries, now
        self._connecting = True
        try:
            self._retransmit_due(force=True)
            self._send(P.NOP, own=True)
            while self._unacked:
                self._pump(0.05)
        finally:
            self._connecting = False
        return self.info

    # ------------------------------------------------------------------ sending
    def send(self, typ: int, payload: bytes = b"", *, reply: bool = False, work: float = 0.0,
             timeout: Optional[float] = None) -> Optional[P.Frame]:
        """Sends one request. Blocks while the credit window is full. With reply=True waits for
        the answer (a reply frame) and returns it; otherwise returns once it is queued.
        work: seconds of device work this request asks for, added to its timeout.
        timeout bounds the call (None: the retransmissions, max_tries, do), including the wait
        for room in a full window (a LinkTimeout then: the request was not sent) and the fetch
        of an error report that was lost on the way (LAST_ERROR); so does flush()'s and
        wait_reply()'s."""
        return self._send(typ, payload, reply=reply, work=work, timeout=timeout)

    def _send(self, typ: int, payload: bytes = b"", *, reply: bool = False, work: float = 0.0,
              timeout: Optional[float] = None, own: bool = False) -> Optional[P.Frame]:
        """send(); own: a request of the link's own, which DeviceReset and RequestsLost never
        name (the caller did not send it)."""
        if self.info is None:
            raise LinkIOError("link not connected: call connect() first")
        self._raise_reset_seen()
        if len(payload) > self.max_payload:
            raise LinkIOError(f"{P.type_name(typ)} payload of {len(payload)} bytes > {self.max_payload}")
        limit = _deadline(timeout)
        self._raise_errors(limit)
        seq = self.next_seq
        wire = b"\x00" + P.Frame(typ, payload, self.session, seq).encode()
        if len(wire) > self.window:
            raise LinkIOError(f"frame of {len(wire)} bytes cannot fit the device window of {self.window}")
        while self._in_flight + len(wire) > self.window:
            if limit is not None and time.monotonic() > limit:
                # not sent, so nothing is lost: the caller may send it again
                raise LinkTimeout(f"{P.type_name(typ)} not sent: the device's window of {self.window} "
                                  f"bytes stayed full for {timeout:.1f} s ({self._in_flight} bytes "
                                  f"unacknowledged)")
            self._pump(0.05)
            self._raise_errors(limit)
        self.next_seq = (seq + 1) & 0xFFFF
        if self._reported_to is not None and ((seq - self._reported_to) & 0xFFFF) > 16384:
            self._reported_to = None  # no ERROR taken is that old; and it would wrap
        # what is known of the previous use of this number, 65536 requests ago (a reply that
        # came twice, an ERROR already raised), is not about this request
        self._replies.pop(seq, None)
        self._taken.pop(seq, None)
        self._raised.pop(seq, None)
        self._fetches.pop(seq, None)
        self._dropped.pop(seq, None)
        self._acked.pop(seq, None)
        now = time.monotonic()
        self._unacked[seq] = _Pending(seq, typ, wire, now, now + self._rto() + work, work, own=own)
        self._in_flight += len(wire)
        self._write(wire)
        self.stats.frames_sent += 1
        if not reply:
            return None
        return self.wait_reply(seq, _remaining(limit))

    def wait_reply(self, seq: int, timeout: Optional[float] = None) -> P.Frame:
        limit = _deadline(timeout)
        if self._reset_seen is not None and seq in self._replies:
            return self._take_reply(seq)  # it came in before the reset: still the caller's
        self._raise_reset_seen()
        if seq in self._dropped:
            # named here, so not again by the next call's RequestsLost; kept in _dropped, so a
            # late ERROR of it is not raised as well (_ended_lost)
            self._lost = [req for req in self._lost if req[0] != seq]
            raise RequestsLost([(seq, self._dropped[seq])])
        self._await_answer(seq, limit)
        self._acked.pop(seq, None)  # answered: a second wait for it is a mistake, not a loss
        self._raise_errors(limit)
        return self._take_reply(seq)

    def _take_reply(self, seq: int) -> P.Frame:
        """Hands out the reply to seq, once: a copy that comes later is not kept for a second
        wait_reply(), which raises UsageError."""
        self._acked.pop(seq, None)
        self._taken[seq] = None
        while len(self._taken) > 1024:
            self._taken.popitem(last=False)
        return self._replies.pop(seq)

    def flush(self, timeout: Optional[float] = None) -> None:
        """Waits until every request sent so far is acknowledged; raises a DeviceError for any
        that failed. The error count of an ACK must cover them all, as a refusal whose ERROR
        was lost shows only there: if the last acknowledgement was a reply or an ERROR, a NOP
        is sent for its ACK."""
        limit = _deadline(timeout)
        self._raise_reset_seen()
        asked = False
        while True:
            while self._unacked:
                if limit is not None and time.monotonic() > limit:
                    raise LinkTimeout("requests still unacknowledged")
                self._pump(0.05)
                self._raise_errors(limit)
            self._raise_errors(limit)
            if asked or self._count is None or self._count_ack == self.next_seq:
                return
            self._send(P.NOP, timeout=_remaining(limit), own=True)
            asked = True

    def take_reset_refusals(self) -> Tuple[List[DeviceError], int]:
        """The refusals of requests sent before a device reset that connect() found itself (a
        new session in HELLO_INFO, no DeviceReset raised), not raised yet: a DeviceError for
        each whose ERROR was in hand, and how many more the error count showed whose ERROR was
        lost (as DeviceReset's .refused and .unreported). Once: taken, no call raises them."""
        refused, unreported = self._reset_refused, self._reset_unreported
        self._reset_refused, self._reset_unreported = [], 0
        return refused, unreported

    def _raise_reset_refusals(self) -> None:
        refused, unreported = self.take_reset_refusals()
        more = (f"; {unreported} more refused, the report lost on the way (the device's last "
                f"error went with the reset)") if unreported else ""
        if not refused:
            raise LinkIOError(f"{unreported} request(s) sent before a device reset were refused, the "
                              f"report lost on the way (the device's last error went with the reset)")
        first = refused[0]
        others = "".join(f"; {P.type_name(e.req_type)} (seq {e.seq}) was refused before it too: "
                         f"{e.device_message} [{P.ERROR_NAMES.get(e.code, f'error {e.code}')}]"
                         for e in refused[1:])
        raise DeviceError(first.code, first.req_type, first.seq,
                          f"{first.device_message} (refused before a device reset){others}{more}")

    def _raise_reset_seen(self) -> None:
        """A DeviceReset raised before and no connect() since: raised again, naming nothing."""
        if self._reset_seen is not None:
            raise DeviceReset(*self._reset_seen, again=True)

    @property
    def in_flight(self) -> int:
        return self._in_flight

    # ------------------------------------------------------------------ internals
    def _rto(self) -> float:
        if self._srtt is None:
            return self.initial_rto
        return max(self.min_rto, self._srtt + 4.0 * self._rttvar)

    def _write(self, data: bytes) -> None:
        if self.on_send is not None:
            self.on_send(data)
        self.transport.write(data)
        self.stats.bytes_sent += len(data)

    def _mark_raised(self, seq: int) -> None:
        self._raised[seq] = None
        self._errors_seen += 1
        while len(self._raised) > 1024:
            self._raised.popitem(last=False)

    def _raise_errors(self, limit: Optional[float] = None) -> None:
        """Raises the first error not raised yet. Fetching a lost report (LAST_ERROR) keeps to
        the caller's deadline (limit, a time.monotonic() value; None: max_tries bounds it)."""
        if self._connecting:
            return
        if self._lost:
            lost, self._lost = self._lost, []
            raise RequestsLost(lost)
        if self._reset_refused or self._reset_unreported:
            self._raise_reset_refusals()
        for seq, err in list(self._errors.items()):
            del self._errors[seq]
            self._acked.pop(seq, None)
            self._mark_raised(seq)
            raise DeviceError(err.code, err.req_type, seq, err.message)
        if self._device_errors > self._errors_seen and not self._in_fetch:
            # the device counted errors whose ERROR frames never arrived: ask for the last one
            self._raise_lost_report(limit)
            self._raise_errors(limit)  # none lost after all: ERRORs that came in meanwhile

    def _take_refusals(self) -> Tuple[List[DeviceError], int]:
        """The refusals not raised yet, for a DeviceReset to name (and so counted as raised):
        the ERRORs in hand, and how many more the error count shows whose ERROR was lost."""
        held = sum(1 for seq in self._errors if self._count is not None and P.seq_before(seq, self._count_ack))
        unreported = max(0, self._device_errors - self._errors_seen - held)
        self._errors_seen += unreported
        refused = []
        for seq, err in self._errors.items():
            self._acked.pop(seq, None)
            self._mark_raised(seq)
            refused.append(DeviceError(err.code, err.req_type, seq, err.message))
        self._errors.clear()
        return refused, unreported

    def _raise_lost_report(self, limit: Optional[float]) -> None:
        """Fetches the device's last error (LAST_ERROR) and raises it for the reports lost. The
        count of errors seen moves on only once an answer is in: a fetch that times out is
        asked for again by the next call, and an answer to it that comes late is taken then,
        in place of a new fetch or with it, and raised once for all of them. ERRORs that came
        in meanwhile are not among the lost: it returns if they were all the count showed."""
        frame = self._fetch_answer()
        if frame is None:
            self._in_fetch = True
            try:
                self._send(P.LAST_ERROR, b"", timeout=_remaining(limit), own=True)
                seq = (self.next_seq - 1) & 0xFFFF
                self._fetches[seq] = None
                self._await_answer(seq, limit)
            finally:
                self._in_fetch = False
            frame = self._replies[seq]  # _on_frame keeps an ERROR to a fetch there
        # ERRORs that came in while it was awaited, counted already, are raised on their own
        held = sum(1 for seq in self._errors if self._count is not None and P.seq_before(seq, self._count_ack))
        lost = self._device_errors - self._errors_seen - held
        self._errors_seen = self._device_errors - held
        self._reported_to = self._count_ack
        for seq in self._fetches:  # answered, or to be dropped when their answer comes
            self._replies.pop(seq, None)
            self._acked.pop(seq, None)  # not the caller's: wait_reply() of it is a mistake
            self._raised[seq] = None
        self._fetches.clear()
        if lost <= 0:
            return
        err = P.ErrorReply.unpack(frame.payload)
        if err.reserved & P.ERROR_FRAME:
            # the device's last error since was about a frame as a whole (not one of ours):
            # it replaced the report that was lost
            raise DeviceError(err.code, err.req_type, frame.seq,
                              f"{lost} error report(s) lost on the way; the device's last error "
                              f"since is about a frame as a whole: {err.message}")
        raise DeviceError(err.code, err.req_type, frame.seq,
                          f"{err.message} ({lost} error report(s) lost on the way; this is the last)")

    def _fetch_answer(self) -> Optional[P.Frame]:
        """The newest answer in to a LAST_ERROR of _fetches, if any."""
        answered = [seq for seq in self._fetches if seq in self._replies]
        return self._replies[answered[-1]] if answered else None

    def _await_answer(self, seq: int, limit: Optional[float]) -> None:
        """Pumps until the answer to request seq (a reply or an ERROR) is in, at the latest by
        limit (a time.monotonic() value; None: no deadline). The device sends
        it as it applies the request, with an ack past seq, ahead of any later ACK; a request
        acknowledged without it lost its answer on the way (or the device sent none). It is then
        sent again: the device answers a duplicate of the request it answered last with that
        answer again. After max_tries copies the link gives up."""
        start = time.monotonic()
        request = self._unacked.get(seq) or self._acked.get(seq)
        if request is None and seq not in self._replies and seq not in self._errors:
            raise UsageError(f"no request with seq {seq} awaits an answer: not sent on this "
                             f"connection, its answer taken already, or acknowledged more than "
                             f"{_ACKED_KEPT} requests ago")
        copies, due = 0, 0.0
        while seq not in self._replies and seq not in self._errors:
            now = time.monotonic()
            if limit is not None and now > limit:
                what = f"{P.type_name(request.type)} (seq {seq})" if request is not None else f"seq {seq}"
                raise LinkTimeout(f"no reply to {what} within {max(0.0, limit - start):.1f} s")
            if request is not None and seq not in self._unacked and now >= due:
                if copies >= self.max_tries:
                    raise LinkIOError(f"{P.type_name(request.type)} (seq {seq}) was acknowledged but "
                                      f"not answered, {copies} times: the device sends no reply to it")
                copies += 1
                due = now + self._rto() * min(8.0, 2.0 ** (copies - 1)) + request.work
                self._write(request.wire)
                self.stats.retransmits += 1
            self._pump(0.05)

    def _pump(self, timeout: float, allow_reset: bool = True) -> None:
        if not self._inbox:
            data = self.transport.read(65536, max(0.0, timeout))
            if data:
                before = self.reader.bad_frames
                frames = self.reader.feed(data)
                self.stats.frames_received += len(frames)
                self.stats.bad_frames += self.reader.bad_frames - before
                self._inbox.extend(frames)
        while self._inbox:
            # a frame that raises DeviceReset leaves the rest for the next pump: they may be
            # the new session's, or late answers of the old one, and none may be lost
            self._on_frame(self._inbox.popleft(), allow_reset)
        if allow_reset:
            # not while connect() awaits HELLO_INFO: what the previous connection left
            # unacknowledged is dropped, not sent again (and one past max_tries raised
            # LinkTimeout there, so the link could never be opened again)
            self._retransmit_due()

    def _on_frame(self, f: P.Frame, allow_reset: bool) -> None:
        if f.type == P.HELLO_INFO:
            if ((f.seq - self._hello_from) & 0xFFFF) < ((self._hello_seq - self._hello_from) & 0xFFFF):
                self._hello_info = f  # it answers a HELLO of this connect(), not an earlier one
            return
        if self.info is None:
            return  # before the first HELLO is answered, nothing else matters
        if not (f.type & P.REPLY or f.type in (P.ACK, P.ERROR)):
            return  # a request: this host's own frame echoed back (a loopback, a terminal echo)
        if f.session != self.session and f.session in self._left and not (
                f.type == P.ERROR and f.payload[:1] == bytes([P.E_SESSION])):
            # a late answer of a session connect() left (a line that delays or reorders): not
            # another reset. An E_SESSION refusal is the device's answer now: it is back in that
            # session (a board whose session after a power-on repeats), a reset indeed
            self.stats.stale += 1
            return
        if f.session != self.session:
            if not allow_reset:
                return  # connect() awaits HELLO_INFO, which tells it of a reset
            for pend in self._unacked.values():
                pend.named = True
            lost = [(pend.seq, pend.type) for pend in self._unacked.values() if not pend.own]
            refused, unreported = self._take_refusals()
            self._reset_seen = (self.session, f.session)
            raise DeviceReset(self.session, f.session, lost, refused, unreported)
        if P.seq_before(self.next_seq, f.ack):
            # it acknowledges requests never sent (noise that decoded, another host's traffic):
            # nothing in it can be trusted, like a frame that fails its CRC
            self.stats.bad_frames += 1
            return
        if f.type == P.ERROR and f.seq in self._fetches:
            # the answer to LAST_ERROR: the device's last error whatever it was about, a frame
            # error (flagged, or E_SESSION) included
            self._ack(f.ack)
            self._replies[f.seq] = f
            return
        if f.type == P.ERROR and f.payload[:1] == bytes([P.E_SESSION]):
            return  # a late answer to a frame of the session before this one: already handled
        self._ack(f.ack)
        if f.type == P.ACK:
            if allow_reset:  # while HELLO is awaited nothing is sent again
                self._dup_ack(f.ack)
            if len(f.payload) == 2:
                (count,) = struct.unpack("<H", f.payload)
                # 16 bits that wrap after 65535 errors: what matters is how far it moved on
                moved = (count - self._count) & 0xFFFF if self._count is not None else None
                if moved is None:
                    self._device_errors = self._count = count
                    self._count_ack = f.ack
                elif moved < 0x8000:
                    self._device_errors += moved
                    self._count = count
                    self._count_ack = f.ack
        elif f.type == P.ERROR:
            err = P.ErrorReply.unpack(f.payload)
            # only errors about requests this link sent recently; others answer frames that
            # were not ours (noise that decoded, a previous host's leftovers)
            if (not (err.reserved & P.ERROR_FRAME) and f.seq not in self._raised
                    and 0 < ((self.next_seq - f.seq) & 0xFFFF) <= 16384
                    and not (self._reported_to is not None and P.seq_before(f.seq, self._reported_to))):
                if self._ended_lost(f.seq):
                    self._mark_raised(f.seq)  # counted by the device, and told of already
                else:
                    self._errors.setdefault(f.seq, err)
        elif f.type & P.REPLY and f.seq not in self._taken:
            self._replies[f.seq] = f

    def _ended_lost(self, seq: int) -> bool:
        """A request connect() dropped whose ERROR came in late: True when RequestsLost named it
        already; one still to be named is named no more, its refusal raised instead."""
        if seq not in self._dropped:
            return False
        named = [req for req in self._lost if req[0] == seq]
        if not named:
            return True
        self._lost.remove(named[0])
        del self._dropped[seq]
        return False

    def _ack(self, ack: int) -> None:
        now = time.monotonic()
        while self._unacked:
            seq, pend = next(iter(self._unacked.items()))
            if not P.seq_before(seq, ack):
                break
            del self._unacked[seq]
            self._in_flight -= len(pend.wire)
            self._acked[seq] = pend
            while len(self._acked) > _ACKED_KEPT:
                self._acked.popitem(last=False)
            if pend.tries == 1:  # Karn: only first transmissions give an RTT sample
                sample = max(0.0, now - pend.sent - pend.work)
                if self._srtt is None:
                    self._srtt, self._rttvar = sample, sample / 2
                else:
                    self._rttvar = 0.75 * self._rttvar + 0.25 * abs(self._srtt - sample)
                    self._srtt = 0.875 * self._srtt + 0.125 * sample

    def _dup_ack(self, ack: int) -> None:
        """Fast retransmit: the device answers each frame that arrives after a gap with an ACK
        that does not move; the second such ACK means the frame at `ack` was lost, so it and
        everything after it go again now rather than after the timeout (once per gap)."""
        if ack != self._last_ack:
            self._last_ack, self._dup_acks = ack, 0
            return
        self._dup_acks += 1
        if self._dup_acks >= 2 and self._unacked and self._fast_for != ack:
            first = next(iter(self._unacked.values()))
            if first.seq == ack:
                self._fast_for = ack
                self._retransmit_due(force=True)

    def _retransmit_due(self, force: bool = False) -> None:
        if not self._unacked:
            return
        first = next(iter(self._unacked.values()))
        now = time.monotonic()
        if now < first.deadline and not force:
            return
        tries = first.tries - first.given_up
        if tries >= self.max_tries:
            # the next call starts again, at once: the device may be back (a cable put back, a
            # long stall over), and then nothing was lost
            for pend in self._unacked.values():
                pend.given_up, pend.deadline = pend.tries, now
            raise LinkTimeout(f"{P.type_name(first.type)} (seq {first.seq}) not acknowledged after "
                              f"{tries} tries: the device stopped answering")
        # go-back-N: the device dropped everything after the lost frame
        backoff = min(8.0, 2.0 ** (tries - 1))
        for pend in self._unacked.values():
            pend.tries += 1
            pend.sent = now
            pend.deadline = now + self._rto() * backoff + pend.work
            self._write(pend.wire)
            self.stats.retransmits += 1

    def pending_seqs(self) -> List[int]:
        return list(self._unacked)
